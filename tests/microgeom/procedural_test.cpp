#include "microscatter/microgeom/procedural.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "microscatter/core/error.h"

namespace microscatter::microgeom {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct V3 {
    double x, y, z;
};
V3 D(const Vec3f& p) { return {p.x, p.y, p.z}; }
V3 Sub(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 Cross(V3 a, V3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double Norm(V3 a) { return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z); }

// Unit normal of triangle t (counter-clockwise).
V3 FaceNormal(const Mesh& m, const Triangle& t) {
    const V3 n = Cross(Sub(D(m.positions[t[1]]), D(m.positions[t[0]])),
                       Sub(D(m.positions[t[2]]), D(m.positions[t[0]])));
    const double l = Norm(n);
    return {n.x / l, n.y / l, n.z / l};
}

double Area(const Mesh& m) {
    double a = 0.0;
    for (const Triangle& t : m.triangles) {
        a += 0.5 * Norm(Cross(Sub(D(m.positions[t[1]]), D(m.positions[t[0]])),
                              Sub(D(m.positions[t[2]]), D(m.positions[t[0]]))));
    }
    return a;
}

// Σ ½ (b − a) × (c − a): for a surface whose border is the tile rectangle this
// is (0, 0, projected area) whatever the shape, but only if every triangle is
// oriented up/out; one flipped triangle changes it.
V3 VectorArea(const Mesh& m) {
    V3 s{0, 0, 0};
    for (const Triangle& t : m.triangles) {
        const V3 c = Cross(Sub(D(m.positions[t[1]]), D(m.positions[t[0]])),
                           Sub(D(m.positions[t[2]]), D(m.positions[t[0]])));
        s = {s.x + 0.5 * c.x, s.y + 0.5 * c.y, s.z + 0.5 * c.z};
    }
    return s;
}

double MaxEdge(const Mesh& m) {
    double e = 0.0;
    for (const Triangle& t : m.triangles) {
        for (int k = 0; k < 3; ++k) {
            e = std::max(e, Norm(Sub(D(m.positions[t[k]]), D(m.positions[t[(k + 1) % 3]]))));
        }
    }
    return e;
}

// The structural checks every generated mesh must pass: valid indices, no
// unreferenced or duplicated vertices, no degenerate triangles, every edge in
// one or two faces, interior edges traversed in opposite directions by their
// two faces (consistent orientation), border edges only on the tile border,
// the mesh a single disk (V − E + F = 1), vector area (0, 0, W·H), and, when
// a resolution is given, no edge longer than it.
void ExpectCleanMesh(const Mesh& m, double resolution_um) {
    SCOPED_TRACE(m.source);
    ASSERT_FALSE(m.empty());
    ASSERT_NO_THROW(CheckIndices(m));
    EXPECT_TRUE(m.tiling.periodic);
    const Box2& tile = m.tiling.tile;
    const double eps = 1e-5 * std::max(tile.width(), tile.height());

    std::vector<int> uses(m.positions.size(), 0);
    for (const Triangle& t : m.triangles) {
        for (std::uint32_t v : t) ++uses[v];
    }
    EXPECT_EQ(std::count(uses.begin(), uses.end(), 0), 0) << "unreferenced vertices";

    std::vector<std::array<float, 3>> sorted;
    for (const Vec3f& p : m.positions) sorted.push_back({p.x, p.y, p.z});
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end())
        << "two vertices at the same position (not welded)";

    for (const Vec3f& p : m.positions) {
        ASSERT_GE(p.x, tile.min_x - eps);
        ASSERT_LE(p.x, tile.max_x + eps);
        ASSERT_GE(p.y, tile.min_y - eps);
        ASSERT_LE(p.y, tile.max_y + eps);
    }

    std::size_t degenerate = 0;
    for (const Triangle& t : m.triangles) {
        const V3 a = D(m.positions[t[0]]), b = D(m.positions[t[1]]), c = D(m.positions[t[2]]);
        const double longest = std::max({Norm(Sub(a, b)), Norm(Sub(b, c)), Norm(Sub(c, a))});
        const double area2 = Norm(Cross(Sub(b, a), Sub(c, a)));
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || !(area2 > 1e-6 * longest * longest)) {
            ++degenerate;
        }
    }
    EXPECT_EQ(degenerate, 0u) << "degenerate triangles";

    // Directed edges (a << 32 | b), sorted.
    std::vector<std::uint64_t> directed;
    directed.reserve(3 * m.triangles.size());
    for (const Triangle& t : m.triangles) {
        for (int k = 0; k < 3; ++k) {
            directed.push_back(static_cast<std::uint64_t>(t[k]) << 32 | t[(k + 1) % 3]);
        }
    }
    std::sort(directed.begin(), directed.end());
    const auto on_same_border = [&](const Vec3f& p, const Vec3f& q) {
        return (std::abs(p.x - tile.min_x) < eps && std::abs(q.x - tile.min_x) < eps) ||
               (std::abs(p.x - tile.max_x) < eps && std::abs(q.x - tile.max_x) < eps) ||
               (std::abs(p.y - tile.min_y) < eps && std::abs(q.y - tile.min_y) < eps) ||
               (std::abs(p.y - tile.max_y) < eps && std::abs(q.y - tile.max_y) < eps);
    };
    std::size_t repeated = 0, off_border = 0, undirected = 0;
    for (std::size_t k = 0; k < directed.size(); ++k) {
        if (k > 0 && directed[k] == directed[k - 1]) {
            ++repeated;  // two faces traverse it the same way, or more
            continue;
        }
        const auto a = static_cast<std::uint32_t>(directed[k] >> 32);
        const auto b = static_cast<std::uint32_t>(directed[k] & 0xffffffffu);
        const bool has_reverse = std::binary_search(directed.begin(), directed.end(),
                                                    static_cast<std::uint64_t>(b) << 32 | a);
        if (!has_reverse) {
            ++undirected;
            if (!on_same_border(m.positions[a], m.positions[b])) ++off_border;
        } else if (a < b) {
            ++undirected;
        }
    }
    EXPECT_EQ(repeated, 0u) << "edges used twice in the same direction (orientation flips or "
                               "non-manifold edges)";
    EXPECT_EQ(off_border, 0u) << "border edges away from the tile border (holes, unwelded seams)";
    const long long euler = static_cast<long long>(m.positions.size()) -
                            static_cast<long long>(undirected) +
                            static_cast<long long>(m.triangles.size());
    EXPECT_EQ(euler, 1) << "not a single disk";

