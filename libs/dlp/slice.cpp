// Grayscale slicing (slice.h): preparation, the per-layer index and the
// raster engine. The ray engine is in ray_engine.cpp.
#include "microscatter/dlp/slice.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "coverage.h"
#include "microscatter/core/error.h"
#include "microscatter/microgeom/io.h"
#include "ray_engine.h"

namespace microscatter::dlp {

using detail::GridPoint;

std::string_view AntialiasingName(Antialiasing aa) {
    switch (aa) {
        case Antialiasing::k2D:
            return "2d";
        case Antialiasing::kSubslices:
            return "3d";
        case Antialiasing::kExact:
            return "exact";
    }
    return "?";
}

Antialiasing ParseAntialiasing(std::string_view text) {
    if (text == "2d") return Antialiasing::k2D;
    if (text == "3d") return Antialiasing::kSubslices;
    if (text == "exact") return Antialiasing::kExact;
    throw InvalidArgument(fmt::format("--aa '{}': expected 2d, 3d or exact", text));
}

std::string_view EngineName(Engine engine) { return engine == Engine::kRaster ? "raster" : "ray"; }

Engine ParseEngine(std::string_view text) {
    if (text == "raster") return Engine::kRaster;
    if (text == "ray") return Engine::kRay;
    throw InvalidArgument(fmt::format("--engine '{}': expected raster or ray", text));
}

void CheckSliceOptions(const SliceOptions& o) {
    if (o.subslices < 1 || o.subslices > 4096) {
        throw InvalidArgument(fmt::format("subslices = {} is outside [1, 4096]", o.subslices));
    }
    if (o.engine == Engine::kRay && o.aa != Antialiasing::kExact) {
        throw InvalidArgument(fmt::format(
            "--aa {} with the ray engine: its rays are exact in z (use --aa exact, the default, "
            "and --ray-samples for x and y); 2d and 3d are raster modes",
            AntialiasingName(o.aa)));
    }
    if (o.ray_samples < 1 || o.ray_samples > 64) {
        throw InvalidArgument(
            fmt::format("ray samples per axis = {} is outside [1, 64]", o.ray_samples));
    }
}

microgeom::Mesh PlaceOnPlatform(const microgeom::Mesh& mesh, const PrinterProfile& printer,
                                const Placement& placement) {
    CheckPrinterProfile(printer);
    if (mesh.empty())
        throw InvalidArgument(fmt::format("{}: the mesh has no triangles", mesh.source));
    if (!(std::isfinite(placement.scale) && placement.scale > 0)) {
        throw InvalidArgument(
            fmt::format("scale = {} must be finite and > 0 (mesh units to µm)", placement.scale));
    }
    const microgeom::Box3 box = microgeom::Bounds(mesh);
    const double s = placement.scale;
    const double size_x = (double{box.max.x} - box.min.x) * s;
    const double size_y = (double{box.max.y} - box.min.y) * s;
    const double size_z = (double{box.max.z} - box.min.z) * s;
    const double area_x = printer.build_width_um(), area_y = printer.build_height_um();
    const double x0 = placement.center ? 0.5 * (area_x - size_x) : placement.x_um;
    const double y0 = placement.center ? 0.5 * (area_y - size_y) : placement.y_um;
    if (size_x > area_x || size_y > area_y || x0 < 0 || y0 < 0 || x0 + size_x > area_x ||
        y0 + size_y > area_y) {
        throw InvalidArgument(fmt::format(
            "{}: the mesh ({:.6g} × {:.6g} × {:.6g} µm at scale {}, placed at x {:.6g}, y "
            "{:.6g} µm) does not fit the build area of '{}' ({:.6g} × {:.6g} µm, {}×{} pixels "
            "of {} µm)",
            mesh.source, size_x, size_y, size_z, s, x0, y0, printer.name, area_x, area_y,
            printer.resolution_x, printer.resolution_y, printer.pixel_pitch_um));
    }
    microgeom::Mesh placed = mesh;
    placed.normals.clear();
    placed.normal_kind = microgeom::NormalKind::kNone;
    for (microgeom::Vec3f& p : placed.positions) {
        p.x = static_cast<float>((double{p.x} - box.min.x) * s + x0);
        p.y = static_cast<float>((double{p.y} - box.min.y) * s + y0);
        p.z = static_cast<float>((double{p.z} - box.min.z) * s);
    }
    // Float rounding may push an extreme a hair past the build area's edge.
    for (microgeom::Vec3f& p : placed.positions) {
        p.x = std::clamp(p.x, 0.0f, static_cast<float>(area_x));
        p.y = std::clamp(p.y, 0.0f, static_cast<float>(area_y));
    }
    return placed;
}

void CheckClosedMesh(const microgeom::Mesh& mesh) {
    const microgeom::ValidationReport report = microgeom::Validate(mesh);
    if (report.has_errors() || !report.closed()) {
        throw InvalidArgument(fmt::format(
            "{}: cannot slice a mesh that is not closed and consistently oriented (it would "
            "not bound a volume):\n{}",
            mesh.source, report.Summary()));
    }
}

double MeshVolume(const microgeom::Mesh& mesh) {
    microgeom::CheckIndices(mesh);
    double sum = 0.0;
    for (const microgeom::Triangle& t : mesh.triangles) {
        const microgeom::Vec3f& a = mesh.positions[t[0]];
        const microgeom::Vec3f& b = mesh.positions[t[1]];
        const microgeom::Vec3f& c = mesh.positions[t[2]];
        // a · (b × c) / 6: the signed volume of the tetrahedron with the origin.
        const double bx = b.x, by = b.y, bz = b.z, cx = c.x, cy = c.y, cz = c.z;
        sum += a.x * (by * cz - bz * cy) + a.y * (bz * cx - bx * cz) + a.z * (bx * cy - by * cx);
    }
    return sum / 6.0;
}

// ---------------------------------------------------------------------------

struct Slicer::Impl {
    PrinterProfile printer;
    SliceOptions options;
    std::vector<GridPoint> vertices;  // grid units: x, y in pixels (y up), z in layers
    std::vector<std::array<unsigned, 3>> triangles;
    // Triangles of layer k: index[layer_start[k] .. layer_start[k + 1]).
    std::vector<std::size_t> layer_start;
    std::vector<unsigned> index;
    int layers = 0;
    std::unique_ptr<detail::RayEngine> ray;

