// Speed and accuracy of the geometric-optics BSDF generator (libs/bsdf).
//
// * BM_RawIntersect: Embree's rtcIntersect1 throughput on the same mesh, with
//   the first rays of a pass (same coherent order and footprint, 2 threads):
//   the limit a path tracer on this machine can approach.
// * BM_Slice: one slice, GM, per backend, mesh (HEMISPHERES and OVERHANG at
//   about 0.5 M triangles) and material, with samples/s and rays/s. The ratio
//   of rays/s to BM_RawIntersect's is the figure to compare (same run).
// * BM_FiveMillion: the thesis' per-slice budget of 5 M samples (target: at
//   most 5 s here).
// * BM_ErrorVsTime: relative RMS error of a slice (over bins, weighted by the
//   reference: dominated by the peak bins) and the bin-wise relative RMS error
//   over the bins that hold 99 % of the reference's energy (every such bin
//   counts alike: the diffuse part), against a run with 100× the largest
//   sample count, for growing sample counts: error against time.
#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <tbb/parallel_for.h>
#include <xmmintrin.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>

#include "microscatter/bsdf/simulate.h"
#include "microscatter/microgeom/procedural.h"

namespace bs = microscatter::bsdf;
namespace mg = microscatter::microgeom;

namespace {

constexpr double kPi = 3.14159265358979323846;

// 0: HEMISPHERES (20×20 µm, r = 2, s = 5), 1: OVERHANG (12×12 µm), each at
// about 0.5 M triangles; 2: HEMISPHERES at the default tessellation (small).
const mg::Mesh& BenchMesh(int which) {
    static std::map<int, std::unique_ptr<mg::Mesh>> cache;
    auto& slot = cache[which];
    if (!slot) {
        if (which == 1) {
            mg::OverhangParams p;
            p.resolution_um = 0.073;
            slot = std::make_unique<mg::Mesh>(mg::GenerateOverhang(p));
        } else {
            mg::HemispheresParams p;
            if (which == 0) p.resolution_um = 0.1;
            slot = std::make_unique<mg::Mesh>(mg::GenerateHemispheres(p));
        }
    }
    return *slot;
}

bs::Material BenchMaterial(int which) {
    return which == 0 ? bs::Material::Mirror(1.0) : bs::Material::Parse("dielectric:1.5");
}

void BM_RawIntersect(benchmark::State& state) {
    const mg::Mesh& mesh = BenchMesh(int(state.range(0)));
    RTCDevice device = rtcNewDevice("");
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, mesh.positions.size()));
    auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, mesh.triangles.size()));
    std::memcpy(v, mesh.positions.data(), mesh.positions.size() * 12);
    std::memcpy(t, mesh.triangles.data(), mesh.triangles.size() * 12);
    rtcCommitGeometry(geometry);
    RTCScene scene = rtcNewScene(device);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    rtcAttachGeometry(scene, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(scene);
    // The first rays of a pass: 512² jittered strata in 8×8 tiles over the
    // tile, from the top of the slab toward θi = 30°.
    const int grid = 512;
    const double w = mesh.tiling.tile.width(), h = mesh.tiling.tile.height();
    const float dir[3] = {float(-std::sin(30 * kPi / 180)), 0.0f, float(-std::cos(30 * kPi / 180))};
    const float top = mg::Bounds(mesh).max.z + 0.01f;
    const std::size_t count = std::size_t(grid) * grid;
    std::int64_t hits = 0;
    for (auto _ : state) {
        std::atomic<std::int64_t> local_hits{0};
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, count, 4096),
            [&](auto range) {
                _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
                _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
                std::int64_t n = 0;
                for (std::size_t s = range.begin(); s != range.end(); ++s) {
                    const std::size_t tile = s / 64, local = s % 64, tiles = grid / 8;
                    const std::size_t ix = (tile % tiles) * 8 + local % 8;
                    const std::size_t iy = (tile / tiles) * 8 + local / 8;
                    RTCIntersectContext context;
                    rtcInitIntersectContext(&context);
                    RTCRayHit rh{};
                    rh.ray.org_x = float(mesh.tiling.tile.min_x + (double(ix) + 0.5) / grid * w);
                    rh.ray.org_y = float(mesh.tiling.tile.min_y + (double(iy) + 0.5) / grid * h);
                    rh.ray.org_z = top;
                    rh.ray.dir_x = dir[0];
                    rh.ray.dir_y = dir[1];
                    rh.ray.dir_z = dir[2];
                    rh.ray.tfar = 1e30f;
                    rh.ray.mask = 0xFFFFFFFFu;
                    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                    rtcIntersect1(scene, &context, &rh);
                    n += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
                }
                local_hits += n;
            },
            tbb::simple_partitioner());
        hits += local_hits;
    }
    benchmark::DoNotOptimize(hits);
    state.counters["triangles"] = double(mesh.triangle_count());
    state.counters["rays_per_s"] =
        benchmark::Counter(double(count) * double(state.iterations()), benchmark::Counter::kIsRate);
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
}
BENCHMARK(BM_RawIntersect)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("mesh")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// range(0): mesh, range(1): material (0 mirror, 1 dielectric), range(2): backend
// (0 Embree, 1 OpenCL), range(3): samples.
void RunSlice(benchmark::State& state, bs::Mode mode) {
    const mg::Mesh& mesh = BenchMesh(int(state.range(0)));
    bs::SimulationOptions o;
    o.mode = mode;
    o.incident = {bs::IncidentDirection{30.0, 0.0}};
    o.samples = std::uint64_t(state.range(3));
    o.backend = state.range(2) == 1 ? bs::BackendKind::kOpenCl : bs::BackendKind::kEmbree;
    const bs::Material material = BenchMaterial(int(state.range(1)));
    double rays = 0, samples = 0, seconds = 0;
    try {
        bs::Simulate(mesh, material, o);  // warm-up (OpenCL compiles its kernel once)
        for (auto _ : state) {
            const bs::BsdfTable t = bs::Simulate(mesh, material, o);
            rays += double(t.slices[0].rays);
            samples += double(t.slices[0].samples);
            seconds += t.slices[0].seconds;
        }
    } catch (const std::exception& e) {
        state.SkipWithError(e.what());
        return;
    }
    state.counters["triangles"] = double(mesh.triangle_count());
    state.counters["samples_per_s"] = samples / seconds;
    state.counters["rays_per_s"] = rays / seconds;
    state.counters["rays_per_sample"] = rays / samples;
}

