// Surface metrics (metrics.h). Sums over triangles use TBB's deterministic
// reduction with a fixed grain, so results do not depend on thread timing.
#include "microscatter/microgeom/metrics.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdint>
#include <limits>
#include <numeric>
#include <unsupported/Eigen/FFT>
#include <utility>

#include "huge_pages.h"
#include "microscatter/core/error.h"

namespace microscatter::microgeom {

namespace {

constexpr std::size_t kGrain = 1 << 14;
constexpr double kPi = 3.14159265358979323846;
// |unit normal z| at or below this is a vertical triangle (metrics.h).
constexpr double kVerticalNz = 1e-6;

std::string Label(const Mesh& mesh) { return mesh.source.empty() ? "mesh" : mesh.source; }

struct D3 {
    double x, y, z;
};
D3 ToD3(const Vec3f& v) { return {v.x, v.y, v.z}; }
D3 operator-(const D3& a, const D3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
D3 operator*(const D3& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
D3 Cross(const D3& a, const D3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double Dot(const D3& a, const D3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
double Norm(const D3& a) { return std::sqrt(Dot(a, a)); }

// e₁ × e₂ of triangle t (twice the area vector, counter-clockwise corners).
D3 AreaVector2(const Mesh& mesh, std::size_t t) {
    const Triangle& tri = mesh.triangles[t];
    const D3 p0 = ToD3(mesh.positions[tri[0]]);
    return Cross(ToD3(mesh.positions[tri[1]]) - p0, ToD3(mesh.positions[tri[2]]) - p0);
}

template <typename Value, typename Body>
Value SumOverTriangles(const Mesh& mesh, Value zero, Body body) {
    return tbb::parallel_deterministic_reduce(
        tbb::blocked_range<std::size_t>(0, mesh.triangles.size(), kGrain), zero,
        [&](const tbb::blocked_range<std::size_t>& range, Value acc) {
            for (std::size_t t = range.begin(); t != range.end(); ++t) body(t, acc);
            return acc;
        },
        [](Value a, const Value& b) {
            a += b;
            return a;
        });
}

void RequireTriangles(const Mesh& mesh) {
    if (mesh.triangles.empty()) {
        throw InvalidArgument(fmt::format("{}: the mesh has no triangles", Label(mesh)));
    }
    CheckIndices(mesh);
}

}  // namespace

double SurfaceArea(const Mesh& mesh) {
    CheckIndices(mesh);
    return SumOverTriangles(
        mesh, 0.0, [&](std::size_t t, double& acc) { acc += 0.5 * Norm(AreaVector2(mesh, t)); });
}

// C5 Eq. 21 with ωi = n: the projection of the visible surface onto the
// reference plane, computed as the net signed projection (see metrics.h).
double ProjectedArea(const Mesh& mesh) {
    CheckIndices(mesh);
    return SumOverTriangles(
        mesh, 0.0, [&](std::size_t t, double& acc) { acc += 0.5 * AreaVector2(mesh, t).z; });
}

double UpwardProjectedArea(const Mesh& mesh) {
    CheckIndices(mesh);
    return SumOverTriangles(mesh, 0.0, [&](std::size_t t, double& acc) {
        const double z = AreaVector2(mesh, t).z;
        if (z > 0.0) acc += 0.5 * z;
    });
}

// C5 Appendix A ("find the radius r of the bounding sphere"): Ritter (1990),
// "An efficient bounding sphere", Graphics Gems, against the box-centred one.
BoundingSphere ComputeBoundingSphere(const Mesh& mesh) {
    BoundingSphere best;
    const auto& p = mesh.positions;
    if (p.empty()) return best;
    auto farthest_distance = [&](const D3& c) {
        double d2 = 0.0;
        for (const Vec3f& v : p) d2 = std::max(d2, Dot(ToD3(v) - c, ToD3(v) - c));
        return std::sqrt(d2);
    };
    const Box3 box = Bounds(mesh);
    const D3 box_center = {0.5 * (static_cast<double>(box.min.x) + box.max.x),
                           0.5 * (static_cast<double>(box.min.y) + box.max.y),
                           0.5 * (static_cast<double>(box.min.z) + box.max.z)};
    const double box_radius = farthest_distance(box_center);

    auto farthest_from = [&](const D3& c) {
        std::size_t index = 0;
        double d2 = -1.0;
        for (std::size_t k = 0; k < p.size(); ++k) {
            const double e = Dot(ToD3(p[k]) - c, ToD3(p[k]) - c);
            if (e > d2) {
                d2 = e;
                index = k;
            }
        }
        return ToD3(p[index]);
    };
    const D3 a = farthest_from(ToD3(p[0]));
    const D3 b = farthest_from(a);
    D3 c = {0.5 * (a.x + b.x), 0.5 * (a.y + b.y), 0.5 * (a.z + b.z)};
    double r = 0.5 * Norm(b - a);
    for (const Vec3f& v : p) {
        const D3 q = ToD3(v);
        const double d = Norm(q - c);
        if (d > r) {
            const double grown = 0.5 * (r + d);
            const double shift = (grown - r) / d;
            c = {c.x + (q.x - c.x) * shift, c.y + (q.y - c.y) * shift, c.z + (q.z - c.z) * shift};
            r = grown;
        }
    }
    // The radius is re-measured so that every vertex is inside in this
    // arithmetic, whatever the rounding of the growth steps.
    const double ritter_radius = farthest_distance(c);
    if (ritter_radius < box_radius) {
        best.center_um[0] = c.x;
        best.center_um[1] = c.y;
        best.center_um[2] = c.z;
        best.radius_um = ritter_radius;
    } else {
        best.center_um[0] = box_center.x;
        best.center_um[1] = box_center.y;
        best.center_um[2] = box_center.z;
        best.radius_um = box_radius;
    }
    return best;
}

// ---------------------------------------------------------------------------
// Height parameters

namespace {

// ∫|f| / area over a triangle on which f is linear with corner values f0, f1,
// f2. If the signs differ, one corner (f0 after relabelling) is alone on its
// side of the zero line, which cuts its edges at t₁ = f0/(f0 − f1),
// t₂ = f0/(f0 − f2); the corner triangle has area t₁t₂ and mean f0/3, so
// ∫|f| = s0·(2·I_corner − I) with I = ∫f and s0 the lone corner's sign.
double MeanAbsLinear(double f0, double f1, double f2) {
    const double mean = (f0 + f1 + f2) / 3.0;
    const bool all_nonneg = f0 >= 0.0 && f1 >= 0.0 && f2 >= 0.0;
    const bool all_nonpos = f0 <= 0.0 && f1 <= 0.0 && f2 <= 0.0;
    if (all_nonneg || all_nonpos) return std::abs(mean);
    const int positive = (f0 > 0.0) + (f1 > 0.0) + (f2 > 0.0);
    // The lone corner: the only positive one, or else the only non-positive one.
    double lone = f0, u = f1, v = f2;
    auto lone_is = [&](double f) { return positive == 1 ? f > 0.0 : f <= 0.0; };
    if (lone_is(f1)) {
        lone = f1, u = f0, v = f2;
    } else if (lone_is(f2)) {
        lone = f2, u = f0, v = f1;
    }
    const double t1 = lone / (lone - u);
    const double t2 = lone / (lone - v);
    const double corner = t1 * t2 * lone / 3.0;
    return (lone > 0.0 ? 1.0 : -1.0) * (2.0 * corner - mean);
}

struct MomentSums {
    double weight = 0.0, z = 0.0;
    double min = std::numeric_limits<double>::infinity();
    double max = -std::numeric_limits<double>::infinity();
    MomentSums& operator+=(const MomentSums& o) {
        weight += o.weight;
        z += o.z;
        min = std::min(min, o.min);
        max = std::max(max, o.max);
        return *this;
    }
};

struct DeviationSums {
    double abs = 0.0, square = 0.0;
    DeviationSums& operator+=(const DeviationSums& o) {
        abs += o.abs;
        square += o.square;
        return *this;
    }
};

}  // namespace

// ISO 25178-2 Sa, Sq as integrals over the projected area, exact for the
// piecewise-linear surface (closed forms in metrics.h).
HeightStats MeshHeightStats(const Mesh& mesh) {
    RequireTriangles(mesh);
    const MomentSums m = SumOverTriangles(mesh, MomentSums{}, [&](std::size_t t, MomentSums& acc) {
        const double w = 0.5 * AreaVector2(mesh, t).z;
        if (w <= 0.0) return;
        const Triangle& tri = mesh.triangles[t];
        double sum = 0.0;
        for (std::uint32_t v : tri) {
            const double z = mesh.positions[v].z;
            sum += z;
            acc.min = std::min(acc.min, z);
            acc.max = std::max(acc.max, z);
        }
        acc.weight += w;
        acc.z += w * sum / 3.0;
    });
    if (!(m.weight > 0.0)) {
        throw InvalidArgument(fmt::format(
            "{}: no up-facing triangles, so no projected area to take heights over", Label(mesh)));
    }
    const double mean = m.z / m.weight;
    const DeviationSums d =
        SumOverTriangles(mesh, DeviationSums{}, [&](std::size_t t, DeviationSums& acc) {
            const double w = 0.5 * AreaVector2(mesh, t).z;
            if (w <= 0.0) return;
            const Triangle& tri = mesh.triangles[t];
            const double f0 = mesh.positions[tri[0]].z - mean;
            const double f1 = mesh.positions[tri[1]].z - mean;
            const double f2 = mesh.positions[tri[2]].z - mean;
            acc.square += w * (f0 * f0 + f1 * f1 + f2 * f2 + f0 * f1 + f1 * f2 + f2 * f0) / 6.0;
            acc.abs += w * MeanAbsLinear(f0, f1, f2);
        });
    HeightStats s;
    s.mean_um = mean;
    s.sa_um = d.abs / m.weight;
    s.sq_um = std::sqrt(std::max(0.0, d.square / m.weight));
    s.min_um = m.min;
    s.max_um = m.max;
    s.area_um2 = m.weight;
    return s;
}

// ISO 25178-2 Sa, Sq in the discrete form (equal weights per sample).
HeightStats HeightmapHeightStats(const Heightmap& heightmap) {
    CheckHeightmap(heightmap);
    const auto& z = heightmap.heights_um;
    using Range = tbb::blocked_range<std::size_t>;
    const std::size_t n = z.size();
    const double sum = tbb::parallel_deterministic_reduce(
        Range(0, n, kGrain), 0.0,
        [&](const Range& r, double acc) {
            for (std::size_t k = r.begin(); k != r.end(); ++k) acc += z[k];
            return acc;
        },
        std::plus<double>());
    const double mean = sum / static_cast<double>(n);
    const DeviationSums d = tbb::parallel_deterministic_reduce(
        Range(0, n, kGrain), DeviationSums{},
        [&](const Range& r, DeviationSums acc) {
            for (std::size_t k = r.begin(); k != r.end(); ++k) {
                const double f = z[k] - mean;
                acc.abs += std::abs(f);
                acc.square += f * f;
            }
            return acc;
        },
        [](DeviationSums a, const DeviationSums& b) { return a += b; });
    HeightStats s;
    s.mean_um = mean;
    s.sa_um = d.abs / static_cast<double>(n);
    s.sq_um = std::sqrt(d.square / static_cast<double>(n));
    const auto [lo, hi] = std::minmax_element(z.begin(), z.end());
    s.min_um = *lo;
    s.max_um = *hi;
    s.area_um2 = static_cast<double>(heightmap.width) * heightmap.pitch_x_um *
                 static_cast<double>(heightmap.height) * heightmap.pitch_y_um;
    return s;
}

// ---------------------------------------------------------------------------
// Heightfield test

namespace {

struct Tri2 {
    double x[3], y[3];
    double min_x, min_y, max_x, max_y;
};

Tri2 Project(const Mesh& mesh, std::size_t t) {
    Tri2 q{};
    for (int k = 0; k < 3; ++k) {
        const Vec3f& p = mesh.positions[mesh.triangles[t][static_cast<std::size_t>(k)]];
        q.x[k] = p.x;
        q.y[k] = p.y;
    }
    q.min_x = std::min({q.x[0], q.x[1], q.x[2]});
    q.max_x = std::max({q.x[0], q.x[1], q.x[2]});
    q.min_y = std::min({q.y[0], q.y[1], q.y[2]});
    q.max_y = std::max({q.y[0], q.y[1], q.y[2]});
    return q;
}

// True when the interiors overlap by more than `margin` along every
// candidate separating axis (the six edge normals): separating-axis theorem
// for convex polygons.
bool InteriorsOverlap(const Tri2& a, const Tri2& b, double margin) {
    for (const Tri2* t : {&a, &b}) {
        for (int e = 0; e < 3; ++e) {
            const int f = (e + 1) % 3;
            double nx = -(t->y[f] - t->y[e]);
            double ny = t->x[f] - t->x[e];
            const double len = std::hypot(nx, ny);
            if (len == 0.0) continue;
            nx /= len;
            ny /= len;
            double a_lo = std::numeric_limits<double>::infinity(), a_hi = -a_lo;
            double b_lo = a_lo, b_hi = -a_lo;
            for (int k = 0; k < 3; ++k) {
                const double pa = a.x[k] * nx + a.y[k] * ny;
                const double pb = b.x[k] * nx + b.y[k] * ny;
                a_lo = std::min(a_lo, pa);
                a_hi = std::max(a_hi, pa);
                b_lo = std::min(b_lo, pb);
                b_hi = std::max(b_hi, pb);
            }
            if (a_hi <= b_lo + margin || b_hi <= a_lo + margin) return false;
        }
    }
    return true;
}

bool ShareEdge(const Triangle& a, const Triangle& b) {
    int shared = 0;
    for (std::uint32_t u : a) {
        for (std::uint32_t v : b) shared += u == v;
    }
    return shared >= 2;
}

struct OverlapResult {
    std::size_t pairs = 0;
    std::pair<long long, long long> first = {-1, -1};
    OverlapResult& operator+=(const OverlapResult& o) {
        pairs += o.pairs;
        if (o.first.first >= 0 && (first.first < 0 || o.first < first)) first = o.first;
        return *this;
    }
};

}  // namespace

HeightfieldReport CheckHeightfield(const Mesh& mesh) {
    CheckIndices(mesh);
    HeightfieldReport report;
    const std::size_t n = mesh.triangles.size();
    std::vector<std::uint32_t> up;
    ResizeWithHugePages(up, n);
    up.clear();  // keeps the advised capacity
    for (std::size_t t = 0; t < n; ++t) {
        const D3 c = AreaVector2(mesh, t);
        const double len = Norm(c);
        const double nz = len > 0.0 ? c.z / len : 0.0;
        if (len == 0.0 || std::abs(nz) <= kVerticalNz) {
            ++report.vertical_triangles;
        } else if (nz < 0.0) {
            if (report.downward_triangles++ == 0) report.first_downward = static_cast<long long>(t);
        } else {
            up.push_back(static_cast<std::uint32_t>(t));
        }
    }
    if (up.size() >= 2) {
        // Uniform grid over the up-facing triangles' footprint, cells about
        // one typical triangle across; pairs sharing a cell are tested once,
        // in the cell holding the lower-left corner of their boxes' overlap.
        double min_x = std::numeric_limits<double>::infinity(), min_y = min_x;
        double max_x = -min_x, max_y = -min_x, size_sum = 0.0;
        for (std::uint32_t t : up) {
            const Tri2 q = Project(mesh, t);
            min_x = std::min(min_x, q.min_x);
            min_y = std::min(min_y, q.min_y);
            max_x = std::max(max_x, q.max_x);
            max_y = std::max(max_y, q.max_y);
            size_sum += std::max(q.max_x - q.min_x, q.max_y - q.min_y);
        }
        const double extent = std::max(max_x - min_x, max_y - min_y);
        const double margin = 1e-6 * extent;
        double cell = std::max(size_sum / static_cast<double>(up.size()), 1e-9 * extent);
        auto cells_along = [&](double length) {
            return static_cast<std::size_t>(std::floor(length / cell)) + 1;
        };
        // At most ~2 cells per triangle, so memory stays proportional to it.
        while (static_cast<double>(cells_along(max_x - min_x)) *
                   static_cast<double>(cells_along(max_y - min_y)) >
               2.0 * static_cast<double>(up.size()) + 16.0) {
            cell *= 1.5;
        }
        const std::size_t nx = cells_along(max_x - min_x);
        const std::size_t ny = cells_along(max_y - min_y);
        auto cell_x = [&](double x) {
            return std::min(nx - 1, static_cast<std::size_t>(std::max(0.0, (x - min_x) / cell)));
        };
        auto cell_y = [&](double y) {
            return std::min(ny - 1, static_cast<std::size_t>(std::max(0.0, (y - min_y) / cell)));
        };
        std::vector<std::size_t> start;
        ResizeWithHugePages(start, nx * ny + 1);
        for (std::uint32_t t : up) {
            const Tri2 q = Project(mesh, t);
            for (std::size_t cy = cell_y(q.min_y); cy <= cell_y(q.max_y); ++cy) {
                for (std::size_t cx = cell_x(q.min_x); cx <= cell_x(q.max_x); ++cx) {
                    ++start[cy * nx + cx + 1];
                }
            }
        }
        std::partial_sum(start.begin(), start.end(), start.begin());
        std::vector<std::uint32_t> entries;
        ResizeWithHugePages(entries, start.back());
        std::vector<std::size_t> fill;
        ResizeWithHugePages(fill, nx * ny);
        std::copy(start.begin(), start.end() - 1, fill.begin());
        for (std::uint32_t t : up) {
            const Tri2 q = Project(mesh, t);
            for (std::size_t cy = cell_y(q.min_y); cy <= cell_y(q.max_y); ++cy) {
                for (std::size_t cx = cell_x(q.min_x); cx <= cell_x(q.max_x); ++cx) {
                    entries[fill[cy * nx + cx]++] = t;
                }
            }
        }
        using Range = tbb::blocked_range<std::size_t>;
        const OverlapResult overlaps = tbb::parallel_deterministic_reduce(
            Range(0, nx * ny, 1024), OverlapResult{},
            [&](const Range& range, OverlapResult acc) {
                std::vector<Tri2> local;
                for (std::size_t c = range.begin(); c != range.end(); ++c) {
                    const std::size_t begin = start[c], end = start[c + 1];
                    if (end - begin < 2) continue;
                    local.clear();
                    for (std::size_t e = begin; e < end; ++e) {
                        local.push_back(Project(mesh, entries[e]));
                    }
                    const std::size_t cx = c % nx, cy = c / nx;
                    for (std::size_t a = 0; a < local.size(); ++a) {
                        for (std::size_t b = a + 1; b < local.size(); ++b) {
                            const Tri2& qa = local[a];
                            const Tri2& qb = local[b];
                            if (qa.max_x <= qb.min_x || qb.max_x <= qa.min_x ||
                                qa.max_y <= qb.min_y || qb.max_y <= qa.min_y) {
                                continue;
                            }
                            if (cell_x(std::max(qa.min_x, qb.min_x)) != cx ||
                                cell_y(std::max(qa.min_y, qb.min_y)) != cy) {
                                continue;  // tested in another cell
                            }
                            const std::uint32_t ta = entries[begin + a];
                            const std::uint32_t tb = entries[begin + b];
                            if (ShareEdge(mesh.triangles[ta], mesh.triangles[tb])) continue;
                            if (!InteriorsOverlap(qa, qb, margin)) continue;
                            ++acc.pairs;
                            const std::pair<long long, long long> pair = {std::min(ta, tb),
                                                                          std::max(ta, tb)};
                            if (acc.first.first < 0 || pair < acc.first) acc.first = pair;
                        }
                    }
                }
                return acc;
            },
            [](OverlapResult a, const OverlapResult& b) { return a += b; });
        report.overlapping_pairs = overlaps.pairs;
        report.first_overlap[0] = overlaps.first.first;
        report.first_overlap[1] = overlaps.first.second;
    }
    report.is_heightfield = report.downward_triangles == 0 && report.overlapping_pairs == 0;
    return report;
}

// ---------------------------------------------------------------------------
// Smallest feature from curvature

namespace {

// log10(R/µm) histogram: 100 bins per decade over [1e-6, 1e9] µm.
constexpr double kLogMin = -6.0;
constexpr double kLogMax = 9.0;
constexpr int kBinsPerDecade = 100;
constexpr std::size_t kBins = static_cast<std::size_t>((kLogMax - kLogMin) * kBinsPerDecade);

struct Histogram {
    std::vector<double> weight = std::vector<double>(kBins, 0.0);
    Histogram& operator+=(const Histogram& o) {
        for (std::size_t b = 0; b < kBins; ++b) weight[b] += o.weight[b];
        return *this;
    }
};

// Angle-weighted vertex normals (Bærentzen & Aanæs 2005), unit length; zero
// for vertices without non-degenerate triangles.
std::vector<D3> AngleWeightedNormals(const Mesh& mesh) {
    std::vector<D3> normals;
    ResizeWithHugePages(normals, mesh.positions.size());  // D3{} is zero
    for (const Triangle& tri : mesh.triangles) {
        const D3 p[3] = {ToD3(mesh.positions[tri[0]]), ToD3(mesh.positions[tri[1]]),
                         ToD3(mesh.positions[tri[2]])};
        const D3 c = Cross(p[1] - p[0], p[2] - p[0]);
        const double len = Norm(c);
        if (len == 0.0) continue;
        const D3 n = {c.x / len, c.y / len, c.z / len};
        for (int k = 0; k < 3; ++k) {
            const D3 u = p[(k + 1) % 3] - p[k];
            const D3 v = p[(k + 2) % 3] - p[k];
            const double angle = std::atan2(Norm(Cross(u, v)), Dot(u, v));
            D3& acc = normals[tri[static_cast<std::size_t>(k)]];
            acc = {acc.x + angle * n.x, acc.y + angle * n.y, acc.z + angle * n.z};
        }
    }
    for (D3& n : normals) {
        const double len = Norm(n);
        if (len > 0.0) n = {n.x / len, n.y / len, n.z / len};
    }
    return normals;
}

}  // namespace

double SmallestFeatureFromCurvature(const Mesh& mesh, double quantile) {
    if (!(quantile > 0.0 && quantile < 1.0)) {
        throw InvalidArgument(
            fmt::format("curvature quantile = {}; it must lie in (0, 1)", quantile));
    }
    RequireTriangles(mesh);
    const std::vector<D3> normals = AngleWeightedNormals(mesh);
    const Histogram histogram =
        SumOverTriangles(mesh, Histogram{}, [&](std::size_t t, Histogram& acc) {
            const Triangle& tri = mesh.triangles[t];
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t a = tri[static_cast<std::size_t>(k)];
                const std::uint32_t b = tri[static_cast<std::size_t>((k + 1) % 3)];
                // Each edge once: an interior edge of a consistently oriented
                // mesh appears as (a, b) in one triangle and (b, a) in the
                // other; about half of the boundary edges are kept, which
                // does not move the quantile noticeably.
                if (a >= b) continue;
                const D3& na = normals[a];
                const D3& nb = normals[b];
                if (Dot(na, na) == 0.0 || Dot(nb, nb) == 0.0) continue;
                const double angle = std::atan2(Norm(Cross(na, nb)), Dot(na, nb));
                if (angle <= 1e-6) continue;
                // The chord along the direction the normal turns in: on a
                // cylinder an edge slanted across the axis turns the normal as
                // much as its projection across the axis, not as its length.
                const D3 turn = nb * (1.0 / Norm(nb)) - na * (1.0 / Norm(na));
                const double chord =
                    std::abs(Dot(ToD3(mesh.positions[b]) - ToD3(mesh.positions[a]), turn)) /
                    Norm(turn);
                if (!(chord > 0.0)) continue;
                // Chord between two points whose normals differ by `angle` on a
                // circle of radius R: chord = 2R·sin(angle/2).
                const double radius = chord / (2.0 * std::sin(0.5 * angle));
                const double bin = (std::log10(radius) - kLogMin) * kBinsPerDecade;
                const auto index = static_cast<std::size_t>(
                    std::clamp(bin, 0.0, static_cast<double>(kBins) - 1.0));
                acc.weight[index] += chord;
            }
        });
    const double total = std::accumulate(histogram.weight.begin(), histogram.weight.end(), 0.0);
    if (!(total > 0.0)) return std::numeric_limits<double>::infinity();
    const double target = quantile * total;
    double cumulative = 0.0;
    for (std::size_t b = 0; b < kBins; ++b) {
        const double w = histogram.weight[b];
        if (cumulative + w >= target && w > 0.0) {
            // Interpolated inside the bin, linearly in log R.
            const double fraction = (target - cumulative) / w;
            const double log_r =
                kLogMin + (static_cast<double>(b) + fraction) / static_cast<double>(kBinsPerDecade);
            return 2.0 * std::pow(10.0, log_r);
        }
        cumulative += w;
    }
    return 2.0 * std::pow(10.0, kLogMax);
}

MeshMetrics ComputeMeshMetrics(const Mesh& mesh) {
    RequireTriangles(mesh);
    MeshMetrics m;
    m.vertices = mesh.vertex_count();
    m.triangles = mesh.triangle_count();
    m.area_um2 = SurfaceArea(mesh);
    m.projected_area_um2 = ProjectedArea(mesh);
    m.upward_projected_area_um2 = UpwardProjectedArea(mesh);
    m.bounds = Bounds(mesh);
    m.sphere = ComputeBoundingSphere(mesh);
    if (m.upward_projected_area_um2 > 0.0) m.heights = MeshHeightStats(mesh);
    m.heightfield = CheckHeightfield(mesh);
    m.smallest_feature_um = SmallestFeatureFromCurvature(mesh);
    struct EdgeRange {
        double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
        EdgeRange& operator+=(const EdgeRange& o) {
            lo = std::min(lo, o.lo);
            hi = std::max(hi, o.hi);
            return *this;
        }
    };
    const EdgeRange edges = SumOverTriangles(mesh, EdgeRange{}, [&](std::size_t t, EdgeRange& acc) {
        const Triangle& tri = mesh.triangles[t];
        for (int k = 0; k < 3; ++k) {
            const double length =
                Norm(ToD3(mesh.positions[tri[static_cast<std::size_t>(k)]]) -
                     ToD3(mesh.positions[tri[static_cast<std::size_t>((k + 1) % 3)]]));
            acc.lo = std::min(acc.lo, length);
            acc.hi = std::max(acc.hi, length);
        }
    });
    m.min_edge_um = edges.lo;
    m.max_edge_um = edges.hi;
    return m;
}

// ---------------------------------------------------------------------------
// Power spectra

namespace {

std::vector<double> HannWindow(int n) {
    std::vector<double> w(static_cast<std::size_t>(n), 1.0);
    if (n < 2) return w;
    // Periodic ("DFT-even") Hann: w(i) = sin²(πi/n).
    for (int i = 0; i < n; ++i) {
        const double s = std::sin(kPi * static_cast<double>(i) / static_cast<double>(n));
        w[static_cast<std::size_t>(i)] = s * s;
    }
    return w;
}

double MeanSquare(const std::vector<double>& w) {
    double s = 0.0;
    for (double v : w) s += v * v;
    return s / static_cast<double>(w.size());
}

}  // namespace

// Thesis Fig. 3.10 (2D FFT of a heightmap); normalisation as in metrics.h.
PowerSpectrum2D PowerSpectrum(const Heightmap& heightmap, SpectrumWindow window) {
    const HeightStats stats = HeightmapHeightStats(heightmap);  // also checks the map
    const int w = heightmap.width;
    const int h = heightmap.height;
    const auto W = static_cast<std::size_t>(w);
    const auto H = static_cast<std::size_t>(h);
    using Complex = std::complex<double>;
    std::vector<double> wx(W, 1.0), wy(H, 1.0);
    double window_power = 1.0;
    if (window == SpectrumWindow::kHann) {
        wx = HannWindow(w);
        wy = HannWindow(h);
        window_power = MeanSquare(wx) * MeanSquare(wy);
    }
    // data[k·W + i]: column i, row k counted from y = 0 (k = H − 1 − j).
    std::vector<Complex> data;
    ResizeWithHugePages(data, W * H);
    using Range = tbb::blocked_range<std::size_t>;
    tbb::parallel_for(Range(0, H, 16), [&](const Range& range) {
        Eigen::FFT<double> fft;
        std::vector<Complex> row(W), out(W);
        for (std::size_t k = range.begin(); k != range.end(); ++k) {
            const int j = h - 1 - static_cast<int>(k);
            for (std::size_t i = 0; i < W; ++i) {
                row[i] = Complex(
                    (heightmap.at(static_cast<int>(i), j) - stats.mean_um) * wx[i] * wy[k], 0.0);
            }
            fft.fwd(out.data(), row.data(), static_cast<Eigen::Index>(W));
            std::copy(out.begin(), out.end(), data.begin() + static_cast<std::ptrdiff_t>(k * W));
        }
    });
    PowerSpectrum2D spectrum;
    spectrum.width = w;
    spectrum.height = h;
    spectrum.df_x_per_um = 1.0 / (static_cast<double>(w) * heightmap.pitch_x_um);
    spectrum.df_y_per_um = 1.0 / (static_cast<double>(h) * heightmap.pitch_y_um);
    ResizeWithHugePages(spectrum.psd_um4, W * H);
    const double norm = heightmap.pitch_x_um * heightmap.pitch_y_um /
                        (static_cast<double>(W) * static_cast<double>(H) * window_power);
    tbb::parallel_for(Range(0, W, 16), [&](const Range& range) {
        Eigen::FFT<double> fft;
        std::vector<Complex> column(H), out(H);
        for (std::size_t u = range.begin(); u != range.end(); ++u) {
            for (std::size_t k = 0; k < H; ++k) column[k] = data[k * W + u];
            fft.fwd(out.data(), column.data(), static_cast<Eigen::Index>(H));
            const std::size_t c = (u + W / 2) % W;
            for (std::size_t v = 0; v < H; ++v) {
                const std::size_t r = (v + H / 2) % H;
                spectrum.psd_um4[r * W + c] = norm * std::norm(out[v]);
            }
        }
    });
    return spectrum;
}

RadialSpectrum RadialAverage(const PowerSpectrum2D& spectrum) {
    if (spectrum.width < 1 || spectrum.height < 1 ||
        spectrum.psd_um4.size() !=
            static_cast<std::size_t>(spectrum.width) * static_cast<std::size_t>(spectrum.height) ||
        !(spectrum.df_x_per_um > 0.0) || !(spectrum.df_y_per_um > 0.0)) {
        throw InvalidArgument(fmt::format("power spectrum of {}×{} with {} values is malformed",
                                          spectrum.width, spectrum.height,
                                          spectrum.psd_um4.size()));
    }
    RadialSpectrum radial;
    radial.df_per_um = std::max(spectrum.df_x_per_um, spectrum.df_y_per_um);
    auto bin_of = [&](int c, int r) {
        const double f = std::hypot(spectrum.FrequencyX(c), spectrum.FrequencyY(r));
        return static_cast<std::size_t>(std::floor(f / radial.df_per_um + 0.5));
    };
    std::size_t bins = 0;
    for (int r = 0; r < spectrum.height; ++r) {
        for (int c = 0; c < spectrum.width; ++c) bins = std::max(bins, bin_of(c, r) + 1);
    }
    std::vector<double> sum(bins, 0.0);
    radial.counts.assign(bins, 0);
    for (int r = 0; r < spectrum.height; ++r) {
        for (int c = 0; c < spectrum.width; ++c) {
            const std::size_t b = bin_of(c, r);
            sum[b] += spectrum.at(c, r);
            ++radial.counts[b];
        }
    }
    radial.frequency_per_um.resize(bins);
    radial.psd_um4.resize(bins);
    for (std::size_t b = 0; b < bins; ++b) {
        radial.frequency_per_um[b] = static_cast<double>(b) * radial.df_per_um;
        radial.psd_um4[b] =
            radial.counts[b] > 0 ? sum[b] / static_cast<double>(radial.counts[b]) : 0.0;
    }
    return radial;
}

double SmallestFeatureFromSpectrum(const Heightmap& heightmap, double power_fraction) {
    if (!(power_fraction > 0.0 && power_fraction <= 1.0)) {
        throw InvalidArgument(
            fmt::format("spectral power fraction = {}; it must lie in (0, 1]", power_fraction));
    }
    const PowerSpectrum2D spectrum = PowerSpectrum(heightmap);
    std::vector<std::pair<double, double>> power;  // (|f|, PSD·Δf²)
    power.reserve(spectrum.psd_um4.size());
    const double cell = spectrum.df_x_per_um * spectrum.df_y_per_um;
    double total = 0.0;
    for (int r = 0; r < spectrum.height; ++r) {
        for (int c = 0; c < spectrum.width; ++c) {
            const double p = spectrum.at(c, r) * cell;
            if (p <= 0.0) continue;
            power.emplace_back(std::hypot(spectrum.FrequencyX(c), spectrum.FrequencyY(r)), p);
            total += p;
        }
    }
    if (!(total > 0.0)) return std::numeric_limits<double>::infinity();
    std::sort(power.begin(), power.end());
    const double target = power_fraction * total;
    double cumulative = 0.0;
    for (const auto& [f, p] : power) {
        cumulative += p;
        // The relative slack absorbs rounding in the sum, so that a fraction of
        // 1 ends at the last frequency rather than past it.
        if (cumulative >= target * (1.0 - 1e-12) && f > 0.0) return 0.5 / f;
    }
    return 0.5 / power.back().first;
}

}  // namespace microscatter::microgeom
