// The seam between the simulation (sampling plan, accumulation, stopping
// rules: simulate.cpp) and the ray tracers that run the shared path code of
// kernels/path.h: Embree on the host threads (embree_backend.cpp) and OpenCL
// kernels over a BVH that Embree builds (opencl_backend.cpp).
//
// A backend traces whole passes: given a slice's MsSliceParams it fills one
// outcome (and n_weights weights) per sample index, in sample order. It keeps
// no state between calls beyond the scene it was built for, so the result of
// a pass depends on the parameters only (same seed, same result).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "kernels/path_host.h"
#include "microscatter/bsdf/directions.h"
#include "microscatter/microgeom/mesh.h"

namespace microscatter::bsdf::detail {

// The patch as the tracers see it: the mesh (positions and triangles), unit
// normals per triangle (the face normal, which decides which side is the
// incident medium, then, when `smooth`, the three corner shading normals:
// 3 or 12 floats a triangle, see shading_normals.h), and the boxes of
// MsSliceParams. A backend keeps a reference to it: it must outlive the backend.
struct TraceScene {
    const microgeom::Mesh* mesh = nullptr;
    std::vector<float> face_normals;
    bool smooth = false;
    float box_min[3] = {0, 0, 0};  // slab / lateral exit box, µm
    float box_max[3] = {0, 0, 0};
    float footprint[4] = {0, 0, 0, 0};  // x0, y0, x1, y1, µm
    float eps = 0.0f;                   // hit offset, µm
    bool periodic = false;
};

// The scene of a mesh: normals (crease_deg > 0: with shading normals, see
// shading_normals.h), the footprint (the mesh's tile, else its lateral
// bounds), and the exit box (the tile laterally when periodic, else the bounds
// with a margin of 1e-4 of the patch; the z range with that margin), and the
// hit offset (2e-5 of the patch).
TraceScene MakeTraceScene(const microgeom::Mesh& mesh, Boundary boundary, double crease_deg);

class TraceBackend {
  public:
    virtual ~TraceBackend() = default;
    // "embree" or "opencl".
    virtual std::string name() const = 0;
    // The device in words ("Embree 3.13.5, 2 threads", "pthread-AMD EPYC (Portable
    // Computing Language)").
    virtual std::string device() const = 0;
    // Traces samples [0, count) of pass params.pass, count = params.grid², into
    // outcomes[count] and weights[count * params.n_weights]. `fresnel` holds
    // params.n_weights * params.fresnel_size floats (conductor) or is empty.
    // Returns the number of ray queries made.
    virtual std::uint64_t TracePass(const MsSliceParams& params, const std::vector<float>& fresnel,
                                    MsPathOutcome* outcomes, float* weights) = 0;
};

// threads = 0: all hardware threads. RuntimeFailure if Embree cannot build the scene.
std::unique_ptr<TraceBackend> MakeEmbreeBackend(const TraceScene& scene, int threads);

// Whether the library was built with OpenCL.
bool OpenClAvailable();
// device: "" for the first device of the first platform (PoCL here), else an
// index "P:D" or a case-insensitive substring of the platform or device name.
// RuntimeFailure (naming the devices there are) if none matches or the kernels
// do not build.
std::unique_ptr<TraceBackend> MakeOpenClBackend(const TraceScene& scene, const std::string& device);
// One line per OpenCL device ("0:0 Portable Computing Language: pthread-..."), or
// the reason there are none.
std::vector<std::string> ListOpenClDevices();

}  // namespace microscatter::bsdf::detail