void BM_Slice(benchmark::State& state) { RunSlice(state, bs::Mode::kGM); }
BENCHMARK(BM_Slice)
    ->ArgsProduct({{0, 1}, {0, 1}, {0, 1}, {1 << 20}})
    ->ArgNames({"mesh", "material", "backend", "samples"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

void BM_FiveMillion(benchmark::State& state) { RunSlice(state, bs::Mode::kGM); }
BENCHMARK(BM_FiveMillion)
    ->ArgsProduct({{0}, {0, 1}, {0}, {5'000'000}})
    ->ArgNames({"mesh", "material", "backend", "samples"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

// The reference slice of BM_ErrorVsTime (HEMISPHERES at the default
// tessellation, dielectric, θi = 30°, 64² bins): 100× the largest count below.
const bs::Slice& ReferenceSlice() {
    static const bs::Slice reference = [] {
        bs::SimulationOptions o;
        o.incident = {bs::IncidentDirection{30.0, 0.0}};
        o.grid = bs::OutgoingGrid{64, 64};
        o.samples = 100ull << 20;
        o.seed = 12345;
        return bs::Simulate(BenchMesh(2), BenchMaterial(1), o).slices[0];
    }();
    return reference;
}

void BM_ErrorVsTime(benchmark::State& state) {
    const bs::Slice& ref = ReferenceSlice();
    bs::SimulationOptions o;
    o.incident = {bs::IncidentDirection{30.0, 0.0}};
    o.grid = bs::OutgoingGrid{64, 64};
    o.samples = std::uint64_t(state.range(0));
    o.backend = state.range(1) == 1 ? bs::BackendKind::kOpenCl : bs::BackendKind::kEmbree;
    // The bins that hold 99 % of the reference's energy, largest first.
    std::vector<std::size_t> order(ref.direct.size());
    for (std::size_t b = 0; b < order.size(); ++b) order[b] = b;
    std::sort(order.begin(), order.end(),
              [&](std::size_t x, std::size_t y) { return ref.Value(x) > ref.Value(y); });
    double total = 0;
    for (std::size_t b : order) total += ref.Value(b);
    std::vector<std::size_t> bright;
    for (double acc = 0; acc < 0.99 * total && bright.size() < order.size();) {
        acc += ref.Value(order[bright.size()]);
        bright.push_back(order[bright.size()]);
    }
    double error = 0, binwise = 0, seconds = 0;
    int runs = 0;
    try {
        bs::Simulate(BenchMesh(2), BenchMaterial(1), o);  // warm-up
        for (auto _ : state) {
            // Four independent seeds per repetition: the error is an average.
            for (std::uint64_t seed = 1; seed <= 4; ++seed) {
                o.seed = seed;
                const bs::Slice s = bs::Simulate(BenchMesh(2), BenchMaterial(1), o).slices[0];
                double num = 0, den = 0;
                for (std::size_t b = 0; b < s.direct.size(); ++b) {
                    num += std::pow(s.Value(b) - ref.Value(b), 2);
                    den += std::pow(ref.Value(b), 2);
                }
                error += std::sqrt(num / den);
                double sum2 = 0;
                for (std::size_t b : bright) sum2 += std::pow(s.Value(b) / ref.Value(b) - 1, 2);
                binwise += std::sqrt(sum2 / double(bright.size()));
                seconds += s.seconds;
                ++runs;
            }
        }
    } catch (const std::exception& e) {
        state.SkipWithError(e.what());
        return;
    }
    state.counters["samples"] = double(o.samples);
    state.counters["relative_rms_error"] = error / runs;
    state.counters["binwise_rms_error"] = binwise / runs;
    state.counters["bright_bins"] = double(bright.size());
    state.counters["seconds"] = seconds / runs;
}
BENCHMARK(BM_ErrorVsTime)
    ->ArgsProduct({{1 << 12, 1 << 14, 1 << 16, 1 << 18, 1 << 20}, {0, 1}})
    ->ArgNames({"samples", "backend"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
