// Speed of libs/brdf's microfacet models: Eval and Sample per second, single
// thread, over a fixed array of random direction pairs (random numbers for
// Sample), for Beckmann and GGX, isotropic and anisotropic, height-correlated
// Smith masking, F = 1. Target: >= 20 M evaluations/s per core for Beckmann
// and GGX. items_per_second is the figure to read.
// Also: the ridged model's Eval, a 128 × 128 slice in bsdfgen's layout (by
// quadrature, 4 × 4 points a bin, and by sampling, 1e6 draws), and the run time
// of C3's contrast study (60 configurations, contrast.h defaults).
// The sinusoid of C4 App. B (the smiley's pattern, A = 9, λu = 150, λv = 50
// µm): Eval, Sample, the roughness table's construction, and its accuracy
// against bsdfgen GS against time: the model's slice by sampling and
// bsdfgen's own GS slice on the mesh, each at growing sample counts, against
// one reference GS slice of 2^23 paths (33 × 33 bins, θi = 30°, φi = 90°),
// as the relative L1 over the bins where nothing is masked (where the model
// is exact) and over all bins (where App. B's masking shows).
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "microscatter/brdf/contrast.h"
#include "microscatter/brdf/microfacet.h"
#include "microscatter/brdf/ridged.h"
#include "microscatter/brdf/sinusoid.h"
#include "microscatter/brdf/slice.h"
#include "microscatter/bsdf/simulate.h"
#include "microscatter/microgeom/procedural.h"

namespace mb = microscatter::brdf;

namespace {

constexpr std::size_t kCount = 4096;

std::vector<mb::Vec3> RandomUpperDirections(std::size_t n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<mb::Vec3> out(n);
    for (mb::Vec3& w : out) {
        const double z = 1e-3 + (1.0 - 1e-3) * u(rng);
        const double r = std::sqrt(1.0 - z * z), phi = 2.0 * 3.14159265358979323846 * u(rng);
        w = {r * std::cos(phi), r * std::sin(phi), z};
    }
    return out;
}

mb::MicrofacetBrdf MakeBrdf(const benchmark::State& state) {
    const auto model =
        state.range(0) == 0 ? mb::MicrofacetModel::kBeckmann : mb::MicrofacetModel::kGgx;
    const bool anisotropic = state.range(1) != 0;
    return mb::MicrofacetBrdf(mb::MicrofacetDistribution(model, 0.3, anisotropic ? 0.1 : 0.3),
                              mb::SmithMasking::kHeightCorrelated);
}

void SetLabel(benchmark::State& state) {
    state.SetLabel(std::string(state.range(0) == 0 ? "beckmann" : "ggx") +
                   (state.range(1) != 0 ? " aniso" : " iso"));
}

void BM_MicrofacetEval(benchmark::State& state) {
    const mb::MicrofacetBrdf brdf = MakeBrdf(state);
    const auto wi = RandomUpperDirections(kCount, 1), wo = RandomUpperDirections(kCount, 2);
    for (auto _ : state) {
        double sum = 0.0;
        for (std::size_t k = 0; k < kCount; ++k) sum += brdf.Eval(wi[k], wo[k]);
        benchmark::DoNotOptimize(sum);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kCount));
    SetLabel(state);
}

void BM_MicrofacetPdf(benchmark::State& state) {
    const mb::MicrofacetBrdf brdf = MakeBrdf(state);
    const auto wi = RandomUpperDirections(kCount, 1), wo = RandomUpperDirections(kCount, 2);
    for (auto _ : state) {
        double sum = 0.0;
        for (std::size_t k = 0; k < kCount; ++k) sum += brdf.Pdf(wi[k], wo[k]);
        benchmark::DoNotOptimize(sum);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kCount));
    SetLabel(state);
}

void BM_MicrofacetSample(benchmark::State& state) {
    const mb::MicrofacetBrdf brdf = MakeBrdf(state);
    const auto wi = RandomUpperDirections(kCount, 1);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<std::array<double, 3>> us(kCount);
    for (auto& x : us) x = {u(rng), u(rng), u(rng)};
    for (auto _ : state) {
        double sum = 0.0;
        for (std::size_t k = 0; k < kCount; ++k) {
            const auto s = brdf.Sample(wi[k], us[k]);
            if (s) sum += s->weight;
        }
        benchmark::DoNotOptimize(sum);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kCount));
    SetLabel(state);
}

// Args: {model (0 Beckmann, 1 GGX), anisotropic (0, 1)}.
#define MICROFACET_ARGS ArgsProduct({{0, 1}, {0, 1}})
BENCHMARK(BM_MicrofacetEval)->MICROFACET_ARGS;
BENCHMARK(BM_MicrofacetPdf)->MICROFACET_ARGS;
BENCHMARK(BM_MicrofacetSample)->MICROFACET_ARGS;