    LayerRegion RasterLayer(int layer) const;
};

namespace {

// A top within this many layers above a boundary needs no further layer.
constexpr double kLayerSlack = 1e-9;

}  // namespace

Slicer::Slicer(const microgeom::Mesh& mesh, const PrinterProfile& printer,
               const SliceOptions& options)
    : impl_(std::make_unique<Impl>()) {
    CheckPrinterProfile(printer);
    CheckSliceOptions(options);
    microgeom::CheckIndices(mesh);
    if (mesh.empty())
        throw InvalidArgument(fmt::format("{}: the mesh has no triangles", mesh.source));
    Impl& m = *impl_;
    m.printer = printer;
    m.options = options;
    const double pitch = printer.pixel_pitch_um, tau = printer.layer_um;
    const double w = printer.resolution_x, h = printer.resolution_y;
    m.vertices.resize(mesh.positions.size());
    double z_max = 0.0;
    for (std::size_t k = 0; k < mesh.positions.size(); ++k) {
        const microgeom::Vec3f& p = mesh.positions[k];
        GridPoint g{p.x / pitch, p.y / pitch, p.z / tau};
        if (!(g.x >= 0 && g.x <= w && g.y >= 0 && g.y <= h && g.z >= 0 && std::isfinite(g.z))) {
            throw InvalidArgument(fmt::format(
                "{}: vertex {} at ({}, {}, {}) µm is outside the build volume [0, {}] × [0, {}] "
                "× [0, ∞) µm (place the mesh with PlaceOnPlatform)",
                mesh.source, k, p.x, p.y, p.z, printer.build_width_um(),
                printer.build_height_um()));
        }
        m.vertices[k] = g;
        z_max = std::max(z_max, g.z);
    }
    m.layers = std::max(1, static_cast<int>(std::ceil(z_max - kLayerSlack)));
    // The per-layer index: triangle t belongs to layers floor(z_min) ..
    // ceil(z_max) − 1, the slabs its z range overlaps (a flat one at a
    // boundary to the slab above it, where it adds nothing).
    m.triangles.resize(mesh.triangles.size());
    std::vector<std::pair<int, int>> span(mesh.triangles.size());
    std::vector<std::size_t> counts(static_cast<std::size_t>(m.layers) + 1, 0);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const microgeom::Triangle& tri = mesh.triangles[t];
        m.triangles[t] = {tri[0], tri[1], tri[2]};
        double lo = m.vertices[tri[0]].z, hi = lo;
        for (int c = 1; c < 3; ++c) {
            lo = std::min(lo, m.vertices[tri[c]].z);
            hi = std::max(hi, m.vertices[tri[c]].z);
        }
        const int first = std::min(static_cast<int>(std::floor(lo)), m.layers - 1);
        const int last =
            std::min(std::max(first, static_cast<int>(std::ceil(hi)) - 1), m.layers - 1);
        span[t] = {first, last};
        for (int k = first; k <= last; ++k) ++counts[k];
    }
    m.layer_start.assign(static_cast<std::size_t>(m.layers) + 1, 0);
    for (int k = 0; k < m.layers; ++k) m.layer_start[k + 1] = m.layer_start[k] + counts[k];
    m.index.resize(m.layer_start.back());
    std::vector<std::size_t> fill(m.layer_start.begin(), m.layer_start.end() - 1);
    for (std::size_t t = 0; t < span.size(); ++t) {
        for (int k = span[t].first; k <= span[t].second; ++k) {
            m.index[fill[k]++] = static_cast<unsigned>(t);
        }
    }
    if (options.engine == Engine::kRay) {
        m.ray = std::make_unique<detail::RayEngine>(mesh, printer, options, m.layers);
    }
}

