// Tests of the OpenCL backend (libs/bsdf/opencl_backend.cpp, kernels/bvh.h,
// kernels/trace.cl):
//   - the flat BVH: its structure, and the traversal (compiled on the host
//     from the same bvh.h) against a brute-force search over all triangles;
//   - whole passes on the OpenCL device against the same path code on the
//     host over the same BVH (same arithmetic: near-identical), and against
//     the Embree backend (another BVH and triangle test: identical but for
//     rounding at edges, where a path may take the other triangle);
//   - device selection, kernel loading from MICROSCATTER_KERNEL_DIR, errors.
// Tests that need a device skip with the reason when there is none.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "backend.h"
#include "kernels/bvh.h"
#include "microscatter/bsdf/simulate.h"
#include "microscatter/core/error.h"
#include "microscatter/microgeom/mesh.h"
#include "microscatter/microgeom/procedural.h"

// The host reference: path.h's tracer over the flat BVH, on the host.
#define MS_SCENE_PARAMS \
    const MsBvhNode *bvh_nodes, const MsBvhTriangle *bvh_triangles, const float *vertices
#define MS_SCENE_ARGS bvh_nodes, bvh_triangles, vertices

static inline int MsIntersect(MS_SCENE_PARAMS, MsVec3 org, MsVec3 dir, float tfar, float* t_hit,
                              ms_u32* prim, float* b1, float* b2) {
    return MsBvhIntersect(bvh_nodes, bvh_triangles, vertices, org.x, org.y, org.z, dir.x, dir.y,
                          dir.z, tfar, t_hit, prim, b1, b2);
}

#include "kernels/path_host.h"

