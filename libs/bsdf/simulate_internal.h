// Simulate and AnalyzeModel without their input checks, for each other: a
// call to --mode auto validates the mesh (the costly check) once, then
// analyses (with a GS trace) and simulates the resolved mode.
#pragma once

#include "microscatter/bsdf/analyze.h"
#include "microscatter/bsdf/simulate.h"

namespace microscatter::bsdf::detail {

// Simulate for options and mesh that ValidateOptions and ValidateGeometry
// accepted; options.mode is not kAuto.
BsdfTable SimulateChecked(const microgeom::Mesh& mesh, const Material& material,
                          const SimulationOptions& options);
// AnalyzeModel for options and mesh already checked.
ModelAnalysis AnalyzeChecked(const microgeom::Mesh& mesh, const Material& material,
                             const SimulationOptions& options, bool trace);

}  // namespace microscatter::bsdf::detail