    const V3 va = VectorArea(m);
    const double projected = tile.width() * tile.height();
    EXPECT_NEAR(va.z, projected, 1e-4 * projected) << "orientation";
    EXPECT_NEAR(va.x, 0.0, 1e-4 * projected);
    EXPECT_NEAR(va.y, 0.0, 1e-4 * projected);

    if (resolution_um > 0.0) {
        EXPECT_LE(MaxEdge(m), resolution_um * (1.0 + 1e-5));
    }
}

// Vertices (and border edges) on opposite tile borders coincide after a shift
// by the tile size: copies of the tile join without gaps.
void ExpectPeriodic(const Mesh& m) {
    SCOPED_TRACE(m.source);
    const Box2& tile = m.tiling.tile;
    const double eps = 1e-5 * std::max(tile.width(), tile.height());
    for (int axis = 0; axis < 2; ++axis) {
        const double lo = axis == 0 ? tile.min_x : tile.min_y;
        const double hi = axis == 0 ? tile.max_x : tile.max_y;
        const auto coord = [&](const Vec3f& p) { return axis == 0 ? p.x : p.y; };
        const auto other = [&](const Vec3f& p) { return axis == 0 ? p.y : p.x; };
        std::vector<std::array<double, 2>> low, high;
        for (const Vec3f& p : m.positions) {
            if (std::abs(coord(p) - lo) < eps) low.push_back({other(p), p.z});
            if (std::abs(coord(p) - hi) < eps) high.push_back({other(p), p.z});
        }
        ASSERT_GE(low.size(), 2u);
        ASSERT_EQ(low.size(), high.size()) << "axis " << axis;
        std::sort(low.begin(), low.end());
        std::sort(high.begin(), high.end());
        for (std::size_t k = 0; k < low.size(); ++k) {
            EXPECT_NEAR(low[k][0], high[k][0], eps) << "axis " << axis << " vertex " << k;
            EXPECT_NEAR(low[k][1], high[k][1], eps) << "axis " << axis << " vertex " << k;
        }
        // Border edges on each side, as sorted endpoint pairs (other, z).
        std::multiset<std::array<double, 4>> edges_low, edges_high;
        for (const Triangle& t : m.triangles) {
            for (int k = 0; k < 3; ++k) {
                const Vec3f& p = m.positions[t[k]];
                const Vec3f& q = m.positions[t[(k + 1) % 3]];
                std::array<double, 2> a{other(p), p.z}, b{other(q), q.z};
                if (b < a) std::swap(a, b);
                const std::array<double, 4> key{a[0], a[1], b[0], b[1]};
                if (std::abs(coord(p) - lo) < eps && std::abs(coord(q) - lo) < eps) {
                    edges_low.insert(key);
                }
                if (std::abs(coord(p) - hi) < eps && std::abs(coord(q) - hi) < eps) {
                    edges_high.insert(key);
                }
            }
        }
        ASSERT_EQ(edges_low.size(), edges_high.size()) << "axis " << axis;
        auto h = edges_high.begin();
        for (auto l = edges_low.begin(); l != edges_low.end(); ++l, ++h) {
            for (int k = 0; k < 4; ++k) EXPECT_NEAR((*l)[k], (*h)[k], eps) << "axis " << axis;
        }
    }
}

// How many times the vertical line through (x, y) crosses the surface (the
// number of triangles whose projection contains the point; pick a point off
// the projected edges).
int VerticalCrossings(const Mesh& m, double x, double y) {
    int n = 0;
    for (const Triangle& t : m.triangles) {
        const V3 a = D(m.positions[t[0]]), b = D(m.positions[t[1]]), c = D(m.positions[t[2]]);
        const double d1 = (b.x - a.x) * (y - a.y) - (b.y - a.y) * (x - a.x);
        const double d2 = (c.x - b.x) * (y - b.y) - (c.y - b.y) * (x - b.x);
        const double d3 = (a.x - c.x) * (y - c.y) - (a.y - c.y) * (x - c.x);
        if ((d1 > 0 && d2 > 0 && d3 > 0) || (d1 < 0 && d2 < 0 && d3 < 0)) ++n;
    }
    return n;
}

double MaxZ(const Mesh& m) {
    double z = -1e30;
    for (const Vec3f& p : m.positions) z = std::max(z, static_cast<double>(p.z));
    return z;
}

// --- flat -------------------------------------------------------------------

TEST(ProceduralFlat, DefaultIsTwoTrianglesOverTheTile) {
    const Mesh m = GenerateFlat({});
    EXPECT_EQ(m.triangle_count(), 2u);
    EXPECT_EQ(m.vertex_count(), 4u);
    EXPECT_DOUBLE_EQ(m.tiling.tile.width(), 10.0);
    EXPECT_DOUBLE_EQ(m.tiling.tile.height(), 10.0);
    EXPECT_NEAR(Area(m), 100.0, 1e-9);
    EXPECT_NE(m.source.find("flat("), std::string::npos);
    ExpectCleanMesh(m, 0.0);
    ExpectPeriodic(m);
}

