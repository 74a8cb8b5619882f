// PRIVATE header (libs/dlp): the ray engine of the Slicer (slice.h).
//
// Every pixel of the mesh's footprint gets n × n sample positions, one
// jittered within each cell of an n × n grid over the pixel (seeded). A
// vertical ray through each sample is traced once, upward through the whole
// mesh with Embree, and its crossings are kept in z order; parity says which
// stretches between them are inside. A layer's gray value is then the mean over
// the pixel's samples of the length of the inside stretches within the layer:
// exact in z, sampled in x and y. The crossings take 4 bytes each plus 4 per
// sample (a few hundred MB for a 2560×1600 footprint at 4 samples per pixel).
#pragma once

#include <cstdint>
#include <vector>

#include "microscatter/dlp/printer.h"
#include "microscatter/dlp/slice.h"
#include "microscatter/microgeom/mesh.h"

namespace microscatter::dlp::detail {

class RayEngine {
  public:
    // RuntimeFailure if Embree fails; InvalidArgument if the samples would
    // exceed kMaxRaySamples.
    RayEngine(const microgeom::Mesh& mesh_um, const PrinterProfile& printer,
              const SliceOptions& options, int layers);
    LayerRegion Layer(int layer) const;

    // Samples (pixels × n²) the engine traces at most.
    static constexpr std::size_t kMaxRaySamples = std::size_t{1} << 28;

  private:
    PrinterProfile printer_;
    int n_ = 1;                            // samples per pixel along each axis
    int i0_ = 0, j0_ = 0, w_ = 0, h_ = 0;  // footprint, grid pixels (y up)
    // Crossings of sample s (pixel-major, n² per pixel) in layers:
    // hits_[start_[s] .. start_[s + 1]).
    std::vector<std::uint32_t> start_;
    std::vector<float> hits_;
};

}  // namespace microscatter::dlp::detail