namespace microscatter::bsdf::detail {
namespace {

namespace mg = microscatter::microgeom;

constexpr double kPi = 3.14159265358979323846;

bool HaveOpenClDevice() {
    static const bool have = [] {
        const std::vector<std::string> lines = ListOpenClDevices();
        return !lines.empty() && lines.front().rfind("0:", 0) == 0;
    }();
    return have;
}

#define SKIP_WITHOUT_OPENCL()                                                    \
    do {                                                                         \
        if (!HaveOpenClDevice()) {                                               \
            GTEST_SKIP() << "no OpenCL device: " << ListOpenClDevices().front(); \
        }                                                                        \
    } while (false)

// The scene as simulate.cpp makes it, with flat facets (face normals only).
TraceScene MakeScene(const mg::Mesh& mesh, bool periodic) {
    return MakeTraceScene(
        mesh, periodic && mesh.tiling.periodic ? Boundary::kPeriodic : Boundary::kOpen, 0.0);
}

MsSliceParams MakeParams(const TraceScene& scene, double theta_deg, double phi_deg, int material,
                         int n_weights, int grid) {
    MsSliceParams p{};
    p.key = MsMix64(0x1234567ull + static_cast<ms_u64>(theta_deg * 1000.0 + phi_deg));
    for (int a = 0; a < 3; ++a) {
        p.box_min[a] = scene.box_min[a];
        p.box_max[a] = scene.box_max[a];
    }
    const double theta = theta_deg * kPi / 180.0, phi = phi_deg * kPi / 180.0;
    p.wi[0] = static_cast<float>(std::sin(theta) * std::cos(phi));
    p.wi[1] = static_cast<float>(std::sin(theta) * std::sin(phi));
    p.wi[2] = static_cast<float>(std::cos(theta));
    for (int k = 0; k < 4; ++k) p.footprint[k] = scene.footprint[k];
    p.eta_outside = 1.0f;
    p.eta_inside = 1.5f;
    p.mirror_reflectance = 0.9f;  // not 1: the weights then tell the depth
    p.eps = scene.eps;
    p.material = material;
    p.periodic = scene.periodic ? 1 : 0;
    p.max_depth = 50;
    p.max_wraps = 20;
    p.single_bounce = 0;
    p.res_w = 32;
    p.res_h = 32;
    p.grid = grid;
    p.pass = 3;
    p.n_weights = n_weights;
    p.fresnel_size = material == MS_MATERIAL_CONDUCTOR ? 65 : 0;
    return p;
}

// A smooth made-up F_r(cos) per channel (conductor-like: high, rising to 1).
std::vector<float> MakeFresnel(int n_weights, int size) {
    std::vector<float> table(static_cast<std::size_t>(n_weights * size));
    for (int c = 0; c < n_weights; ++c) {
        for (int k = 0; k < size; ++k) {
            const double cos_i = double(k) / double(size - 1);
            table[static_cast<std::size_t>(c * size + k)] =
                static_cast<float>(0.6 + 0.1 * c + (0.3 - 0.1 * c) * std::pow(1.0 - cos_i, 5.0));
        }
    }
    return table;
}

struct PassResult {
    std::vector<MsPathOutcome> outcomes;
    std::vector<float> weights;
    std::uint64_t rays = 0;
};

PassResult RunBackend(TraceBackend& backend, const MsSliceParams& p,
                      const std::vector<float>& fresnel) {
    const std::size_t count = static_cast<std::size_t>(p.grid) * static_cast<std::size_t>(p.grid);
    PassResult r;
    r.outcomes.assign(count, MsPathOutcome{-100, -100});
    r.weights.assign(count * static_cast<std::size_t>(p.n_weights), -1.0f);
    r.rays = backend.TracePass(p, fresnel, r.outcomes.data(), r.weights.data());
    return r;
}

PassResult RunHost(const FlatBvh& bvh, const TraceScene& scene, const MsSliceParams& p,
                   const std::vector<float>& fresnel) {
    const std::size_t count = static_cast<std::size_t>(p.grid) * static_cast<std::size_t>(p.grid);
    const std::size_t n_weights = static_cast<std::size_t>(p.n_weights);
    PassResult r;
    r.outcomes.resize(count);
    r.weights.resize(count * n_weights);
    const float* vertices = &scene.mesh->positions.data()->x;
    ms_u32 rays = 0;
    float scratch[MS_MAX_WEIGHTS];
    for (std::size_t s = 0; s < count; ++s) {
        MsTracePath(bvh.nodes.data(), bvh.triangles.data(), vertices, scene.face_normals.data(),
                    fresnel.empty() ? nullptr : fresnel.data(), &p, static_cast<ms_u32>(s),
                    &r.outcomes[s], scratch, &rays);
        for (std::size_t c = 0; c < n_weights; ++c) r.weights[s * n_weights + c] = scratch[c];
    }
    r.rays = rays;
    return r;
}

// Fraction of samples with the same outcome (bin and depth); where they
// agree, the weights must agree to 1e-5; the ray counts to `ray_tolerance`.
double ExpectAgreement(const PassResult& a, const PassResult& b, int n_weights,
                       double ray_tolerance) {
    EXPECT_EQ(a.outcomes.size(), b.outcomes.size());
    std::size_t same = 0;
    double worst_weight = 0.0;
    for (std::size_t s = 0; s < a.outcomes.size(); ++s) {
        EXPECT_GE(a.outcomes[s].bin, MS_HIGHER_ORDER) << "sample " << s << " not written";
        if (a.outcomes[s].bin != b.outcomes[s].bin || a.outcomes[s].depth != b.outcomes[s].depth) {
            continue;
        }
        ++same;
        for (int c = 0; c < n_weights; ++c) {
            const std::size_t k =
                s * static_cast<std::size_t>(n_weights) + static_cast<std::size_t>(c);
            worst_weight = std::max(worst_weight, double(std::fabs(a.weights[k] - b.weights[k])));
        }
    }
    EXPECT_LE(worst_weight, 1e-5);
    const double ra = double(a.rays), rb = double(b.rays);
    EXPECT_LE(std::fabs(ra - rb), ray_tolerance * std::max(ra, rb)) << ra << " vs " << rb;
    return double(same) / double(a.outcomes.size());
}

// The outcomes must exercise the path code: most paths leave with a bin,
// and some after several interactions.
void ExpectVariedPaths(const PassResult& r, int min_depth_seen) {
    std::size_t binned = 0;
    int deepest = 0;
    for (const MsPathOutcome& o : r.outcomes) {
        if (o.bin >= 0) ++binned;
        deepest = std::max(deepest, o.depth);
    }
    EXPECT_GT(binned, r.outcomes.size() / 2);
    EXPECT_GE(deepest, min_depth_seen);
}

mg::Mesh Hemispheres(double resolution_um) {
    mg::HemispheresParams hp;
    hp.resolution_um = resolution_um;
    return mg::GenerateHemispheres(hp);
}

// --- The flat BVH ------------------------------------------------------------

TEST(FlatBvh, HoldsEveryTriangleOnceInsideNestedBoxes) {
    const mg::Mesh mesh = Hemispheres(0.0);
    const FlatBvh bvh = BuildFlatBvh(mesh);
    ASSERT_EQ(bvh.triangles.size(), mesh.triangles.size());
    ASSERT_GT(bvh.nodes.size(), 2u);
    EXPECT_LT(bvh.depth, MS_BVH_MAX_DEPTH);
    std::vector<int> seen(mesh.triangles.size(), 0);
    const auto inside = [](const MsBvhNode& outer, const float lo[3], const float hi[3]) {
        for (int a = 0; a < 3; ++a) {
            if (lo[a] < outer.lower[a] || hi[a] > outer.upper[a]) return false;
        }
        return true;
    };
    std::size_t leaves = 0;
    for (std::size_t i = 0; i < bvh.nodes.size(); ++i) {
        const MsBvhNode& n = bvh.nodes[i];
        if (n.count == MS_BVH_INNER) {
            ASSERT_LT(n.index, bvh.nodes.size());
            ASSERT_GT(n.index, i + 1);
            EXPECT_TRUE(inside(n, bvh.nodes[i + 1].lower, bvh.nodes[i + 1].upper)) << i;
            EXPECT_TRUE(inside(n, bvh.nodes[n.index].lower, bvh.nodes[n.index].upper)) << i;
            continue;
        }
        ++leaves;
        ASSERT_GE(n.count, 1u);
        ASSERT_LE(n.count, static_cast<unsigned>(MS_BVH_MAX_LEAF));
        for (unsigned k = 0; k < n.count; ++k) {
            const MsBvhTriangle& tri = bvh.triangles[n.index + k];
            ASSERT_LT(tri.prim, mesh.triangles.size());
            ++seen[tri.prim];
            for (int v = 0; v < 3; ++v) {
                EXPECT_EQ(tri.v[v], mesh.triangles[tri.prim][static_cast<std::size_t>(v)]);
                const mg::Vec3f& p = mesh.positions[tri.v[v]];
                const float xyz[3] = {p.x, p.y, p.z};
                EXPECT_TRUE(inside(n, xyz, xyz)) << "leaf " << i;
            }
        }
    }
    EXPECT_EQ(bvh.nodes.size(), 2 * leaves - 1);  // binary
    EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));
}