TEST(ProceduralFlat, GridAtTheResolution) {
    FlatParams p;
    p.size = {7.0, 3.0};
    p.resolution_um = 0.5;
    const Mesh m = GenerateFlat(p);
    for (const Vec3f& v : m.positions) EXPECT_EQ(v.z, 0.0f);
    for (const Triangle& t : m.triangles) EXPECT_GT(FaceNormal(m, t).z, 0.999999);
    EXPECT_NEAR(Area(m), 21.0, 1e-5);
    ExpectCleanMesh(m, p.resolution_um);
    ExpectPeriodic(m);
}

// --- ridged -----------------------------------------------------------------

TEST(ProceduralRidged, PitchFacesHaveTheRidgeAngleAndWallsAreVertical) {
    RidgedParams p;  // θr = 10°, p = 100 µm, vertical wall, ridges along x
    const Mesh m = GenerateRidged(p);
    ExpectCleanMesh(m, 0.0);
    ExpectPeriodic(m);
    const double theta_r = 10.0 * kPi / 180.0;
    const double h = 100.0 * std::tan(theta_r);  // C3 Eq 8: r = p tan θr
    EXPECT_NEAR(RidgeHeightUm(p), h, 1e-12);
    EXPECT_NEAR(MaxZ(m), h, 1e-4);
    int faces = 0, walls = 0;
    for (const Triangle& t : m.triangles) {
        const V3 n = FaceNormal(m, t);
        EXPECT_NEAR(n.x, 0.0, 1e-6);
        if (n.z > 0.1) {
            ++faces;  // m = cos θr n − sin θr v: the face rises towards +y
            EXPECT_NEAR(n.z, std::cos(theta_r), 1e-6);
            EXPECT_NEAR(n.y, -std::sin(theta_r), 1e-6);
        } else {
            ++walls;
            EXPECT_NEAR(n.z, 0.0, 1e-6);
            EXPECT_NEAR(n.y, 1.0, 1e-6);
        }
    }
    EXPECT_EQ(faces, 2 * 5);  // 4 pitches; the tile border splits one face in two halves
    EXPECT_EQ(walls, 2 * 4);
}

TEST(ProceduralRidged, CrestsArePitchApart) {
    RidgedParams p;
    p.ridge_angle_deg = 15.0;
    p.pitch_um = 20.0;
    p.size = {50.0, 100.0};
    p.resolution_um = 2.0;
    const Mesh m = GenerateRidged(p);
    ExpectCleanMesh(m, p.resolution_um);
    ExpectPeriodic(m);
    const double h = RidgeHeightUm(p);
    EXPECT_NEAR(h, 20.0 * std::tan(15.0 * kPi / 180.0), 1e-12);
    std::set<double> crests;
    for (const Vec3f& v : m.positions) {
        if (std::abs(v.z - h) < 1e-4) crests.insert(std::round(v.y * 1e3) / 1e3);
    }
    ASSERT_EQ(crests.size(), 5u);
    double expected = 10.0;  // half a pitch face from the tile border
    for (double y : crests) {
        EXPECT_NEAR(y, expected, 1e-4);
        expected += 20.0;
    }
    // Heights along a line across the ridges follow the sawtooth.
    for (const Vec3f& v : m.positions) {
        const double phase = std::fmod(v.y + 10.0, 20.0);  // 0 at a valley
        if (phase > 1e-3 && phase < 20.0 - 1e-3) {
            EXPECT_NEAR(v.z, phase * std::tan(15.0 * kPi / 180.0), 1e-4);
        }
    }
}

TEST(ProceduralRidged, SlopedBackWall) {
    RidgedParams p;
    p.back_wall_angle_deg = 60.0;
    p.pitch_um = 10.0;
    p.size = {30.0, 30.0};
    const Mesh m = GenerateRidged(p);
    ExpectCleanMesh(m, 0.0);
    ExpectPeriodic(m);
    const double cot10 = 1.0 / std::tan(10.0 * kPi / 180.0), cot60 = 1.0 / std::tan(kPi / 3.0);
    EXPECT_NEAR(RidgeHeightUm(p), 10.0 / (cot10 + cot60), 1e-12);
    EXPECT_NEAR(MaxZ(m), 10.0 / (cot10 + cot60), 1e-5);
    int walls = 0;
    for (const Triangle& t : m.triangles) {
        const V3 n = FaceNormal(m, t);
        if (n.y > 0.0) {
            ++walls;
            EXPECT_NEAR(std::acos(n.z), kPi / 3.0, 1e-5);
        } else {
            EXPECT_NEAR(std::acos(n.z), 10.0 * kPi / 180.0, 1e-5);
        }
    }
    EXPECT_EQ(walls, 2 * 3);
}

TEST(ProceduralRidged, RidgesAlongYUseVEqualsMinusX) {
    RidgedParams p;
    p.ridge_axis = RidgeAxis::kY;
    p.pitch_um = 10.0;
    p.size = {40.0, 15.0};
    p.resolution_um = 1.5;
    const Mesh m = GenerateRidged(p);
    ExpectCleanMesh(m, p.resolution_um);
    ExpectPeriodic(m);
    EXPECT_DOUBLE_EQ(m.tiling.tile.width(), 40.0);
    EXPECT_DOUBLE_EQ(m.tiling.tile.height(), 15.0);
    for (const Triangle& t : m.triangles) {
        const V3 n = FaceNormal(m, t);
        EXPECT_NEAR(n.y, 0.0, 1e-6);  // ridges run along y
        if (n.z > 0.1) {
            EXPECT_NEAR(n.x, std::sin(10.0 * kPi / 180.0), 1e-6);  // −sin θr v, v = −x
        }
    }
}

