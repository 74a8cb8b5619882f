#include "microscatter/microgeom/subdivide.h"

#include <CGAL/subdivision_method_3.h>
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "cgal_bridge.h"
#include "microscatter/core/error.h"
#include "microscatter/microgeom/normals.h"

namespace microscatter::microgeom {

namespace {

std::string Name(const Mesh& mesh) { return mesh.source.empty() ? "mesh" : mesh.source; }

// Squared length in double. Differences of floats are exact in double, so an
// edge and its copy shifted by a tile period (one coordinate difference zero
// on both) get bit-identical lengths and the same split decision.
double Length2(const Vec3f& a, const Vec3f& b) {
    const double dx = double{b.x} - double{a.x};
    const double dy = double{b.y} - double{a.y};
    const double dz = double{b.z} - double{a.z};
    return dx * dx + dy * dy + dz * dz;
}

// Midpoint in double, rounded once to float: depends only on the two end
// points (not on their order), so shared and periodic copies agree.
Vec3f Midpoint(const Vec3f& a, const Vec3f& b) {
    return {static_cast<float>(0.5 * (double{a.x} + double{b.x})),
            static_cast<float>(0.5 * (double{a.y} + double{b.y})),
            static_cast<float>(0.5 * (double{a.z} + double{b.z}))};
}

Vec3f MeanNormal(const Vec3f& a, const Vec3f& b) {
    const double x = double{a.x} + double{b.x};
    const double y = double{a.y} + double{b.y};
    const double z = double{a.z} + double{b.z};
    const double length = std::sqrt(x * x + y * y + z * z);
    if (!(length > 0.0)) return a;  // opposite normals: no mean direction
    return {static_cast<float>(x / length), static_cast<float>(y / length),
            static_cast<float>(z / length)};
}

// Per triangle: bit k set when edge (tri[k], tri[k+1]) is marked; bits 4–5
// hold the index of the longest edge.
using Marks = std::uint8_t;
constexpr Marks kEdgeBits = 0x7;
int Longest(Marks m) { return m >> 4; }
int MarkedCount(Marks m) { return (m & 1) + ((m >> 1) & 1) + ((m >> 2) & 1); }

constexpr std::size_t kGrain = 4096;

// One pass of SubdivideToMaxEdge; false when no edge exceeds the bound.
bool SplitPass(Mesh& mesh, double max_edge2, bool interpolate_normals) {
    const std::vector<Vec3f>& p = mesh.positions;
    const std::vector<Triangle>& tris = mesh.triangles;
    const std::size_t n_tris = tris.size();
    const std::size_t n_verts = p.size();

    std::vector<Marks> marks(n_tris);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_tris, kGrain),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t t = r.begin(); t < r.end(); ++t) {
                              const Triangle& tri = tris[t];
                              double len2[3];
                              int longest = 0;
                              Marks m = 0;
                              for (int k = 0; k < 3; ++k) {
                                  len2[k] = Length2(p[tri[k]], p[tri[(k + 1) % 3]]);
                                  if (len2[k] > max_edge2) m = static_cast<Marks>(m | (1 << k));
                                  if (len2[k] > len2[longest]) longest = k;
                              }
                              marks[t] = static_cast<Marks>(m | (longest << 4));
                          }
                      });

    // Marked half-edges bucketed by their smaller vertex (CSR): each edge
    // appears once per triangle that has it.
    std::vector<std::uint32_t> offset(n_verts + 1, 0);
    std::size_t new_tris = n_tris;
    for (std::size_t t = 0; t < n_tris; ++t) {
        const Marks m = marks[t];
        if ((m & kEdgeBits) == 0) continue;
        new_tris += static_cast<std::size_t>(MarkedCount(m));
        for (int k = 0; k < 3; ++k) {
            if (m & (1 << k)) ++offset[std::min(tris[t][k], tris[t][(k + 1) % 3]) + 1];
        }
    }
    if (new_tris == n_tris) return false;
    for (std::size_t v = 0; v < n_verts; ++v) offset[v + 1] += offset[v];
    std::vector<std::uint32_t> other(offset[n_verts]);
    {
        std::vector<std::uint32_t> cursor(offset.begin(), offset.end() - 1);
        for (std::size_t t = 0; t < n_tris; ++t) {
            const Marks m = marks[t];
            if ((m & kEdgeBits) == 0) continue;
            for (int k = 0; k < 3; ++k) {
                if (!(m & (1 << k))) continue;
                const std::uint32_t u = tris[t][k], v = tris[t][(k + 1) % 3];
                other[cursor[std::min(u, v)]++] = std::max(u, v);
            }
        }
    }
    // Sort each bucket and number its distinct edges: new vertex ids in the
    // order (smaller vertex, larger vertex), whatever the order of the fill.
    std::vector<std::uint32_t> distinct(n_verts + 1, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_verts, kGrain),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t u = r.begin(); u < r.end(); ++u) {
                              auto* first = other.data() + offset[u];
                              auto* last = other.data() + offset[u + 1];
                              std::sort(first, last);
                              distinct[u + 1] =
                                  static_cast<std::uint32_t>(std::unique(first, last) - first);
                          }
                      });
    std::uint64_t total = n_verts;
    for (std::size_t u = 0; u < n_verts; ++u) {
        total += distinct[u + 1];
        distinct[u + 1] += distinct[u];
    }
    if (total > std::numeric_limits<std::uint32_t>::max()) {
        throw InvalidArgument(fmt::format(
            "{}: subdividing would need {} vertices, more than the {} that 32-bit indices "
            "address; use a larger max edge length",
            Name(mesh), total, std::numeric_limits<std::uint32_t>::max()));
    }
    // Midpoint id of marked edge (u, v): bucket of min(u, v) holds its distinct
    // partners first, sorted.
    auto midpoint_id = [&](std::uint32_t u, std::uint32_t v) {
        const std::uint32_t lo = std::min(u, v), hi = std::max(u, v);
        const std::uint32_t* first = other.data() + offset[lo];
        const std::uint32_t* last = first + (distinct[lo + 1] - distinct[lo]);
        const std::uint32_t* it = std::lower_bound(first, last, hi);
        return static_cast<std::uint32_t>(n_verts + distinct[lo] + (it - first));
    };

    mesh.positions.resize(total);
    if (interpolate_normals) mesh.normals.resize(total);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, n_verts, kGrain),
        [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t u = r.begin(); u < r.end(); ++u) {
                const std::uint32_t count = distinct[u + 1] - distinct[u];
                for (std::uint32_t i = 0; i < count; ++i) {
                    const std::uint32_t v = other[offset[u] + i];
                    const std::size_t id = n_verts + distinct[u] + i;
                    mesh.positions[id] = Midpoint(mesh.positions[u], mesh.positions[v]);
                    if (interpolate_normals) {
                        mesh.normals[id] = MeanNormal(mesh.normals[u], mesh.normals[v]);
                    }
                }
            }
        });

    // Children of each triangle at first[t] (exclusive prefix sum).
    std::vector<std::size_t> first(n_tris + 1, 0);
    for (std::size_t t = 0; t < n_tris; ++t) {
        first[t + 1] = first[t] + 1 + static_cast<std::size_t>(MarkedCount(marks[t]));
    }
    std::vector<Triangle> out(new_tris);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_tris, kGrain),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t t = r.begin(); t < r.end(); ++t) {
                              Triangle* child = out.data() + first[t];
                              const Marks m = marks[t];
                              if ((m & kEdgeBits) == 0) {
                                  child[0] = tris[t];
                                  continue;
                              }
                              // Rotate so that the longest edge (always marked) is a→b.
                              const int l = Longest(m);
                              const std::uint32_t a = tris[t][l], b = tris[t][(l + 1) % 3],
                                                  c = tris[t][(l + 2) % 3];
                              const bool split_bc = m & (1 << ((l + 1) % 3));
                              const bool split_ca = m & (1 << ((l + 2) % 3));
                              const std::uint32_t mab = midpoint_id(a, b);
                              if (split_bc && split_ca) {  // regular 1-to-4
                                  const std::uint32_t mbc = midpoint_id(b, c),
                                                      mca = midpoint_id(c, a);
                                  child[0] = {a, mab, mca};
                                  child[1] = {mab, b, mbc};
                                  child[2] = {mca, mbc, c};
                                  child[3] = {mab, mbc, mca};
                              } else if (split_bc) {  // bisect ab, then the child m b c at bc
                                  const std::uint32_t mbc = midpoint_id(b, c);
                                  child[0] = {a, mab, c};
                                  child[1] = {mab, b, mbc};
                                  child[2] = {mab, mbc, c};
                              } else if (split_ca) {  // bisect ab, then the child a m c at ca
                                  const std::uint32_t mca = midpoint_id(c, a);
                                  child[0] = {a, mab, mca};
                                  child[1] = {mab, c, mca};
                                  child[2] = {mab, b, c};
                              } else {  // bisect ab
                                  child[0] = {a, mab, c};
                                  child[1] = {mab, b, c};
                              }
                          }
                      });
    mesh.triangles = std::move(out);
    return true;
}

}  // namespace