TEST(FlatBvh, EmptyMeshIsOneEmptyLeafThatNothingHits) {
    mg::Mesh mesh;
    const FlatBvh bvh = BuildFlatBvh(mesh);
    ASSERT_EQ(bvh.nodes.size(), 1u);
    EXPECT_EQ(bvh.nodes[0].count, 0u);
    float t = 0.0f;
    unsigned prim = 0;
    float b1 = 0.0f, b2 = 0.0f;
    EXPECT_EQ(MsBvhIntersect(bvh.nodes.data(), bvh.triangles.data(), nullptr, 0, 0, 1, 0, 0, -1,
                             10.0f, &t, &prim, &b1, &b2),
              0);
}

// The traversal finds the nearest hit that testing every triangle finds, for
// random rays through HEMISPHERES and OVERHANG patches: half from anywhere in
// any direction (a fifth of those along an axis: zero direction components),
// half from above at grazing angles, which cross several caps (so that the
// first hit found is often not the nearest).
void ExpectNearestHits(const mg::Mesh& mesh, unsigned seed) {
    const FlatBvh bvh = BuildFlatBvh(mesh);
    const float* vertices = &mesh.positions.data()->x;
    const mg::Box3 box = mg::Bounds(mesh);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    std::normal_distribution<float> gauss(0.0f, 1.0f);
    constexpr int kRays = 3000;
    int hits = 0, multiple = 0, mismatches = 0;
    for (int r = 0; r < kRays; ++r) {
        float o[3] = {box.min.x + (box.max.x - box.min.x) * u01(rng),
                      box.min.y + (box.max.y - box.min.y) * u01(rng),
                      box.min.z - 0.5f + (box.max.z - box.min.z + 1.0f) * u01(rng)};
        float d[3] = {gauss(rng), gauss(rng), gauss(rng)};
        if (r % 2 == 1) {  // grazing, from above
            o[2] = box.max.z + 0.1f;
            const float theta = 1.2f + 0.35f * u01(rng), phi = 6.2831853f * u01(rng);
            d[0] = std::sin(theta) * std::cos(phi);
            d[1] = std::sin(theta) * std::sin(phi);
            d[2] = -std::cos(theta);
        } else if (r % 10 == 0) {  // along an axis
            const int axis = (r / 10) % 3;
            for (int a = 0; a < 3; ++a) d[a] = a == axis ? (r % 20 == 0 ? 1.0f : -1.0f) : 0.0f;
        }
        const float len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (float& c : d) c /= len;
        const float tfar = r % 3 == 0 ? 10.0f * u01(rng) : 1e30f;

        float t_brute = tfar;
        unsigned prim_brute = 0;
        int crossed = 0;
        for (const MsBvhTriangle& tri : bvh.triangles) {
            float c1, c2;
            const float t =
                MsBvhTriangleHit(vertices, &tri, o[0], o[1], o[2], d[0], d[1], d[2], &c1, &c2);
            if (t > 0.0f && t < tfar) ++crossed;
            if (t > 0.0f && t < t_brute) {
                t_brute = t;
                prim_brute = tri.prim;
            }
        }
        float t_bvh = -1.0f;
        unsigned prim_bvh = 0;
        float b1 = 0.0f, b2 = 0.0f;
        const bool hit_bvh =
            MsBvhIntersect(bvh.nodes.data(), bvh.triangles.data(), vertices, o[0], o[1], o[2], d[0],
                           d[1], d[2], tfar, &t_bvh, &prim_bvh, &b1, &b2) != 0;
        hits += crossed > 0 ? 1 : 0;
        multiple += crossed > 2 ? 1 : 0;
        // A tie (a ray through an edge or vertex) may name either triangle,
        // at the same distance.
        if (hit_bvh != (crossed > 0) || (hit_bvh && t_bvh != t_brute)) {
            ++mismatches;
            ADD_FAILURE() << mesh.source << " ray " << r << ": brute force " << crossed
                          << " crossings, nearest t " << t_brute << " prim " << prim_brute
                          << "; BVH " << hit_bvh << " t " << t_bvh << " prim " << prim_bvh;
            if (mismatches > 10) break;
        }
    }
    EXPECT_EQ(mismatches, 0);
    EXPECT_GT(hits, kRays / 3);       // the test rays do meet the surface,
    EXPECT_GT(multiple, kRays / 10);  // many cross it more than twice
}