TEST(ProceduralRidged, SizeIsRoundedToWholePitchesAndSaysSo) {
    RidgedParams p;
    p.pitch_um = 10.0;
    p.size = {25.0, 38.0};
    const Mesh m = GenerateRidged(p);
    EXPECT_DOUBLE_EQ(m.tiling.tile.width(), 25.0);   // along the ridges: any length
    EXPECT_DOUBLE_EQ(m.tiling.tile.height(), 40.0);  // 3.8 pitches -> 4
    EXPECT_NE(m.source.find("rounded from 25x38um"), std::string::npos) << m.source;
    EXPECT_NE(m.source.find("theta_r=10deg"), std::string::npos) << m.source;
    EXPECT_NE(m.source.find("pitch=10um"), std::string::npos) << m.source;
    ExpectPeriodic(m);
    p.size = {25.0, 40.0};
    EXPECT_EQ(GenerateRidged(p).source.find("rounded"), std::string::npos);
}

// --- sinusoid ---------------------------------------------------------------

TEST(ProceduralSinusoid, HeightsEqualTheFormula) {
    SinusoidParams p;
    p.amplitude_um = 1.5;
    p.wavelength_u_um = 10.0;
    p.wavelength_v_um = 5.0;
    p.size = {20.0, 15.0};
    p.resolution_um = 0.4;
    const Mesh m = GenerateSinusoid(p);
    ExpectCleanMesh(m, p.resolution_um);
    ExpectPeriodic(m);
    double sum_z2 = 0.0, sum_z = 0.0;
    std::size_t n = 0;
    for (const Vec3f& v : m.positions) {
        const double z = 1.5 * std::sin(2.0 * kPi * v.x / 10.0) * std::sin(2.0 * kPi * v.y / 5.0);
        EXPECT_NEAR(v.z, z, 1e-5);
        if (v.x < 20.0 - 1e-4 && v.y < 15.0 - 1e-4) {  // each grid point once
            sum_z2 += static_cast<double>(v.z) * v.z;
            sum_z += v.z;
            ++n;
        }
    }
    EXPECT_FLOAT_EQ(static_cast<float>(MaxZ(m)), 1.5f);  // crests are vertices
    EXPECT_NEAR(sum_z / static_cast<double>(n), 0.0, 1e-6);
    EXPECT_NEAR(std::sqrt(sum_z2 / static_cast<double>(n)), 1.5 / 2.0,
                1e-3);  // Sq = A/2 over whole periods
}

TEST(ProceduralSinusoid, DefaultsAndRounding) {
    const Mesh d = GenerateSinusoid({});
    EXPECT_DOUBLE_EQ(d.tiling.tile.width(), 40.0);
    ExpectCleanMesh(d, 10.0 / 32.0);  // automatic resolution min(λ)/32
    SinusoidParams p;
    p.size = {43.0, 40.0};
    const Mesh m = GenerateSinusoid(p);
    EXPECT_DOUBLE_EQ(m.tiling.tile.width(), 40.0);
    EXPECT_NE(m.source.find("rounded from 43x40um"), std::string::npos) << m.source;
    EXPECT_NE(m.source.find("lambda_u=10um"), std::string::npos) << m.source;
    ExpectPeriodic(m);
}

TEST(ProceduralSinusoid, ZeroAmplitudeIsFlat) {
    SinusoidParams p;
    p.amplitude_um = 0.0;
    const Mesh m = GenerateSinusoid(p);
    for (const Vec3f& v : m.positions) EXPECT_EQ(v.z, 0.0f);
    ExpectCleanMesh(m, 10.0 / 32.0);
}

// --- grating ----------------------------------------------------------------

// The profile z(x) of an extruded grating at x: the height of the non-vertical
// triangle whose x-range holds x (every vertex row repeats the profile).
double ProfileHeight(const Mesh& m, double x) {
    for (const Triangle& t : m.triangles) {
        const V3 a = D(m.positions[t[0]]), b = D(m.positions[t[1]]), c = D(m.positions[t[2]]);
        const double lo = std::min({a.x, b.x, c.x}), hi = std::max({a.x, b.x, c.x});
        if (x < lo || x > hi || hi - lo < 1e-9) continue;
        // The face is planar and constant along y: interpolate along x.
        std::array<V3, 3> v{a, b, c};
        std::sort(v.begin(), v.end(), [](const V3& p, const V3& q) { return p.x < q.x; });
        const V3& p = v.front();
        const V3& q = v.back();
        return p.z + (q.z - p.z) * (x - p.x) / (q.x - p.x);
    }
    return std::nan("");
}

// x positions of the vertical walls (pairs of profile vertices sharing x).
std::vector<double> WallPositions(const Mesh& m) {
    std::set<double> walls;
    for (const Triangle& t : m.triangles) {
        if (std::abs(FaceNormal(m, t).z) < 1e-9)
            walls.insert(std::round(m.positions[t[0]].x * 1e4) / 1e4);
    }
    return {walls.begin(), walls.end()};
}

