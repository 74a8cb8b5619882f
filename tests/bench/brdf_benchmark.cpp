// Speed of libs/brdf's microfacet models: Eval and Sample per second, single
// thread, over a fixed array of random direction pairs (random numbers for
// Sample), for Beckmann and GGX, isotropic and anisotropic, height-correlated
// Smith masking, F = 1. Target: >= 20 M evaluations/s per core for Beckmann
// and GGX. items_per_second is the figure to read.
// Also: the ridged model's Eval, a 128 × 128 slice in bsdfgen's layout (by
// quadrature, 4 × 4 points a bin, and by sampling, 1e6 draws), and the run time
// of C3's contrast study (60 configurations, contrast.h defaults).
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "microscatter/brdf/contrast.h"
#include "microscatter/brdf/microfacet.h"
#include "microscatter/brdf/ridged.h"
#include "microscatter/brdf/slice.h"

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

}  // namespace

BENCHMARK_MAIN();
