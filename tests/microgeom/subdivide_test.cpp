#include "microscatter/microgeom/subdivide.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <tuple>
#include <utility>
#include <vector>

#include "microscatter/core/error.h"
#include "microscatter/microgeom/normals.h"

namespace microscatter::microgeom {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct D3 {
    double x, y, z;
};
D3 ToD3(const Vec3f& p) { return {p.x, p.y, p.z}; }
D3 Sub(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
D3 Cross(D3 a, D3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double Dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
double Norm(D3 a) { return std::sqrt(Dot(a, a)); }

D3 AreaVector(const Mesh& m, const Triangle& t) {
    return Cross(Sub(ToD3(m.positions[t[1]]), ToD3(m.positions[t[0]])),
                 Sub(ToD3(m.positions[t[2]]), ToD3(m.positions[t[0]])));
}

double Area(const Mesh& m) {
    double sum = 0.0;
    for (const Triangle& t : m.triangles) sum += 0.5 * Norm(AreaVector(m, t));
    return sum;
}

double SignedVolume(const Mesh& m) {
    double sum = 0.0;
    for (const Triangle& t : m.triangles) {
        sum +=
            Dot(ToD3(m.positions[t[0]]), Cross(ToD3(m.positions[t[1]]), ToD3(m.positions[t[2]]))) /
            6.0;
    }
    return sum;
}

double MinAngleDeg(const Mesh& m) {
    double smallest = 180.0;
    for (const Triangle& t : m.triangles) {
        for (int k = 0; k < 3; ++k) {
            const D3 a = ToD3(m.positions[t[k]]);
            const D3 u = Sub(ToD3(m.positions[t[(k + 1) % 3]]), a);
            const D3 v = Sub(ToD3(m.positions[t[(k + 2) % 3]]), a);
            smallest = std::min(smallest, std::atan2(Norm(Cross(u, v)), Dot(u, v)) * 180.0 / kPi);
        }
    }
    return smallest;
}

// Undirected edges → how often each direction is used.
struct EdgeUse {
    int forward = 0;   // as (min, max)
    int backward = 0;  // as (max, min)
};
std::map<std::pair<std::uint32_t, std::uint32_t>, EdgeUse> Edges(const Mesh& m) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, EdgeUse> edges;
    for (const Triangle& t : m.triangles) {
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t u = t[k], v = t[(k + 1) % 3];
            EdgeUse& e = edges[{std::min(u, v), std::max(u, v)}];
            (u < v ? e.forward : e.backward)++;
        }
    }
    return edges;
}

struct Topology {
    long euler = 0;            // V − E + F over used vertices
    int bad_edges = 0;         // used twice in one direction, or by > 2 faces
    int border_edges = 0;      // used once
    double border_length = 0;  // total length of the border edges
    int unused_vertices = 0;
};

Topology Analyse(const Mesh& m) {
    Topology topo;
    const auto edges = Edges(m);
    std::vector<bool> used(m.positions.size(), false);
    for (const Triangle& t : m.triangles) {
        for (std::uint32_t v : t) used[v] = true;
    }
    const long v = std::count(used.begin(), used.end(), true);
    topo.unused_vertices = static_cast<int>(m.positions.size()) - static_cast<int>(v);
    topo.euler = v - static_cast<long>(edges.size()) + static_cast<long>(m.triangles.size());
    for (const auto& [key, use] : edges) {
        if (use.forward + use.backward == 1) {
            ++topo.border_edges;
            topo.border_length +=
                Norm(Sub(ToD3(m.positions[key.first]), ToD3(m.positions[key.second])));
        } else if (use.forward != 1 || use.backward != 1) {
            ++topo.bad_edges;
        }
    }
    return topo;
}

// Grid of cells × cells quads with pitches (px, py), interior vertices
// jittered by up to `jitter` of a pitch, heights z(x, y), alternating
// diagonals when `alternate` so that triangles of both orientations occur.
Mesh Grid(int cells_x, int cells_y, double px, double py, double jitter,
          const std::function<double(double, double)>& z, bool alternate = false,
          std::uint32_t seed = 1) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-jitter, jitter);
    Mesh m;
    m.source = "grid";
    const int nx = cells_x + 1, ny = cells_y + 1;
    for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
            double x = i * px, y = j * py;
            if (i > 0 && i < cells_x && j > 0 && j < cells_y) {
                x += u(rng) * px;
                y += u(rng) * py;
            }
            m.positions.push_back(
                {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z(x, y))});
        }
    }
    for (int j = 0; j < cells_y; ++j) {
        for (int i = 0; i < cells_x; ++i) {
            const auto a = static_cast<std::uint32_t>(j * nx + i);
            const std::uint32_t b = a + 1, c = a + static_cast<std::uint32_t>(nx) + 1,
                                d = a + static_cast<std::uint32_t>(nx);
            if (alternate && (i + j) % 2 == 1) {
                m.triangles.push_back({a, b, d});
                m.triangles.push_back({b, c, d});
            } else {
                m.triangles.push_back({a, b, c});
                m.triangles.push_back({a, c, d});
            }
        }
    }
    m.tiling.tile = {0.0, 0.0, cells_x * px, cells_y * py};
    return m;
}