TEST(ProceduralGrating, SinusoidalProfileHeightsAndPeriod) {
    GratingParams p;  // sinusoidal, Λ = 4 µm, d = 0.125 µm, 24 chords
    p.size = {20.0, 6.0};
    const Mesh m = GenerateGrating(p);
    ExpectCleanMesh(m, 0.0);
    ExpectPeriodic(m);
    EXPECT_EQ(m.triangle_count(), 2u * 24u * 5u);  // one row
    EXPECT_DOUBLE_EQ(m.tiling.tile.width(), 20.0);
    EXPECT_DOUBLE_EQ(m.tiling.tile.height(), 6.0);
    EXPECT_NE(m.source.find("grating(profile=sinusoidal, period=4um, depth=0.125um, chords=24"),
              std::string::npos)
        << m.source;
    // Vertices lie on z = d/2 (1 − cos 2πx/Λ); troughs at kΛ, crests at (k+½)Λ.
    for (const Vec3f& v : m.positions) {
        EXPECT_NEAR(v.z, 0.0625 * (1.0 - std::cos(2.0 * kPi * v.x / 4.0)), 1e-6) << v.x;
    }
    for (int k = 0; k < 5; ++k) {
        EXPECT_NEAR(ProfileHeight(m, 4.0 * k + 2.0), 0.125, 1e-6);
        EXPECT_NEAR(ProfileHeight(m, 4.0 * k + 1e-4), 0.0, 1e-5);
    }
    // Between vertices the polyline lies below the cosine by at most the sagitta.
    const double x = 1.0 / 6.0 * 0.5;  // mid-chord of the first chord
    EXPECT_NEAR(ProfileHeight(m, x), 0.5 * 0.0625 * (1.0 - std::cos(2.0 * kPi / 24.0)), 1e-7);
    EXPECT_TRUE(WallPositions(m).empty());
    for (const Triangle& t : m.triangles) EXPECT_NEAR(FaceNormal(m, t).y, 0.0, 1e-6);
}

TEST(ProceduralGrating, BinaryWallsStandAtTheDutyCycle) {
    GratingParams p;
    p.profile = GratingProfile::kBinary;
    p.period_um = 4.0;
    p.depth_um = 0.125;
    p.duty = 0.25;
    p.size = {12.0, 3.0};
    p.rows = 3;
    const Mesh m = GenerateGrating(p);
    ExpectCleanMesh(m, 0.0);
    ExpectPeriodic(m);
    // Lands of width duty·Λ = 1 µm centred at (k+½)Λ: walls at 1.5 and 2.5 (+4k).
    const std::vector<double> walls = WallPositions(m);
    ASSERT_EQ(walls.size(), 6u);
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(walls[2 * k], 4.0 * k + 1.5, 1e-5);
        EXPECT_NEAR(walls[2 * k + 1], 4.0 * k + 2.5, 1e-5);
        EXPECT_NEAR(ProfileHeight(m, 4.0 * k + 2.0), 0.125, 1e-7);  // land
        EXPECT_NEAR(ProfileHeight(m, 4.0 * k + 0.5), 0.0, 1e-7);    // groove
        EXPECT_NEAR(ProfileHeight(m, 4.0 * k + 3.5), 0.0, 1e-7);
    }
    int rising = 0, falling = 0;
    for (const Triangle& t : m.triangles) {
        const V3 n = FaceNormal(m, t);
        if (std::abs(n.z) < 1e-9) {
            (n.x < 0.0 ? rising : falling) += 1;  // a rising wall faces −x
            EXPECT_NEAR(std::abs(n.x), 1.0, 1e-9);
        } else {
            EXPECT_NEAR(n.z, 1.0, 1e-9);  // flat lands and grooves, facing up
        }
    }
    EXPECT_EQ(rising, 2 * 3 * 3);  // 3 periods × 3 rows × 2 triangles
    EXPECT_EQ(falling, 2 * 3 * 3);
    EXPECT_NE(m.source.find("duty=0.25"), std::string::npos) << m.source;
}

TEST(ProceduralGrating, BlazedFacetsHaveTheBlazeAngle) {
    GratingParams p;
    p.profile = GratingProfile::kBlazed;
    p.period_um = 2.0;
    p.blaze_deg = 10.0;
    p.size = {10.0, 4.0};
    p.resolution_um = 0.5;
    const double depth = 2.0 * std::tan(10.0 * kPi / 180.0);
    EXPECT_NEAR(GratingDepthUm(p), depth, 1e-12);
    EXPECT_DOUBLE_EQ(GratingBlazeDeg(p), 10.0);
    const Mesh m = GenerateGrating(p);
    ExpectCleanMesh(m, p.resolution_um);
    ExpectPeriodic(m);
    EXPECT_NEAR(MaxZ(m), depth, 1e-6);
    int facets = 0, walls = 0;
    for (const Triangle& t : m.triangles) {
        const V3 n = FaceNormal(m, t);
        EXPECT_NEAR(n.y, 0.0, 1e-6);
        if (n.z > 0.1) {
            ++facets;  // rising towards +x at θb
            EXPECT_NEAR(std::acos(n.z) * 180.0 / kPi, 10.0, 1e-4);
            EXPECT_LT(n.x, 0.0);
        } else {
            ++walls;  // vertical back walls facing +x
            EXPECT_NEAR(n.x, 1.0, 1e-6);
        }
    }
    EXPECT_GT(facets, 0);
    EXPECT_GT(walls, 0);
    const std::vector<double> at = WallPositions(m);
    ASSERT_EQ(at.size(), 5u);
    for (int k = 0; k < 5; ++k) EXPECT_NEAR(at[static_cast<std::size_t>(k)], 2.0 * k + 1.0, 1e-5);
    EXPECT_NEAR(ProfileHeight(m, 0.0), 0.5 * depth, 1e-6);  // the border cuts a facet mid-height
    // The angle follows from the depth when no blaze angle is given.
    p.blaze_deg = 0.0;
    p.depth_um = 0.5;
    EXPECT_NEAR(GratingBlazeDeg(p), std::atan(0.25) * 180.0 / kPi, 1e-12);
    EXPECT_NEAR(MaxZ(GenerateGrating(p)), 0.5, 1e-6);
}

