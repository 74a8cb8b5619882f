// Grayscale slicing of closed meshes into DLP layer images (thesis C4 §3.4).
//
// A pixel's gray value is the fraction of its voxel (pixel area × layer
// thickness τ) that lies inside the mesh. Three ways to compute it:
//
//   k2D        the exact area of the cross-section at the layer's middle within
//              each pixel: 2D antialiasing only (what PrusaSlicer does, but
//              without snapping vertices).
//   kSubslices the mean of K exact cross-section areas at the subslice
//              midpoints z_k = z_bottom + (k + ½)τ/K: C4's 3D antialiasing.
//   kExact     the exact voxel volume. By the divergence theorem with the
//              field F = (0, 0, z − z_bottom) (div F = 1), the volume of the
//              mesh M inside the voxel V is the flux of F out of M ∩ V: the
//              voxel's sides have n_z = 0, its bottom has F = 0, its top gives
//              τ·(the cross-section area at z_top within the pixel), and the
//              mesh surface inside V gives Σ_T ∫_{T∩V} (z − z_bottom) n_z dA.
//              Both parts are exact to round-off: the first is the k2D
//              computation at z_top, the second clips each triangle to the
//              layer's slab and the pixel columns and integrates a linear
//              function over polygons. kSubslices tends to it as K → ∞.
//
// Cross-section areas are accumulated analytically: every triangle that
// crosses the plane gives one oriented segment (inside on its left), each
// segment adds its signed trapezoid areas to the cells it crosses and a
// running sum along each row turns them into coverage. No polygon is built
// and no vertex is snapped; a closed, consistently oriented mesh gives
// coverage in [0, 1] up to round-off. Only the triangles that cross a layer
// are visited (a per-layer index built once), and layers are independent: a
// Slicer may compute them from many threads at once.
//
// Two engines (C4 §3.4): kRaster computes the above; kRay traces vertical
// rays with Embree through sample positions jittered within each pixel and
// counts crossings (parity) to find the fraction of each layer's height
// inside along each ray: exact in z, sampled in x and y. It has no 2D or
// subslice mode (CheckSliceOptions refuses them); ray_samples sets its
// samples per pixel.
#pragma once

#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "microscatter/dlp/printer.h"
#include "microscatter/microgeom/mesh.h"

namespace microscatter::dlp {

enum class Antialiasing { k2D, kSubslices, kExact };
enum class Engine { kRaster, kRay };

std::string_view AntialiasingName(Antialiasing aa);     // "2d", "3d", "exact"
Antialiasing ParseAntialiasing(std::string_view text);  // InvalidArgument listing the names
std::string_view EngineName(Engine engine);             // "raster", "ray"
Engine ParseEngine(std::string_view text);

struct SliceOptions {
    Antialiasing aa = Antialiasing::kExact;
    int subslices = 8;  // K for kSubslices, in [1, 4096]
    Engine engine = Engine::kRaster;
    // kRay: samples per pixel along each axis (n×n stratified, jittered), [1, 64].
    int ray_samples = 4;
    std::uint64_t seed = 0;  // kRay jitter
};

// InvalidArgument naming the field and its allowed range, or the ray engine
// with an antialiasing mode other than kExact.
void CheckSliceOptions(const SliceOptions& options);

// How a mesh is put on the build platform.
struct Placement {
    double scale = 1000.0;  // mesh units to µm (1000: the mesh is in mm, as STL files are)
    bool center = true;     // centre the mesh's bounding box on the build area
    double x_um = 0.0;      // otherwise: where the bounding box's min corner goes
    double y_um = 0.0;
};

// The mesh scaled to µm, moved onto the platform (its lowest point at z = 0).
// InvalidArgument, naming the mesh, its size and the build area, when it does
// not fit within the build area; for a scale that is not finite and > 0; or
// for an empty mesh.
microgeom::Mesh PlaceOnPlatform(const microgeom::Mesh& mesh, const PrinterProfile& printer,
                                const Placement& placement);

// InvalidArgument unless the mesh is closed (no boundary edges) and free of
// the errors microgeom::Validate finds, naming the mesh and where the first
// defects are (positions in the mesh's own units).
void CheckClosedMesh(const microgeom::Mesh& mesh);

// InvalidArgument unless no two triangles of the (closed, valid) mesh cross
// each other (CGAL's self_intersections; triangles sharing an edge or a
// vertex may touch there), naming the first pairs and where they are. About
// a second for 75 k triangles.
void CheckSelfIntersections(const microgeom::Mesh& mesh);

// The signed volume enclosed by the triangles (divergence theorem, in double),
// in the mesh's units cubed; positive for outward normals.
double MeshVolume(const microgeom::Mesh& mesh);

// One layer's gray values over the part of the image where they may be
// non-zero: pixels (x0 + i, y0 + j) of the full image (row 0 at the top, after
// mirroring) for i < width, j < height; everything outside is 0.
struct LayerRegion {
    int x0 = 0, y0 = 0, width = 0, height = 0;
    std::vector<float> gray;  // width × height, row by row; voxel fractions, not clamped
    float at(int i, int j) const { return gray[static_cast<std::size_t>(j) * width + i]; }
    bool empty() const { return gray.empty(); }
};

class Slicer {
  public:
    // `mesh` in µm on the platform (PlaceOnPlatform); it is copied. Throws
    // InvalidArgument for bad options or a profile (CheckPrinterProfile), a
    // mesh that leaves the build area or lies below z = 0; RuntimeFailure if
    // Embree fails (kRay).
    Slicer(const microgeom::Mesh& mesh, const PrinterProfile& printer,
           const SliceOptions& options = {});
    ~Slicer();
    Slicer(Slicer&&) noexcept;
    Slicer& operator=(Slicer&&) noexcept;

    // Layers cover z ∈ [k·τ, (k+1)·τ] for k < layer_count(): enough to hold
    // the mesh's top (a top within 1e-9 τ of a layer boundary adds no layer).
    int layer_count() const;
    // Layer `index` in [0, layer_count()); thread-safe.
    LayerRegion Layer(int index) const;

    const PrinterProfile& printer() const;
    const SliceOptions& options() const;
    // Number of (triangle, layer) pairs the per-layer index holds.
    std::size_t index_size() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace microscatter::dlp