double MaxEdgeLength(const Mesh& mesh) {
    CheckIndices(mesh);
    double longest2 = 0.0;
    for (const Triangle& tri : mesh.triangles) {
        for (int k = 0; k < 3; ++k) {
            longest2 = std::max(longest2,
                                Length2(mesh.positions[tri[k]], mesh.positions[tri[(k + 1) % 3]]));
        }
    }
    return std::sqrt(longest2);
}

// Thesis §3.3.1: "recursively subdivide triangles ... until no edge of a
// triangle has a spatial magnitude surpassing the desired value, e.g. 300nm".
// The thesis tessellates with OpenGL 4.5 and re-meshes; here longest-edge
// bisection (Rivara 1984) with regular 1-to-4 splits, see subdivide.h.
Mesh SubdivideToMaxEdge(const Mesh& mesh, double max_edge_um) {
    if (!std::isfinite(max_edge_um) || !(max_edge_um > 0.0)) {
        throw InvalidArgument(
            fmt::format("{}: max edge length {} µm is not allowed: it must be a finite number > 0",
                        Name(mesh), max_edge_um));
    }
    CheckIndices(mesh);
    // Before any work: a triangle with no edge longer than b has at most the
    // area √3/4 b² (equilateral), so the result has at least Σ A_t / (√3/4 b²)
    // triangles and about half as many vertices (Euler). Rejects bounds far
    // too small for the patch instead of running out of memory pass by pass.
    double min_triangles = 0.0;
    const double max_child_area = std::sqrt(3.0) / 4.0 * max_edge_um * max_edge_um;
    for (const Triangle& tri : mesh.triangles) {
        const Vec3f &a = mesh.positions[tri[0]], &b = mesh.positions[tri[1]],
                    &c = mesh.positions[tri[2]];
        const double ux = double{b.x} - a.x, uy = double{b.y} - a.y, uz = double{b.z} - a.z;
        const double vx = double{c.x} - a.x, vy = double{c.y} - a.y, vz = double{c.z} - a.z;
        const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
        min_triangles +=
            std::max(1.0, 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz) / max_child_area);
    }
    if (0.5 * min_triangles > static_cast<double>(std::numeric_limits<std::uint32_t>::max())) {
        throw InvalidArgument(fmt::format(
            "{}: max edge length {} µm would make at least {:.3g} triangles, more than 32-bit "
            "vertex indices address; use a larger max edge length",
            Name(mesh), max_edge_um, min_triangles));
    }
    Mesh out = mesh;
    const bool recompute = mesh.normal_kind == NormalKind::kAngleWeighted;
    const bool interpolate = !mesh.normals.empty() && !recompute;
    if (!interpolate) out.normals.clear();
    const double max_edge2 = max_edge_um * max_edge_um;
    // Every pass shortens the longest edge by at least √3/2 (a median is at
    // most √3/2 of the side it halves), so passes are few; the cap only
    // guards against a bound below float resolution, where midpoints round
    // onto end points.
    constexpr int kMaxPasses = 200;
    int pass = 0;
    while (SplitPass(out, max_edge2, interpolate)) {
        if (++pass == kMaxPasses) {
            throw InvalidArgument(fmt::format(
                "{}: max edge length {} µm is below what float coordinates resolve here; edges "
                "still longer after {} passes",
                Name(mesh), max_edge_um, kMaxPasses));
        }
    }
    if (recompute) AssignNormals(out, NormalKind::kAngleWeighted);
    return out;
}