TEST(ProceduralGrating, SizeIsRoundedToWholePeriodsAndSaysSo) {
    GratingParams p;
    p.size = {43.0, 7.0};
    const Mesh m = GenerateGrating(p);
    EXPECT_DOUBLE_EQ(m.tiling.tile.width(), 44.0);  // 10.75 periods -> 11
    EXPECT_DOUBLE_EQ(m.tiling.tile.height(), 7.0);  // along the grooves: any length
    EXPECT_NE(m.source.find("rounded from 43x7um"), std::string::npos) << m.source;
    ExpectPeriodic(m);
    p.size = {44.0, 7.0};
    EXPECT_EQ(GenerateGrating(p).source.find("rounded"), std::string::npos);
    // The resolution splits rows and chords without moving the profile.
    p.resolution_um = 0.3;
    const Mesh fine = GenerateGrating(p);
    ExpectCleanMesh(fine, 0.3);
    for (const Vec3f& v : fine.positions) {
        const double phase = std::fmod(v.x, 4.0 / 24.0) / (4.0 / 24.0);
        if (phase < 1e-3 || phase > 1.0 - 1e-3) {
            EXPECT_NEAR(v.z, 0.0625 * (1.0 - std::cos(2.0 * kPi * v.x / 4.0)), 1e-6);
        }
    }
}

// --- caps -------------------------------------------------------------------

// Checks that every vertex above the plane lies on the ellipsoid of its cap
// (centre (cx, cy, center_z), semi-axes a, b, c), that the caps reach their
// semi-axes (the rays along x and y and the equator are sampled), and returns
// the number of caps (apex vertices).
int CheckCaps(const Mesh& m, double a, double b, double c, double center_z, double sx, double sy) {
    int apexes = 0;
    double max_dx = 0.0, max_dy = 0.0;
    for (const Vec3f& v : m.positions) {
        const double cx = (std::floor(v.x / sx) + 0.5) * sx, cy = (std::floor(v.y / sy) + 0.5) * sy;
        const double ex = (v.x - cx) / a, ey = (v.y - cy) / b, ez = (v.z - center_z) / c;
        const double q = ex * ex + ey * ey + ez * ez;
        if (v.z > 1e-6) {
            EXPECT_NEAR(q, 1.0, 1e-5);
        } else {
            EXPECT_EQ(v.z, 0.0f);
        }
        if (std::abs(q - 1.0) < 1e-5) {  // on the cap (incl. its base ring)
            max_dx = std::max(max_dx, std::abs(v.x - cx));
            max_dy = std::max(max_dy, std::abs(v.y - cy));
        }
        if (std::abs(v.z - (center_z + c)) < 1e-7) {
            ++apexes;
            EXPECT_NEAR(v.x, cx, 1e-6);
            EXPECT_NEAR(v.y, cy, 1e-6);
        }
    }
    EXPECT_NEAR(max_dx, a, 1e-5);
    EXPECT_NEAR(max_dy, b, 1e-5);
    return apexes;
}

TEST(ProceduralHemispheres, CapsJoinThePlaneWatertightAndPeriodic) {
    const HemispheresParams p;  // r = 2, s = 5, 20 x 20: 16 caps
    const Mesh m = GenerateHemispheres(p);
    ExpectCleanMesh(m, p.radius_um / 8.0);
    ExpectPeriodic(m);
    EXPECT_EQ(CheckCaps(m, 2.0, 2.0, 2.0, 0.0, 5.0, 5.0), 16);
    EXPECT_FLOAT_EQ(static_cast<float>(MaxZ(m)), 2.0f);  // apex at height r
    // Area: plane minus footprints plus hemispheres, W·H + n π r².
    const double exact = 400.0 + 16 * kPi * 4.0;
    EXPECT_NEAR(Area(m), exact, 0.005 * exact);
    EXPECT_LT(Area(m), exact);  // inscribed polyhedron
    for (const Triangle& t : m.triangles) EXPECT_GE(FaceNormal(m, t).z, -1e-6);
    EXPECT_EQ(VerticalCrossings(m, 2.5 + 1.9 * std::cos(0.3), 2.5 + 1.9 * std::sin(0.3)), 1);
}

TEST(ProceduralHemispheres, FineResolutionAndTightSpacing) {
    HemispheresParams p;
    p.radius_um = 1.0;
    p.spacing_um = 2.05;
    p.size = {4.1, 6.15};
    p.resolution_um = 0.07;
    const Mesh m = GenerateHemispheres(p);
    ExpectCleanMesh(m, p.resolution_um);
    ExpectPeriodic(m);
    EXPECT_EQ(CheckCaps(m, 1.0, 1.0, 1.0, 0.0, 2.05, 2.05), 6);
}

TEST(ProceduralHemispheres, SmallCapsInLargeCells) {
    HemispheresParams p;
    p.radius_um = 0.3;
    p.spacing_um = 6.0;
    p.size = {12.0, 6.0};
    p.resolution_um = 0.1;
    const Mesh m = GenerateHemispheres(p);
    ExpectCleanMesh(m, p.resolution_um);
    ExpectPeriodic(m);
    EXPECT_EQ(CheckCaps(m, 0.3, 0.3, 0.3, 0.0, 6.0, 6.0), 2);
}