void BM_RidgedEval(benchmark::State& state) {
    const mb::RidgedBrdf brdf(mb::RidgedParams{});
    const auto wi = RandomUpperDirections(kCount, 1), wo = RandomUpperDirections(kCount, 2);
    for (auto _ : state) {
        double sum = 0.0;
        for (std::size_t k = 0; k < kCount; ++k) sum += brdf.Eval(wi[k], wo[k]);
        benchmark::DoNotOptimize(sum);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kCount));
}
BENCHMARK(BM_RidgedEval);

// Items: bins.
void BM_RidgedSliceQuadrature(benchmark::State& state) {
    const mb::RidgedBrdf brdf(mb::RidgedParams{});
    mb::SliceSpec spec;
    const mb::SliceGrid grid{128, 128};
    for (auto _ : state) benchmark::DoNotOptimize(mb::EvaluateSlice(brdf, spec, grid));
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * grid.bin_count()));
}
BENCHMARK(BM_RidgedSliceQuadrature)->Unit(benchmark::kMillisecond);

// Items: samples.
void BM_RidgedSliceSampling(benchmark::State& state) {
    const mb::RidgedBrdf brdf(mb::RidgedParams{});
    mb::SliceSpec spec;
    const mb::SliceGrid grid{128, 128};
    for (auto _ : state) {
        benchmark::DoNotOptimize(mb::SampleSlice(brdf, spec, grid, 1'000'000, 1));
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * 1'000'000));
}
BENCHMARK(BM_RidgedSliceSampling)->Unit(benchmark::kMillisecond);

void BM_ContrastStudy(benchmark::State& state) {
    const mb::ContrastStudyOptions options;
    for (auto _ : state) benchmark::DoNotOptimize(mb::RunContrastStudy(options));
}
BENCHMARK(BM_ContrastStudy)->Unit(benchmark::kMicrosecond);

// Arg: 0 smooth facets (closed-form D), 1 rough (α = 0.05, tabulated D).
mb::SinusoidParams SmileyParams(bool rough) {
    mb::SinusoidParams p;
    p.alpha_u = p.alpha_v = rough ? 0.05 : 0.0;
    return p;
}

void BM_SinusoidEval(benchmark::State& state) {
    const mb::SinusoidBrdf brdf(SmileyParams(state.range(0) != 0));
    const auto wi = RandomUpperDirections(kCount, 1), wo = RandomUpperDirections(kCount, 2);
    for (auto _ : state) {
        double sum = 0.0;
        for (std::size_t k = 0; k < kCount; ++k) sum += brdf.Eval(wi[k], wo[k]);
        benchmark::DoNotOptimize(sum);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kCount));
    state.SetLabel(state.range(0) != 0 ? "rough" : "smooth");
}
BENCHMARK(BM_SinusoidEval)->Arg(0)->Arg(1);

// Eval where the lobe is: wo drawn by the model's own sampler for each wi, so
// every call pays for D, G and Fresnel (random pairs mostly miss the smooth
// model's bounded support and return early).
void BM_SinusoidEvalInLobe(benchmark::State& state) {
    const mb::SinusoidBrdf brdf(SmileyParams(state.range(0) != 0));
    const auto wi = RandomUpperDirections(kCount, 1);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.0, 0.75);  // the lobe's share of u[2]
    std::vector<mb::Vec3> in, out;
    for (std::size_t k = 0; in.size() < kCount; k = (k + 1) % kCount) {
        const auto s = brdf.Sample(wi[k], {u(rng) / 0.75, u(rng) / 0.75, u(rng)});
        if (!s) continue;
        in.push_back(wi[k]);
        out.push_back(s->wo);
    }
    for (auto _ : state) {
        double sum = 0.0;
        for (std::size_t k = 0; k < kCount; ++k) sum += brdf.Eval(in[k], out[k]);
        benchmark::DoNotOptimize(sum);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kCount));
    state.SetLabel(state.range(0) != 0 ? "rough" : "smooth");
}
BENCHMARK(BM_SinusoidEvalInLobe)->Arg(0)->Arg(1);

void BM_SinusoidSample(benchmark::State& state) {
    const mb::SinusoidBrdf brdf(SmileyParams(state.range(0) != 0));
    const auto wi = RandomUpperDirections(kCount, 1);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<std::array<double, 3>> us(kCount);
    for (auto& x : us) x = {u(rng), u(rng), u(rng)};
    for (auto _ : state) {
        double sum = 0.0;
        for (std::size_t k = 0; k < kCount; ++k) {
            const auto s = brdf.Sample(wi[k], us[k]);
            if (s) sum += s->weight;
        }
        benchmark::DoNotOptimize(sum);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kCount));
    state.SetLabel(state.range(0) != 0 ? "rough" : "smooth");
}
BENCHMARK(BM_SinusoidSample)->Arg(0)->Arg(1);

// The roughness table, built once per model: α = 0.05 and 0.1.
void BM_SinusoidTable(benchmark::State& state) {
    mb::SinusoidParams p = SmileyParams(true);
    p.alpha_u = p.alpha_v = 0.05 * double(state.range(0));
    for (auto _ : state) benchmark::DoNotOptimize(mb::SinusoidBrdf(p));
}
BENCHMARK(BM_SinusoidTable)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// --- accuracy against bsdfgen GS against time ------------------------------