// Loop 1987 ("Smooth subdivision surfaces based on triangles", MS thesis,
// Univ. of Utah), as implemented by CGAL's Loop_mask_3 (Warren's β for
// interior vertices, the cubic B-spline rule on borders).
Mesh LoopSubdivide(const Mesh& mesh, int iterations, LoopSubdivideReport* report) {
    constexpr int kMaxIterations = 10;
    if (iterations < 0 || iterations > kMaxIterations) {
        throw InvalidArgument(
            fmt::format("{}: {} Loop subdivision iterations are not allowed: the range is [0, {}]",
                        Name(mesh), iterations, kMaxIterations));
    }
    // Surface_mesh indexes half-edges with 32 bits: 3 T 4^n of them.
    const double halfedges = 3.0 * static_cast<double>(mesh.triangles.size()) *
                             std::pow(4.0, static_cast<double>(iterations));
    if (halfedges >= static_cast<double>(std::numeric_limits<std::uint32_t>::max())) {
        throw InvalidArgument(fmt::format(
            "{}: {} Loop iterations of {} triangles make {:.3g} half-edges, more than 32-bit "
            "indices address",
            Name(mesh), iterations, mesh.triangles.size(), halfedges));
    }
    Mesh input = mesh;
    input.normals.clear();  // new vertices would get no normal: recomputed or dropped below
    cgal_bridge::SurfaceMesh surface = cgal_bridge::ToSurfaceMesh(input);
    CGAL::Subdivision_method_3::Loop_subdivision(
        surface, CGAL::parameters::number_of_iterations(static_cast<unsigned int>(iterations)));
    Mesh out = cgal_bridge::FromSurfaceMesh(surface, mesh.source);
    out.tiling = mesh.tiling;
    const bool periodicity_lost = mesh.tiling.periodic && iterations > 0;
    if (periodicity_lost) out.tiling.periodic = false;
    if (report != nullptr) *report = LoopSubdivideReport{periodicity_lost};
    if (mesh.normal_kind == NormalKind::kAngleWeighted) {
        AssignNormals(out, NormalKind::kAngleWeighted);
    } else {
        out.normals.clear();
        out.normal_kind =
            mesh.normal_kind == NormalKind::kFace ? NormalKind::kFace : NormalKind::kNone;
    }
    return out;
}

}  // namespace microscatter::microgeom