TEST(ProceduralOverhang, UndercutsMakeItNoHeightfield) {
    const OverhangParams p;  // R = 1.5, h = 0.75, s = 4, 12 x 12: 9 caps
    const Mesh m = GenerateOverhang(p);
    ExpectCleanMesh(m, p.radius_um / 8.0);
    ExpectPeriodic(m);
    EXPECT_EQ(CheckCaps(m, 1.5, 1.5, 1.5, 0.75, 4.0, 4.0), 9);
    EXPECT_NEAR(MaxZ(m), 2.25, 1e-6);
    std::size_t down = 0;
    for (const Triangle& t : m.triangles) down += FaceNormal(m, t).z < -0.1 ? 1 : 0;
    EXPECT_GT(down, m.triangle_count() / 20) << "the undercut faces downwards";
    // Base circle radius √(R² − h²) = 1.299; at radius 1.4 a vertical line
    // crosses the plane, the underside and the top of the cap.
    const double base = std::sqrt(1.5 * 1.5 - 0.75 * 0.75);
    for (double phi : {0.1, 1.0, 2.3, 4.0}) {
        const double r = 0.5 * (base + 1.5);
        EXPECT_EQ(VerticalCrossings(m, 2.0 + r * std::cos(phi), 6.0 + r * std::sin(phi)), 3);
    }
    EXPECT_EQ(VerticalCrossings(m, 2.0 + 0.3, 2.0 + 0.2), 1);  // over the top
    EXPECT_EQ(VerticalCrossings(m, 0.13, 0.21), 1);            // plane between caps
    // Overhang: the cap is wider than its base.
    EXPECT_LT(base, 1.5 - 0.15);
}

TEST(ProceduralAxicon, NineElongatedHalfEllipsoids) {
    const AxiconParams p;  // 0.4 x 0.45 x 0.3 on a 1 µm lattice, 3 x 3
    const Mesh m = GenerateAxicon(p);
    ExpectCleanMesh(m, 0.3 / 8.0);
    ExpectPeriodic(m);
    EXPECT_EQ(CheckCaps(m, 0.4, 0.45, 0.3, 0.0, 1.0, 1.0), 9);
    EXPECT_FLOAT_EQ(static_cast<float>(MaxZ(m)), 0.3f);
    EXPECT_DOUBLE_EQ(m.tiling.tile.width(), 3.0);
    EXPECT_DOUBLE_EQ(m.tiling.tile.height(), 3.0);
    EXPECT_NE(m.source.find("radii=0.4x0.45x0.3um"), std::string::npos) << m.source;
}

TEST(ProceduralAxicon, RectangularLattice) {
    AxiconParams p;
    p.radius_x_um = 1.2;
    p.radius_y_um = 0.3;
    p.height_um = 0.5;
    p.spacing_x_um = 3.0;
    p.spacing_y_um = 0.8;
    p.size = {6.0, 2.4};
    p.resolution_um = 0.08;
    const Mesh m = GenerateAxicon(p);
    ExpectCleanMesh(m, p.resolution_um);
    ExpectPeriodic(m);
    EXPECT_EQ(CheckCaps(m, 1.2, 0.3, 0.5, 0.0, 3.0, 0.8), 6);
}

// --- parameters -------------------------------------------------------------