Slicer::~Slicer() = default;
Slicer::Slicer(Slicer&&) noexcept = default;
Slicer& Slicer::operator=(Slicer&&) noexcept = default;

int Slicer::layer_count() const { return impl_->layers; }
const PrinterProfile& Slicer::printer() const { return impl_->printer; }
const SliceOptions& Slicer::options() const { return impl_->options; }
std::size_t Slicer::index_size() const { return impl_->index.size(); }

LayerRegion Slicer::Layer(int layer) const {
    if (layer < 0 || layer >= impl_->layers) {
        throw InvalidArgument(fmt::format("layer {} is outside [0, {})", layer, impl_->layers));
    }
    if (impl_->ray) return impl_->ray->Layer(layer);
    return impl_->RasterLayer(layer);
}

LayerRegion Slicer::Impl::RasterLayer(int layer) const {
    const std::size_t begin = layer_start[layer], end = layer_start[layer + 1];
    LayerRegion out;
    if (begin == end) return out;
    // The region: the pixels under the layer's triangles.
    double x_lo = std::numeric_limits<double>::max(), y_lo = x_lo;
    double x_hi = -x_lo, y_hi = -x_lo;
    for (std::size_t k = begin; k < end; ++k) {
        for (unsigned v : triangles[index[k]]) {
            x_lo = std::min(x_lo, vertices[v].x);
            x_hi = std::max(x_hi, vertices[v].x);
            y_lo = std::min(y_lo, vertices[v].y);
            y_hi = std::max(y_hi, vertices[v].y);
        }
    }
    const int i0 = std::max(0, static_cast<int>(std::floor(x_lo)));
    const int j0 = std::max(0, static_cast<int>(std::floor(y_lo)));
    const int i1 = std::min(printer.resolution_x, static_cast<int>(std::floor(x_hi)) + 1);
    const int j1 = std::min(printer.resolution_y, static_cast<int>(std::floor(y_hi)) + 1);
    const int w = i1 - i0, h = j1 - j0;
    if (w <= 0 || h <= 0) return out;

    thread_local detail::Region region;
    thread_local std::vector<GridPoint> polygon;
    const bool exact = options.aa == Antialiasing::kExact;
    region.Reset(w, h);
    // Cross-sections: one at the middle (2D), K at the subslice midpoints, or
    // one at the top (exact, which adds the surface integrals below).
    const int planes = options.aa == Antialiasing::kSubslices ? options.subslices : 1;
    const double weight = 1.0 / planes;
    for (std::size_t k = begin; k < end; ++k) {
        const auto& tri = triangles[index[k]];
        std::array<const GridPoint*, 3> v;
        for (int c = 0; c < 3; ++c) {
            const GridPoint& g = vertices[tri[c]];
            v[c] = &g;
        }
        // Shift into the region (x, y) without copying: a local triangle.
        GridPoint local[3];
        for (int c = 0; c < 3; ++c) local[c] = {v[c]->x - i0, v[c]->y - j0, v[c]->z};
        const std::array<const GridPoint*, 3> lv = {&local[0], &local[1], &local[2]};
        std::array<double, 4> seg;
        for (int p = 0; p < planes; ++p) {
            double zc;
            switch (options.aa) {
                case Antialiasing::k2D:
                    zc = layer + 0.5;
                    break;
                case Antialiasing::kSubslices:
                    zc = layer + (p + 0.5) / planes;
                    break;
                default:
                    zc = layer + 1.0;
                    break;
            }
            if (detail::CrossSection(lv, tri, zc, seg)) {
                region.AddSegment(seg[0], seg[1], seg[2], seg[3], weight);
            }
        }
        if (exact) {
            detail::ClipToSlab(lv, layer, polygon);
            region.AddLinearIntegral(polygon);
        }
    }
    // Grid row j (y up) is image row H − 1 − j; mirroring as the profile says.
    out.width = w;
    out.height = h;
    out.x0 = printer.mirror_x ? printer.resolution_x - i1 : i0;
    out.y0 = printer.mirror_y ? j0 : printer.resolution_y - j1;
    out.gray.resize(static_cast<std::size_t>(w) * h);
    region.Resolve(out.gray.data(), printer.mirror_x, !printer.mirror_y);
    return out;
}

}  // namespace microscatter::dlp