TEST(FlatBvh, TraversalFindsTheBruteForceNearestHit) {
    ExpectNearestHits(Hemispheres(0.5), 20240611u);  // coarser: brute force is quadratic
    mg::OverhangParams op;
    op.resolution_um = 0.4;
    ExpectNearestHits(mg::GenerateOverhang(op), 7u);
}

// --- Whole passes on the device ----------------------------------------------

struct PassCase {
    const char* name;
    int mesh;  // 0 flat, 1 ridged, 2 hemispheres, 3 overhang
    bool periodic;
    double theta_deg, phi_deg;
    int material;
    int n_weights;
    int grid;
};

mg::Mesh MakeMesh(int which) {
    switch (which) {
        case 0: {
            mg::FlatParams fp;
            fp.resolution_um = 1.0;
            return mg::GenerateFlat(fp);
        }
        case 1: {
            mg::RidgedParams rp;
            rp.ridge_angle_deg = 30.0;
            rp.resolution_um = 20.0;
            return mg::GenerateRidged(rp);
        }
        case 2:
            return Hemispheres(0.0);
        default:
            return mg::GenerateOverhang(mg::OverhangParams{});
    }
}

const PassCase kCases[] = {
    {"FlatNormalMirror", 0, true, 0.0, 0.0, MS_MATERIAL_MIRROR, 1, 64},
    {"RidgedDielectric", 1, true, 40.0, 80.0, MS_MATERIAL_DIELECTRIC, 0, 64},
    {"HemispheresNormalMirror", 2, true, 0.0, 0.0, MS_MATERIAL_MIRROR, 1, 128},
    {"HemispheresGrazingConductor", 2, true, 75.0, 20.0, MS_MATERIAL_CONDUCTOR, 3, 128},
    {"HemispheresOpenDielectric", 2, false, 35.0, 200.0, MS_MATERIAL_DIELECTRIC, 0, 128},
    {"OverhangMirror", 3, true, 50.0, 45.0, MS_MATERIAL_MIRROR, 1, 128},
    {"OverhangOpenDielectricOddGrid", 3, false, 20.0, 300.0, MS_MATERIAL_DIELECTRIC, 0, 12},
};