void ExpectInvalid(const std::function<void()>& f, const std::string& needle) {
    try {
        f();
        ADD_FAILURE() << "no exception; expected one naming '" << needle << "'";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
}

// generate(p), with p the defaults changed by change(p), throws InvalidArgument
// naming `needle`.
template <class Params, class Change>
void ExpectRejected(Mesh (*generate)(const Params&), Change change, const std::string& needle) {
    Params p;
    change(p);
    ExpectInvalid([&] { generate(p); }, needle);
}

TEST(ProceduralParameters, OutOfRangeValuesAreRejectedByName) {
    const double nan = std::nan("");
    ExpectInvalid([] { GenerateFlat({{0.0, 1.0}, 0.0}); }, "size width_um = 0");
    ExpectInvalid([] { GenerateFlat({{1.0, -2.0}, 0.0}); }, "size height_um = -2");
    ExpectInvalid([] { GenerateFlat({{1.0, 1.0}, -0.1}); }, "resolution_um = -0.1");
    ExpectInvalid([&] { GenerateFlat({{1.0, 1.0}, nan}); }, "resolution_um");

    ExpectRejected(
        GenerateRidged, [](auto& p) { p.ridge_angle_deg = 90.0; },
        "ridge_angle_deg = 90 is out of range: allowed (0, 90)");
    ExpectRejected(
        GenerateRidged, [](auto& p) { p.ridge_angle_deg = 0.0; }, "ridge_angle_deg = 0");
    ExpectRejected(
        GenerateRidged, [](auto& p) { p.back_wall_angle_deg = 5.0; }, "back_wall_angle_deg = 5");
    ExpectRejected(
        GenerateRidged, [](auto& p) { p.back_wall_angle_deg = 91.0; }, "back_wall_angle_deg = 91");
    ExpectRejected(
        GenerateRidged, [](auto& p) { p.pitch_um = -1.0; }, "pitch_um = -1");
    ExpectRejected(
        GenerateRidged, [](auto& p) { p.pitch_um = 500.0; },
        "pitch_um = 500 um is a period larger than the patch");
    ExpectRejected(
        GenerateRidged, [](auto& p) { p.ridge_axis = static_cast<RidgeAxis>(7); }, "ridge_axis");
    ExpectRejected(
        GenerateRidged, [](auto& p) { p.resolution_um = 1e-4; }, "vertices");

    ExpectRejected(
        GenerateSinusoid, [](auto& p) { p.amplitude_um = -1.0; }, "amplitude_um = -1");
    ExpectRejected(
        GenerateSinusoid, [](auto& p) { p.wavelength_u_um = 0.0; }, "wavelength_u_um = 0");
    ExpectRejected(
        GenerateSinusoid, [](auto& p) { p.wavelength_v_um = 41.0; },
        "wavelength_v_um = 41 um is a period larger than the patch (size height_um");
    ExpectRejected(
        GenerateSinusoid, [](auto& p) { p.resolution_um = 1e-4; }, "vertices");

    ExpectRejected(
        GenerateHemispheres, [](auto& p) { p.radius_um = 0.0; }, "radius_um = 0");
    ExpectRejected(
        GenerateHemispheres, [](auto& p) { p.spacing_um = 4.0; },
        "spacing_um = 4 is out of range: allowed > 2 radius_um = 4");
    ExpectRejected(
        GenerateHemispheres, [](auto& p) { p.spacing_um = 30.0; },
        "spacing_um = 30 um is a period larger than the patch");
    ExpectRejected(
        GenerateHemispheres, [](auto& p) { p.resolution_um = 1e-4; }, "vertices");

    ExpectRejected(
        GenerateOverhang, [](auto& p) { p.center_height_um = 0.0; },
        "center_height_um = 0 is out of range: allowed (0, radius_um = 1.5)");
    ExpectRejected(
        GenerateOverhang, [](auto& p) { p.center_height_um = 1.5; }, "center_height_um = 1.5");
    ExpectRejected(
        GenerateOverhang, [](auto& p) { p.spacing_um = 2.9; }, "spacing_um = 2.9");

    ExpectRejected(
        GenerateAxicon, [](auto& p) { p.radius_y_um = 0.5; },
        "spacing_y_um = 1 is out of range: allowed > 2 radius_y_um = 1");
    ExpectRejected(
        GenerateAxicon, [](auto& p) { p.height_um = -0.3; }, "height_um = -0.3");
    ExpectRejected(
        GenerateAxicon, [](auto& p) { p.spacing_x_um = 4.0; },
        "spacing_x_um = 4 um is a period larger than the patch (size width_um = 3 um)");

    ExpectRejected(
        GenerateGrating, [](auto& p) { p.period_um = 0.0; }, "period_um = 0");
    ExpectRejected(
        GenerateGrating, [](auto& p) { p.period_um = 50.0; },
        "period_um = 50 um is a period larger than the patch (size width_um = 40 um)");
    ExpectRejected(
        GenerateGrating, [](auto& p) { p.depth_um = -0.1; }, "depth_um = -0.1");
    ExpectRejected(
        GenerateGrating, [](auto& p) { p.depth_um = 0.0; }, "depth_um = 0 is out of range");
    ExpectRejected(
        GenerateGrating,
        [](auto& p) {
            p.profile = GratingProfile::kBinary;
            p.duty = 1.0;
        },
        "duty = 1 is out of range: allowed (0, 1)");
    ExpectRejected(
        GenerateGrating, [](auto& p) { p.duty = 0.0; }, "duty = 0");
    ExpectRejected(
        GenerateGrating,
        [](auto& p) {
            p.profile = GratingProfile::kBlazed;
            p.blaze_deg = 90.0;
        },
        "blaze_deg = 90 is out of range: allowed (0, 90)");
    ExpectRejected(
        GenerateGrating,
        [](auto& p) {
            p.profile = GratingProfile::kBlazed;
            p.blaze_deg = -5.0;
        },
        "blaze_deg = -5");
    ExpectRejected(
        GenerateGrating, [](auto& p) { p.blaze_deg = 10.0; },
        "blaze_deg = 10 applies to profile blazed only (profile is sinusoidal)");
    ExpectRejected(
        GenerateGrating, [](auto& p) { p.chords_per_period = 5; },
        "chords_per_period = 5 is out of range: allowed even numbers >= 4");
    ExpectRejected(
        GenerateGrating, [](auto& p) { p.chords_per_period = 2; }, "chords_per_period = 2");
    ExpectRejected(
        GenerateGrating, [](auto& p) { p.rows = 0; }, "rows = 0 is out of range: allowed >= 1");
    ExpectRejected(
        GenerateGrating, [](auto& p) { p.size.height_um = 0.0; }, "size height_um = 0");
    ExpectRejected(
        GenerateGrating, [](auto& p) { p.resolution_um = 1e-4; }, "vertices");
    ExpectRejected(
        GenerateGrating, [](auto& p) { p.profile = static_cast<GratingProfile>(9); }, "profile");
    ExpectInvalid([] { ParseGratingProfile("square"); },
                  "profile 'square' is unknown: allowed sinusoidal, binary, blazed");
}

// --- generic entry point ----------------------------------------------------

TEST(ProceduralGeneric, KindsRoundTripAndDispatch) {
    for (ProceduralKind k :
         {ProceduralKind::kFlat, ProceduralKind::kRidged, ProceduralKind::kSinusoid,
          ProceduralKind::kHemispheres, ProceduralKind::kOverhang, ProceduralKind::kAxicon,
          ProceduralKind::kGrating}) {
        EXPECT_EQ(ParseProceduralKind(ToString(k)), k);
        const ProceduralParams params = DefaultProceduralParams(k);
        EXPECT_EQ(KindOf(params), k);
        const Mesh m = Generate(params);
        EXPECT_EQ(m.source.rfind(std::string(ToString(k)) + "(", 0), 0u) << m.source;
        ExpectCleanMesh(m, 0.0);
    }
    EXPECT_EQ(Generate(SinusoidParams{}).positions.size(),
              GenerateSinusoid(SinusoidParams{}).positions.size());
    for (GratingProfile p :
         {GratingProfile::kSinusoidal, GratingProfile::kBinary, GratingProfile::kBlazed}) {
        EXPECT_EQ(ParseGratingProfile(ToString(p)), p);
    }
    ExpectInvalid([] { ParseProceduralKind("bumps"); },
                  "unknown procedural microgeometry 'bumps': allowed flat, ridged");
}

}  // namespace
}  // namespace microscatter::microgeom