constexpr int kAccuracyRes = 33;
constexpr double kThetaI = 30.0, kPhiI = 90.0;

microscatter::microgeom::Mesh SmileyMesh() {
    microscatter::microgeom::SinusoidParams g;
    g.amplitude_um = 9.0;
    g.wavelength_u_um = 150.0;
    g.wavelength_v_um = 50.0;
    g.size = {150.0, 50.0};
    g.resolution_um = 50.0 / 128.0;  // as tests/brdf/simulated_test.cpp
    return microscatter::microgeom::GenerateSinusoid(g);
}

std::vector<double> MeshSlice(const microscatter::microgeom::Mesh& mesh, std::uint64_t paths,
                              std::uint64_t seed) {
    namespace bs = microscatter::bsdf;
    bs::SimulationOptions o;
    o.mode = bs::Mode::kGS;
    o.incident = {bs::IncidentDirection{kThetaI, kPhiI, false}};
    o.grid = bs::OutgoingGrid{kAccuracyRes, kAccuracyRes};
    o.samples = paths;
    o.seed = seed;
    const bs::BsdfTable t = bs::Simulate(mesh, bs::Material::Parse("dielectric:1.5"), o);
    // The upper hemisphere (the BRDF) comes first in bsdfgen's bin order.
    std::vector<double> v;
    const std::size_t upper = static_cast<std::size_t>(kAccuracyRes) * kAccuracyRes;
    for (std::size_t k = 0; k < upper; ++k) v.push_back(t.slices[0].Value(k));
    return v;
}

// Bins whose corners see over every crest (simulated_test.cpp's UnmaskedBins).
std::vector<bool> UnmaskedBins() {
    const mb::SliceGrid grid{kAccuracyRes, kAccuracyRes};
    auto unmasked = [](double x, double y) {
        const double r = std::hypot(x, y);
        if (r >= 1.0) return false;
        return 9.0 * 2.0 * 3.14159265358979323846 * (std::abs(x) / 150.0 + std::abs(y) / 50.0) <
               std::sqrt(1.0 - r * r);
    };
    std::vector<bool> out(grid.bin_count());
    for (int j = 0; j < grid.height; ++j) {
        for (int i = 0; i < grid.width; ++i) {
            const double x0 = -1.0 + 2.0 * i / grid.width, x1 = x0 + 2.0 / grid.width;
            const double y1 = 1.0 - 2.0 * j / grid.height, y0 = y1 - 2.0 / grid.height;
            out[static_cast<std::size_t>(j) * grid.width + i] =
                unmasked(x0, y0) && unmasked(x1, y0) && unmasked(x0, y1) && unmasked(x1, y1);
        }
    }
    return out;
}

struct Reference {
    microscatter::microgeom::Mesh mesh;
    std::vector<double> values;
    std::vector<bool> unmasked;
};

const Reference& GsReference() {
    static const Reference r = [] {
        Reference x;
        x.mesh = SmileyMesh();
        x.values = MeshSlice(x.mesh, 1u << 23, 99);
        x.unmasked = UnmaskedBins();
        return x;
    }();
    return r;
}

void SetErrors(benchmark::State& state, const std::vector<double>& v) {
    const Reference& ref = GsReference();
    double d_all = 0, b_all = 0, d_un = 0, b_un = 0;
    for (std::size_t k = 0; k < v.size(); ++k) {
        const double d = std::abs(v[k] - ref.values[k]), b = std::abs(ref.values[k]);
        d_all += d;
        b_all += b;
        if (ref.unmasked[k]) {
            d_un += d;
            b_un += b;
        }
    }
    state.counters["l1_unmasked"] = d_un / b_un;
    state.counters["l1_all"] = d_all / b_all;
}

// Arg: log2 of the model's samples.
void BM_SinusoidAccuracyModel(benchmark::State& state) {
    GsReference();
    mb::SinusoidParams p = SmileyParams(false);
    p.rho_d = 0.0;
    const mb::SinusoidBrdf brdf(p);
    mb::SliceSpec spec;
    spec.theta_i_deg = kThetaI;
    spec.phi_i_deg = kPhiI;
    const mb::SliceGrid grid{kAccuracyRes, kAccuracyRes};
    std::vector<double> v;
    for (auto _ : state) v = mb::SampleSlice(brdf, spec, grid, 1ull << state.range(0), 5);
    SetErrors(state, v);
}
BENCHMARK(BM_SinusoidAccuracyModel)
    ->DenseRange(14, 22, 2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// Arg: log2 of bsdfgen's paths (all threads).
void BM_SinusoidAccuracyMeshGS(benchmark::State& state) {
    const Reference& ref = GsReference();
    std::vector<double> v;
    for (auto _ : state) v = MeshSlice(ref.mesh, 1ull << state.range(0), 7);
    SetErrors(state, v);
}
BENCHMARK(BM_SinusoidAccuracyMeshGS)
    ->DenseRange(14, 22, 2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