// Each case's mesh, scene, pass parameters and Fresnel table.
class OpenClPass : public ::testing::TestWithParam<PassCase> {
  protected:
    void SetUp() override {
        const PassCase& c = GetParam();
        mesh_ = MakeMesh(c.mesh);
        scene_ = MakeScene(mesh_, c.periodic);
        params_ = MakeParams(scene_, c.theta_deg, c.phi_deg, c.material, c.n_weights, c.grid);
        if (c.material == MS_MATERIAL_CONDUCTOR)
            fresnel_ = MakeFresnel(c.n_weights, params_.fresnel_size);
    }
    mg::Mesh mesh_;
    TraceScene scene_;  // refers to mesh_
    MsSliceParams params_{};
    std::vector<float> fresnel_;
};

// The device runs the same code as the host reference over the same BVH, so
// the paths agree but for the rare sample whose rounding differs (the
// device's compiler may order operations differently).
TEST_P(OpenClPass, MatchesTheHostTraversal) {
    SKIP_WITHOUT_OPENCL();
    const PassCase& c = GetParam();
    std::unique_ptr<TraceBackend> backend = MakeOpenClBackend(scene_, "");
    const PassResult device = RunBackend(*backend, params_, fresnel_);
    const PassResult host = RunHost(BuildFlatBvh(mesh_), scene_, params_, fresnel_);
    EXPECT_GE(ExpectAgreement(device, host, c.n_weights, 1e-3), 0.999);
    ExpectVariedPaths(device, c.mesh >= 2 ? 3 : 1);
}

// Against the Embree backend (its own BVH, Embree's robust triangle test):
// the same paths but where rounding at an edge sends one to the neighbour.
TEST_P(OpenClPass, MatchesTheEmbreeBackend) {
    SKIP_WITHOUT_OPENCL();
    const PassCase& c = GetParam();
    std::unique_ptr<TraceBackend> opencl = MakeOpenClBackend(scene_, "");
    std::unique_ptr<TraceBackend> embree = MakeEmbreeBackend(scene_, 2);
    const PassResult a = RunBackend(*opencl, params_, fresnel_);
    const PassResult b = RunBackend(*embree, params_, fresnel_);
    EXPECT_GE(ExpectAgreement(a, b, c.n_weights, 2e-3), 0.999);
    // The same backend again: the same numbers (no state between passes).
    const PassResult again = RunBackend(*opencl, params_, fresnel_);
    EXPECT_EQ(ExpectAgreement(a, again, c.n_weights, 0.0), 1.0);
}

INSTANTIATE_TEST_SUITE_P(Meshes, OpenClPass, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<PassCase>& case_info) {
                             return std::string(case_info.param.name);
                         });

// A Fresnel table that changes between passes is uploaded again.
TEST(OpenClBackend, UsesTheFresnelTableOfEachPass) {
    SKIP_WITHOUT_OPENCL();
    const mg::Mesh mesh = Hemispheres(0.0);
    const TraceScene scene = MakeScene(mesh, true);
    const MsSliceParams p = MakeParams(scene, 30.0, 10.0, MS_MATERIAL_CONDUCTOR, 2, 32);
    std::vector<float> fresnel = MakeFresnel(2, p.fresnel_size);
    std::unique_ptr<TraceBackend> backend = MakeOpenClBackend(scene, "");
    const PassResult first = RunBackend(*backend, p, fresnel);
    for (float& f : fresnel) f *= 0.5f;
    const PassResult second = RunBackend(*backend, p, fresnel);
    const PassResult host = RunHost(BuildFlatBvh(mesh), scene, p, fresnel);
    EXPECT_GE(ExpectAgreement(second, host, 2, 1e-3), 0.999);
    EXPECT_NE(first.weights, second.weights);
}

// --- Devices, kernels, errors ------------------------------------------------

