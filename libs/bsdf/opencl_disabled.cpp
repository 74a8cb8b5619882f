// The OpenCL backend's entry points when the library is built without OpenCL
// (MICROSCATTER_ENABLE_OPENCL=OFF): callers learn why there is no device.
#include "backend.h"
#include "microscatter/core/error.h"
#include "wave_internal.h"

namespace microscatter::bsdf::detail {
namespace {
constexpr const char* kNoOpenCl =
    "microscatter was built without OpenCL (MICROSCATTER_ENABLE_OPENCL=OFF); rebuild with "
    "-DMICROSCATTER_ENABLE_OPENCL=ON or use the Embree backend";
}  // namespace

bool OpenClAvailable() { return false; }

std::unique_ptr<TraceBackend> MakeOpenClBackend(const TraceScene& /*scene*/,
                                                const std::string& /*device*/) {
    throw RuntimeFailure(kNoOpenCl);
}

std::unique_ptr<WaveKernel> MakeOpenClWaveKernel(const std::string& /*device*/) {
    throw RuntimeFailure(kNoOpenCl);
}

std::vector<std::string> ListOpenClDevices() { return {kNoOpenCl}; }

}  // namespace microscatter::bsdf::detail
