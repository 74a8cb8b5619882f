// kernels/path.h for the host: the shared path code is C with C casts and
// implicit float/int conversions that the project's C++ warnings would flag;
// they are intended there (the same text compiles as OpenCL C), so they are
// silenced for this header only.
// Not `#pragma once`: a backend includes it again after defining
// MS_SCENE_PARAMS to get the tracer (see path.h).

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wuseless-cast"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wunused-function"
#include "path.h"
#pragma GCC diagnostic pop

static_assert(sizeof(MsSliceParams) == 136, "MsSliceParams must match the OpenCL layout");
static_assert(sizeof(MsPathOutcome) == 8, "MsPathOutcome must match the OpenCL layout");