TEST(OpenClBackend, SelectsDevicesByIndexAndName) {
    SKIP_WITHOUT_OPENCL();
    EXPECT_TRUE(OpenClAvailable());
    const std::vector<std::string> devices = ListOpenClDevices();
    ASSERT_FALSE(devices.empty());
    const mg::Mesh mesh = MakeMesh(0);
    const TraceScene scene = MakeScene(mesh, true);
    std::unique_ptr<TraceBackend> first = MakeOpenClBackend(scene, "");
    EXPECT_EQ(first->name(), "opencl");
    EXPECT_NE(first->device().find("compute units"), std::string::npos) << first->device();
    EXPECT_EQ(MakeOpenClBackend(scene, "0:0")->device(), first->device());
    // The platform's name, in other case, from the listing "0:0 <platform>: <device>".
    const std::string line = devices.front();
    std::string platform = line.substr(4, line.find(": ") - 4);
    for (char& ch : platform) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    EXPECT_EQ(MakeOpenClBackend(scene, platform)->device(), first->device());
    for (const char* spec : {"no such device anywhere", "7:3"}) {
        try {
            MakeOpenClBackend(scene, spec);
            ADD_FAILURE() << spec << " was accepted";
        } catch (const RuntimeFailure& e) {
            const std::string message = e.what();
            EXPECT_NE(message.find(spec), std::string::npos) << message;
            EXPECT_NE(message.find(devices.front()), std::string::npos) << message;
        }
    }
}

class KernelDir : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = std::filesystem::temp_directory_path() /
               ("microscatter_kernels_" + std::to_string(::getpid()));
        std::filesystem::create_directories(dir_);
    }
    void TearDown() override {
        ::unsetenv("MICROSCATTER_KERNEL_DIR");
        std::filesystem::remove_all(dir_);
    }
    void CopyKernels() {
        const std::filesystem::path src =
            std::filesystem::path(MICROSCATTER_SOURCE_DIR) / "libs" / "bsdf" / "kernels";
        for (const char* name : {"bvh.h", "path.h", "trace.cl"}) {
            std::filesystem::copy_file(src / name, dir_ / name,
                                       std::filesystem::copy_options::overwrite_existing);
        }
    }
    std::filesystem::path dir_;
};

TEST_F(KernelDir, LoadsTheKernelsFromTheFolderAndReportsBuildErrors) {
    SKIP_WITHOUT_OPENCL();
    const mg::Mesh mesh = MakeMesh(0);
    const TraceScene scene = MakeScene(mesh, true);
    ::setenv("MICROSCATTER_KERNEL_DIR", dir_.c_str(), 1);
    EXPECT_THROW(MakeOpenClBackend(scene, ""), IoError);  // the folder is empty
    CopyKernels();
    const MsSliceParams p = MakeParams(scene, 10.0, 0.0, MS_MATERIAL_MIRROR, 1, 16);
    std::unique_ptr<TraceBackend> from_dir = MakeOpenClBackend(scene, "");
    const PassResult a = RunBackend(*from_dir, p, {});
    {
        std::ofstream out(dir_ / "trace.cl", std::ios::app);
        out << "\nthis is not OpenCL C;\n";
    }
    try {
        MakeOpenClBackend(scene, "");
        ADD_FAILURE() << "a broken trace.cl was built";
    } catch (const RuntimeFailure& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("clBuildProgram"), std::string::npos) << message;
        EXPECT_NE(message.find("CL_BUILD_PROGRAM_FAILURE"), std::string::npos) << message;
        EXPECT_NE(message.find("trace.cl"), std::string::npos) << message;  // the log's file name
    }
    ::unsetenv("MICROSCATTER_KERNEL_DIR");
    const PassResult b = RunBackend(*MakeOpenClBackend(scene, ""), p, {});
    EXPECT_EQ(ExpectAgreement(a, b, 1, 0.0), 1.0);
}

TEST(OpenClBackend, RejectsInconsistentInput) {
    SKIP_WITHOUT_OPENCL();
    const mg::Mesh mesh = MakeMesh(0);
    TraceScene scene = MakeScene(mesh, true);
    std::unique_ptr<TraceBackend> backend = MakeOpenClBackend(scene, "");
    MsSliceParams p = MakeParams(scene, 10.0, 0.0, MS_MATERIAL_CONDUCTOR, 2, 16);
    std::vector<MsPathOutcome> outcomes(256);
    std::vector<float> weights(512);
    EXPECT_THROW(backend->TracePass(p, {0.5f, 0.5f}, outcomes.data(), weights.data()),
                 InvalidArgument);  // table too small
    p.material = MS_MATERIAL_MIRROR;
    p.n_weights = MS_MAX_WEIGHTS + 1;
    EXPECT_THROW(backend->TracePass(p, {}, outcomes.data(), weights.data()), InvalidArgument);
    scene.face_normals.pop_back();
    EXPECT_THROW(MakeOpenClBackend(scene, ""), InvalidArgument);
}

}  // namespace
}  // namespace microscatter::bsdf::detail