double Flat(double, double) { return 0.0; }

Mesh Icosahedron() {
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    const std::vector<D3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                               {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                               {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    Mesh m;
    m.source = "icosahedron";
    for (const D3& p : v) {
        const double s = 1.0 / Norm(p);
        m.positions.push_back({static_cast<float>(s * p.x), static_cast<float>(s * p.y),
                               static_cast<float>(s * p.z)});
    }
    m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                   {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                   {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                   {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    return m;
}

void ExpectConformingCopyOf(const Mesh& in, const Mesh& out) {
    const Topology a = Analyse(in), b = Analyse(out);
    EXPECT_EQ(b.bad_edges, 0);
    EXPECT_EQ(b.unused_vertices, 0);
    EXPECT_EQ(b.euler, a.euler);
    // A T-junction leaves border edges inside the mesh: the border must be the
    // old one, split.
    EXPECT_NEAR(b.border_length, a.border_length, 1e-9 * std::max(1.0, a.border_length));
    // Original vertices keep their indices and positions.
    ASSERT_GE(out.positions.size(), in.positions.size());
    for (std::size_t v = 0; v < in.positions.size(); ++v) {
        EXPECT_EQ(out.positions[v].x, in.positions[v].x);
        EXPECT_EQ(out.positions[v].y, in.positions[v].y);
        EXPECT_EQ(out.positions[v].z, in.positions[v].z);
    }
}

TEST(SubdivideToMaxEdge, EveryEdgeWithinTheBound) {
    const std::vector<Mesh> meshes = {
        Grid(10, 10, 1.0, 1.0, 0.0, Flat),
        Grid(12, 7, 1.3, 0.7, 0.3, Flat, true),
        Grid(16, 16, 0.9, 0.9, 0.2,
             [](double x, double y) { return 2.0 * std::sin(x) * std::cos(0.7 * y); }),
        Icosahedron(),
    };
    for (const Mesh& in : meshes) {
        for (const double bound : {0.3, 0.11}) {
            SCOPED_TRACE(testing::Message() << in.source << " bound " << bound);
            const Mesh out = SubdivideToMaxEdge(in, bound);
            EXPECT_LE(MaxEdgeLength(out), bound);
            EXPECT_GT(out.triangles.size(), in.triangles.size());
            ExpectConformingCopyOf(in, out);
        }
    }
}

TEST(SubdivideToMaxEdge, KeepsASliverConforming) {
    // A long thin strip: edges of very different lengths in one triangle.
    Mesh in = Grid(3, 1, 7.0, 0.25, 0.0, Flat);
    const Mesh out = SubdivideToMaxEdge(in, 0.3);
    EXPECT_LE(MaxEdgeLength(out), 0.3);
    ExpectConformingCopyOf(in, out);
    EXPECT_NEAR(Area(out), Area(in), 1e-9 * Area(in));
}

TEST(SubdivideToMaxEdge, PreservesAreaOfPlanarPatches) {
    // New vertices lie on the old edges, so the area changes only by rounding
    // midpoints to float. On the axis-aligned borders of the flat patch that
    // moves them along the border (no change, 1e-15 measured); on the tilted
    // plane a border midpoint leaves its border line by up to half a float ulp
    // of z (6e-10 relative measured).
    const std::vector<Mesh> patches = {
        Grid(20, 20, 1.0, 1.0, 0.2, Flat, true, 7),
        Grid(
            15, 9, 1.1, 1.7, 0.2, [](double x, double y) { return 0.4 * x - 0.25 * y + 3.0; },
            false, 8),
    };
    for (const Mesh& in : patches) {
        // A patch, not a fold: every triangle faces up (else |area| is not additive).
        for (const Triangle& tri : in.triangles) ASSERT_GT(AreaVector(in, tri).z, 0.0);
        const Mesh out = SubdivideToMaxEdge(in, 0.3);
        const double a = Area(in), b = Area(out);
        EXPECT_NEAR(b, a, 1e-9 * a) << "relative change " << (b - a) / a;
    }
}

TEST(SubdivideToMaxEdge, KeepsOrientationAndVolumeOfAClosedMesh) {
    const Mesh in = Icosahedron();
    const Mesh out = SubdivideToMaxEdge(in, 0.2);
    const Topology t = Analyse(out);
    EXPECT_EQ(t.border_edges, 0);  // still closed
    EXPECT_EQ(t.bad_edges, 0);     // consistently oriented
    EXPECT_EQ(t.euler, 2);
    const double v0 = SignedVolume(in), v1 = SignedVolume(out);
    EXPECT_GT(v1, 0.0);
    EXPECT_NEAR(v1, v0, 1e-6 * v0);
    // Each child faces the way its (flat) parent does.
    const Mesh flat = SubdivideToMaxEdge(Grid(6, 6, 1.0, 1.0, 0.3, Flat, true), 0.25);
    for (const Triangle& tri : flat.triangles) EXPECT_GT(AreaVector(flat, tri).z, 0.0);
}

TEST(SubdivideToMaxEdge, RegularGridCounts) {
    constexpr int n = 10;
    constexpr double p = 1.0;
    const Mesh grid = Grid(n, n, p, p, 0.0, Flat);
    // Bound between p/√2 and p: one regular 1-to-4 pass, a grid of half pitch.
    const Mesh half = SubdivideToMaxEdge(grid, 0.8 * p);
    EXPECT_EQ(half.positions.size(), static_cast<std::size_t>((2 * n + 1) * (2 * n + 1)));
    EXPECT_EQ(half.triangles.size(), static_cast<std::size_t>(8 * n * n));
    EXPECT_NEAR(MinAngleDeg(half), 45.0, 1e-4);
    // Bound between p and p√2: only the diagonals split, one vertex per cell.
    const Mesh diag = SubdivideToMaxEdge(grid, 1.2 * p);
    EXPECT_EQ(diag.positions.size(), static_cast<std::size_t>((n + 1) * (n + 1) + n * n));
    EXPECT_EQ(diag.triangles.size(), static_cast<std::size_t>(4 * n * n));
    // Nothing longer than the bound: the mesh comes back unchanged.
    const Mesh same = SubdivideToMaxEdge(grid, 2.0 * p);
    EXPECT_EQ(same.positions.size(), grid.positions.size());
    EXPECT_EQ(same.triangles, grid.triangles);
}

TEST(SubdivideToMaxEdge, KeepsTriangleQuality) {
    const std::vector<Mesh> meshes = {
        Grid(12, 12, 1.0, 1.0, 0.3, Flat, true, 3),
        Grid(3, 1, 7.0, 0.25, 0.0, Flat),
        Grid(
            10, 10, 1.0, 0.6, 0.25,
            [](double x, double y) { return std::sin(1.3 * x) + 0.5 * std::cos(y); }, false, 4),
    };
    for (const Mesh& in : meshes) {
        for (const double bound : {0.45, 0.2, 0.07}) {
            const double before = MinAngleDeg(in);
            const double after = MinAngleDeg(SubdivideToMaxEdge(in, bound));
            EXPECT_GE(after, 0.5 * before) << in.source << " bound " << bound;
        }
    }
}

// Vertices on one border of a tile, as (position along the border, height),
// sorted; `axis` 0 looks at x = value, 1 at y = value.
std::vector<std::pair<float, float>> BorderProfile(const Mesh& m, int axis, double value) {
    std::vector<std::pair<float, float>> profile;
    for (const Vec3f& p : m.positions) {
        if ((axis == 0 ? p.x : p.y) == static_cast<float>(value)) {
            profile.push_back({axis == 0 ? p.y : p.x, p.z});
        }
    }
    std::sort(profile.begin(), profile.end());
    return profile;
}

TEST(SubdivideToMaxEdge, PeriodicBordersStillMatch) {
    constexpr int cx = 9, cy = 7;
    constexpr double px = 0.55, py = 0.4;
    const double lx = cx * px, ly = cy * py;
    // A periodic heightfield: the border heights agree, as a generator makes them.
    Mesh in = Grid(
        cx, cy, px, py, 0.25,
        [&](double x, double y) {
            const long i = std::lround(x / px) % cx, j = std::lround(y / py) % cy;
            return 0.8 * std::sin(2 * kPi * static_cast<double>(i) / cx) *
                   std::cos(2 * kPi * static_cast<double>(j) / cy);
        },
        true, 11);
    in.tiling.periodic = true;
    ASSERT_EQ(BorderProfile(in, 0, 0.0).size(), BorderProfile(in, 0, lx).size());
    for (const double bound : {0.3, 0.12}) {
        const Mesh out = SubdivideToMaxEdge(in, bound);
        EXPECT_TRUE(out.tiling.periodic);
        for (int axis = 0; axis < 2; ++axis) {
            const auto low = BorderProfile(out, axis, 0.0);
            const auto high = BorderProfile(out, axis, axis == 0 ? lx : ly);
            EXPECT_GT(low.size(), BorderProfile(in, axis, 0.0).size());
            EXPECT_EQ(low, high) << "axis " << axis << " bound " << bound;
        }
    }
}

TEST(SubdivideToMaxEdge, InterpolatesOrRecomputesNormals) {
    Mesh in = Grid(4, 4, 1.0, 1.0, 0.2, [](double x, double y) { return 0.3 * std::sin(x + y); });
    in.normals.assign(in.positions.size(), {0.0f, 0.0f, 1.0f});
    in.normals[0] = {1.0f, 0.0f, 0.0f};
    in.normal_kind = NormalKind::kNone;  // normals from a file, of no known kind
    const Mesh out = SubdivideToMaxEdge(in, 0.4);
    ASSERT_EQ(out.normals.size(), out.positions.size());
    EXPECT_EQ(out.normal_kind, NormalKind::kNone);
    int tilted = 0;
    for (std::size_t v = in.positions.size(); v < out.normals.size(); ++v) {
        const Vec3f& n = out.normals[v];
        EXPECT_NEAR(std::sqrt(double{n.x} * n.x + double{n.y} * n.y + double{n.z} * n.z), 1.0,
                    1e-6);
        if (n.x > 0.0f) ++tilted;  // between vertex 0 and a neighbour
    }
    EXPECT_GT(tilted, 0);

    AssignNormals(in, NormalKind::kAngleWeighted);
    const Mesh smooth = SubdivideToMaxEdge(in, 0.4);
    EXPECT_EQ(smooth.normal_kind, NormalKind::kAngleWeighted);
    const std::vector<Vec3f> expected = AngleWeightedVertexNormals(smooth);
    ASSERT_EQ(smooth.normals.size(), expected.size());
    for (std::size_t v = 0; v < expected.size(); ++v) {
        EXPECT_FLOAT_EQ(smooth.normals[v].x, expected[v].x);
        EXPECT_FLOAT_EQ(smooth.normals[v].z, expected[v].z);
    }
}

TEST(SubdivideToMaxEdge, IsDeterministic) {
    const Mesh in = Grid(8, 8, 1.0, 1.0, 0.3, Flat, true, 5);
    const Mesh a = SubdivideToMaxEdge(in, 0.17), b = SubdivideToMaxEdge(in, 0.17);
    EXPECT_EQ(a.triangles, b.triangles);
    ASSERT_EQ(a.positions.size(), b.positions.size());
    for (std::size_t v = 0; v < a.positions.size(); ++v) {
        EXPECT_EQ(a.positions[v].x, b.positions[v].x);
        EXPECT_EQ(a.positions[v].y, b.positions[v].y);
    }
}

TEST(SubdivideToMaxEdge, RejectsBadArguments) {
    const Mesh grid = Grid(2, 2, 1.0, 1.0, 0.0, Flat);
    for (const double bad : {0.0, -0.3, std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::infinity()}) {
        EXPECT_THROW(SubdivideToMaxEdge(grid, bad), InvalidArgument) << bad;
    }
    // 4 µm² in triangles of 1e-5 µm edges: about 10¹⁰ triangles, refused up front.
    EXPECT_THROW(SubdivideToMaxEdge(grid, 1e-5), InvalidArgument);
    Mesh broken = grid;
    broken.triangles[1][2] = 99;
    EXPECT_THROW(SubdivideToMaxEdge(broken, 0.3), InvalidArgument);
    EXPECT_THROW(LoopSubdivide(grid, -1), InvalidArgument);
    EXPECT_THROW(LoopSubdivide(grid, 11), InvalidArgument);
}

// Spread of the vertex radii, relative to their mean.
double RadialSpread(const Mesh& m) {
    double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
    for (const Vec3f& p : m.positions) {
        const double r = Norm(ToD3(p));
        lo = std::min(lo, r);
        hi = std::max(hi, r);
    }
    return (hi - lo) / (0.5 * (hi + lo));
}

// Largest angle between the normals of two triangles sharing an edge.
double MaxCreaseDeg(const Mesh& m) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::size_t>> faces;
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t u = m.triangles[t][k], v = m.triangles[t][(k + 1) % 3];
            faces[{std::min(u, v), std::max(u, v)}].push_back(t);
        }
    }
    double worst = 0.0;
    for (const auto& [edge, f] : faces) {
        if (f.size() != 2) continue;
        const D3 a = AreaVector(m, m.triangles[f[0]]), b = AreaVector(m, m.triangles[f[1]]);
        worst = std::max(
            worst, std::acos(std::clamp(Dot(a, b) / (Norm(a) * Norm(b)), -1.0, 1.0)) * 180.0 / kPi);
    }
    return worst;
}

TEST(LoopSubdivide, SmoothsAnIcosahedronTowardsASphere) {
    const Mesh ico = Icosahedron();
    const Mesh loop = LoopSubdivide(ico, 3);
    // Counts: F·4ⁿ faces, V + E new vertices per step; still a closed sphere.
    EXPECT_EQ(loop.triangles.size(), 20u * 64u);
    EXPECT_EQ(loop.positions.size(), 642u);
    const Topology t = Analyse(loop);
    EXPECT_EQ(t.border_edges, 0);
    EXPECT_EQ(t.bad_edges, 0);
    EXPECT_EQ(t.euler, 2);
    EXPECT_GT(SignedVolume(loop), 0.0);
    // Midpoint splits at the same resolution keep the icosahedron's facets
    // (vertices from radius 1 down to 0.79, creases of 41.8°); Loop rounds it.
    const Mesh split = SubdivideToMaxEdge(ico, MaxEdgeLength(ico) * 0.15);
    EXPECT_EQ(split.triangles.size(), loop.triangles.size());
    const double spread_split = RadialSpread(split), spread_loop = RadialSpread(loop);
    EXPECT_GT(spread_split, 0.2);
    EXPECT_LT(spread_loop, 0.25 * spread_split) << spread_loop << " vs " << spread_split;
    EXPECT_NEAR(MaxCreaseDeg(split), 41.81, 0.01);
    EXPECT_LT(MaxCreaseDeg(loop), 10.0);
    EXPECT_LT(MaxCreaseDeg(LoopSubdivide(ico, 1)), MaxCreaseDeg(ico));
}

TEST(LoopSubdivide, ClearsPeriodicityAndHandlesNormals) {
    Mesh in = Grid(4, 4, 1.0, 1.0, 0.0, [](double x, double) { return 0.2 * x * x; });
    in.tiling.periodic = true;
    AssignNormals(in, NormalKind::kAngleWeighted);
    const Mesh out = LoopSubdivide(in, 1);
    EXPECT_FALSE(out.tiling.periodic);
    EXPECT_EQ(out.tiling.tile.max_x, in.tiling.tile.max_x);
    EXPECT_EQ(out.triangles.size(), 4 * in.triangles.size());
    EXPECT_EQ(out.normal_kind, NormalKind::kAngleWeighted);
    EXPECT_EQ(out.normals.size(), out.positions.size());
    const Mesh flat = Grid(2, 2, 1.0, 1.0, 0.0, Flat);
    const Mesh none = LoopSubdivide(flat, 2);
    EXPECT_TRUE(none.normals.empty());
    EXPECT_EQ(none.normal_kind, NormalKind::kNone);
    // Border vertices follow the border rule: the corners are cut.
    EXPECT_LT(Area(none), Area(flat) - 0.01);
    EXPECT_GT(Area(none), 0.5 * Area(flat));
}

TEST(LoopSubdivide, ReportsThatAPeriodicTileStopsTiling) {
    Mesh tile = Grid(4, 4, 1.0, 1.0, 0.0, [](double x, double y) {
        return 0.1 * std::sin(0.5 * kPi * x) * std::sin(0.5 * kPi * y);
    });
    tile.tiling.tile = {0.0, 0.0, 4.0, 4.0};
    tile.tiling.periodic = true;
    LoopSubdivideReport report;
    const Mesh out = LoopSubdivide(tile, 1, &report);
    EXPECT_TRUE(report.periodicity_lost);
    EXPECT_FALSE(out.tiling.periodic);
    // What the report stands for: the tile's corner is cut, no vertex is left there.
    EXPECT_TRUE(std::none_of(out.positions.begin(), out.positions.end(),
                             [](const Vec3f& p) { return p.x == 0.0f && p.y == 0.0f; }));
    // Nothing to lose on an open patch, or when no step runs.
    Mesh open = tile;
    open.tiling.periodic = false;
    report.periodicity_lost = true;
    LoopSubdivide(open, 2, &report);
    EXPECT_FALSE(report.periodicity_lost);
    report.periodicity_lost = true;
    const Mesh same = LoopSubdivide(tile, 0, &report);
    EXPECT_FALSE(report.periodicity_lost);
    EXPECT_TRUE(same.tiling.periodic);
}

TEST(LoopSubdivide, RejectsANonManifoldMesh) {
    Mesh fin = Grid(1, 1, 1.0, 1.0, 0.0, Flat);  // the diagonal 0–3 gets a third face
    fin.positions.push_back({0.5f, 0.5f, 1.0f});
    fin.triangles.push_back({0, 3, 4});
    EXPECT_THROW(LoopSubdivide(fin, 1), DataError);
}

}  // namespace
}  // namespace microscatter::microgeom