// The whole generator on both backends (smooth shading normals included):
// per-bin values agree within their standard errors (χ² over the bins with
// signal, with independent seeds so the comparison is statistical and not an
// identity), and the energy terms within 4σ. HEMISPHERES with a mirror, and a
// dielectric ridged patch (C3 ridges), as the issue asks.
namespace microscatter::bsdf::detail {
namespace {

void ExpectBackendsAgree(const microgeom::Mesh& mesh, const bsdf::Material& material) {
    bsdf::SimulationOptions o;
    o.incident = {bsdf::IncidentDirection{35.0, 20.0}};
    o.grid = bsdf::OutgoingGrid{24, 24};
    o.samples = 1 << 18;
    o.backend = bsdf::BackendKind::kEmbree;
    o.seed = 3;
    const bsdf::BsdfTable a = bsdf::Simulate(mesh, material, o);
    o.backend = bsdf::BackendKind::kOpenCl;
    o.seed = 4;
    const bsdf::BsdfTable b = bsdf::Simulate(mesh, material, o);
    const bsdf::Slice& sa = a.slices[0];
    const bsdf::Slice& sb = b.slices[0];
    double chi2 = 0.0;
    int dof = 0;
    for (std::size_t bin = 0; bin < a.grid.bin_count(); ++bin) {
        const double var = double(sa.standard_error[bin]) * sa.standard_error[bin] +
                           double(sb.standard_error[bin]) * sb.standard_error[bin];
        // Bins with a few paths only are not Gaussian; keep those with ≥ 25.
        const double per_path = double(a.grid.bins_per_hemisphere()) / 4.0 / double(sa.samples);
        if (var <= 0.0 || std::min(sa.Value(bin), sb.Value(bin)) < 25 * per_path) continue;
        chi2 += std::pow(sa.Value(bin) - sb.Value(bin), 2) / var;
        ++dof;
    }
    // Faceted ridges send their light into a few bins only.
    ASSERT_GE(dof, 8) << mesh.source;
    // One-sided: the per-bin errors are the iid estimate, which overstates the
    // spread of stratified passes (chi2 well below dof when both agree);
    // backends that disagree push chi2 far above dof.
    EXPECT_LT(chi2, dof + 5.0 * std::sqrt(2.0 * dof)) << mesh.source << ": chi2 " << chi2;
    auto close = [&](double x, double y, double ex, double ey, const char* what) {
        EXPECT_NEAR(x, y, 4.0 * std::hypot(ex, ey) + 1e-12) << mesh.source << " " << what;
    };
    close(sa.energy.reflected(), sb.energy.reflected(),
          sa.energy_standard_error.reflected_direct + sa.energy_standard_error.reflected_indirect,
          sb.energy_standard_error.reflected_direct + sb.energy_standard_error.reflected_indirect,
          "reflected");
    close(
        sa.energy.transmitted(), sb.energy.transmitted(),
        sa.energy_standard_error.transmitted_direct + sa.energy_standard_error.transmitted_indirect,
        sb.energy_standard_error.transmitted_direct + sb.energy_standard_error.transmitted_indirect,
        "transmitted");
}

}  // namespace

TEST(OpenClBackend, AgreesWithEmbreeThroughTheWholeGenerator) {
    SKIP_WITHOUT_OPENCL();
    ExpectBackendsAgree(microgeom::Generate(microgeom::DefaultProceduralParams(
                            microgeom::ProceduralKind::kHemispheres)),
                        bsdf::Material::Mirror(1.0));
    microgeom::RidgedParams ridges;
    ridges.ridge_angle_deg = 30.0;
    ridges.pitch_um = 10.0;
    ridges.size = microgeom::PatchSize{40.0, 40.0};
    ExpectBackendsAgree(microgeom::GenerateRidged(ridges), bsdf::Material::Parse("dielectric:1.5"));
}

}  // namespace microscatter::bsdf::detail
