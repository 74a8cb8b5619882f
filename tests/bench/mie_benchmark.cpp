// Speed and stability of libs/mie, single thread.
//
// Targets (issue 6): one µ′s spectrum for 2 modes × ~200 radii × 100
// wavelengths ≤ 30 ms from scratch and ≤ 1 ms once the kernel is precomputed;
// a two-type fit with multi-start ≤ 100 ms. Cases:
//   BM_SphereEfficiencies/x      Qext, Qsca, g of one sphere (m = 1.1), x = 1..1000
//   BM_SpectrumFromScratch       both kernels (201 radii × 100 λ each) + µ′s
//   BM_SpectrumFromKernel        µ′s of 2 modes on precomputed kernels
//   BM_BulkAdaptive              ComputeBulkProperties, 100 λ, tolerance 1e-5
//   BM_Fit/method/starts         reduced fat milk (C2 Table 3), 1% noise, 49 λ,
//                                from C2 Table 2's guesses; kernel_ms counter
//   BM_Stability/method/noise‰/recipe
//                                100 random initial guesses per noise level:
//                                median and 90th percentile of the recovery
//                                error (RMS of ln(fitted/true) over the free
//                                parameters), Ceres 8-start vs one Nelder–Mead
//                                start from the same guess; recipe 0: all six
//                                free, 1: C2 §4's recipe (known v, σ/µ >= 0.3,
//                                four free); run once.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "microscatter/mie/distribution.h"
#include "microscatter/mie/fit.h"
#include "microscatter/mie/presets.h"
#include "microscatter/mie/sphere.h"

namespace mie = microscatter::mie;
namespace sp = microscatter::spectral;

namespace {

std::vector<double> Wavelengths(int count, double from = 465.0, double to = 945.0) {
    std::vector<double> wl(static_cast<std::size_t>(count));
    for (int i = 0; i < count; ++i)
        wl[static_cast<std::size_t>(i)] = from + (to - from) * i / (count - 1);
    return wl;
}

const sp::IorModel& Water() {
    static const auto water = [] {
        auto w = std::make_unique<sp::WaterIor>();
        w->set_extrapolation_allowed(true);
        return w;
    }();
    return *water;
}

std::vector<mie::LognormalMode> Truth() {
    auto modes = mie::FindPreset("reduced-fat-milk").modes;
    modes[0].volume_fraction = 0.025;
    modes[0].mean_um = 0.057;
    modes[0].std_um = 0.043;
    modes[1].volume_fraction = 0.012;
    modes[1].mean_um = 0.82;
    modes[1].std_um = 0.49;
    return modes;
}

void BM_SphereEfficiencies(benchmark::State& state) {
    const double x = static_cast<double>(state.range(0));
    for (auto _ : state) {
        const auto q = mie::SphereEfficiencies({1.1, 0.0}, x);
        benchmark::DoNotOptimize(q.qsca + q.g);
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
    state.counters["terms"] = mie::WiscombeTermCount(x);
}

// Kernels over each mode's α ± 4β (99.994% of its volume), 201 radii.
std::pair<double, double> Range(const mie::LognormalMode& m) {
    const auto s = mie::ShapeFromMeanStd(m.mean_um, m.std_um);
    return {std::exp(s.alpha - 4 * s.beta), std::exp(s.alpha + 4 * s.beta)};
}

void BM_SpectrumFromScratch(benchmark::State& state) {
    const auto modes = Truth();
    const auto wl = Wavelengths(100);
    std::vector<double> a(wl.size()), b(wl.size());
    for (auto _ : state) {
        const auto [lo0, hi0] = Range(modes[0]);
        const auto [lo1, hi1] = Range(modes[1]);
        const mie::ReducedScatteringKernel k0(*modes[0].index, Water(), wl, lo0, hi0, 201);
        const mie::ReducedScatteringKernel k1(*modes[1].index, Water(), wl, lo1, hi1, 201);
        k0.MusPrime(modes[0].volume_fraction, modes[0].mean_um, modes[0].std_um, a.data());
        k1.MusPrime(modes[1].volume_fraction, modes[1].mean_um, modes[1].std_um, b.data());
        benchmark::DoNotOptimize(a[0] + b[0]);
    }
}

void BM_SpectrumFromKernel(benchmark::State& state) {
    const auto modes = Truth();
    const auto wl = Wavelengths(100);
    const auto [lo0, hi0] = Range(modes[0]);
    const auto [lo1, hi1] = Range(modes[1]);
    const mie::ReducedScatteringKernel k0(*modes[0].index, Water(), wl, lo0, hi0, 201);
    const mie::ReducedScatteringKernel k1(*modes[1].index, Water(), wl, lo1, hi1, 201);
    std::vector<double> a(wl.size()), b(wl.size());
    for (auto _ : state) {
        k0.MusPrime(modes[0].volume_fraction, modes[0].mean_um, modes[0].std_um, a.data());
        k1.MusPrime(modes[1].volume_fraction, modes[1].mean_um, modes[1].std_um, b.data());
        benchmark::DoNotOptimize(a[0] + b[0]);
    }
}

void BM_BulkAdaptive(benchmark::State& state) {
    const auto modes = Truth();
    const auto wl = Wavelengths(100);
    mie::BulkResult r;
    for (auto _ : state) {
        r = mie::ComputeBulkProperties(modes, Water(), wl);
        benchmark::DoNotOptimize(r.spectrum[0].mus_prime_per_cm);
    }
    state.counters["radii_casein"] = r.radius_points[0];
    state.counters["radii_fat"] = r.radius_points[1];
}

mie::MeasuredSpectrum Synthetic(double noise, std::uint64_t seed, int points) {
    const auto wl = Wavelengths(points);
    const auto bulk = mie::ComputeBulkProperties(Truth(), Water(), wl);
    mie::MeasuredSpectrum s;
    s.wavelength_nm = wl;
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    for (const auto& b : bulk.spectrum) {
        s.mus_prime_per_cm.push_back(b.mus_prime_per_cm * (1.0 + noise * n(rng)));
        s.sigma_per_cm.push_back(std::max(noise, 1e-3) * b.mus_prime_per_cm);
    }
    return s;
}

void BM_Fit(benchmark::State& state) {
    const mie::MeasuredSpectrum s = Synthetic(0.01, 7, 49);
    mie::FitOptions opt;
    opt.method = state.range(0) == 0 ? mie::FitMethod::kCeres : mie::FitMethod::kNelderMead;
    opt.starts = static_cast<int>(state.range(1));
    const auto guess = mie::FindPreset("reduced-fat-milk").modes;
    mie::FitResult r;
    for (auto _ : state) {
        r = mie::FitSpectrum(s, guess, Water(), opt);
        benchmark::DoNotOptimize(r.cost);
    }
    state.counters["kernel_ms"] = 1e3 * r.kernel_seconds;
    state.counters["minima"] = static_cast<double>(r.minima.size());
    state.counters["rms_rel"] = r.rms_relative;
    state.SetLabel(state.range(0) == 0 ? "ceres" : "nelder-mead");
}

double RecoveryError(const mie::FitResult& r, const std::vector<mie::LognormalMode>& truth,
                     bool with_v) {
    double e2 = 0.0;
    for (std::size_t k = 0; k < truth.size(); ++k) {
        if (with_v) e2 += std::pow(std::log(r.modes[k].v / truth[k].volume_fraction), 2);
        e2 += std::pow(std::log(r.modes[k].mean_um / truth[k].mean_um), 2) +
              std::pow(std::log(r.modes[k].std_um / truth[k].std_um), 2);
    }
    return std::sqrt(e2 / ((with_v ? 3.0 : 2.0) * static_cast<double>(truth.size())));
}

void BM_Stability(benchmark::State& state) {
    const bool ceres = state.range(0) == 0;
    const double noise = static_cast<double>(state.range(1)) * 1e-3;
    const bool recipe = state.range(2) != 0;
    const auto truth = Truth();
    const mie::MeasuredSpectrum s = Synthetic(noise, 21, 31);
    std::vector<double> errors;
    for (auto _ : state) {
        errors.clear();
        std::mt19937_64 rng(99);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        for (int g = 0; g < 100; ++g) {
            // Random guesses within a factor e of the truth in v, µ and σ/µ
            // (v exact under the recipe).
            auto guess = truth;
            for (auto& m : guess) {
                const double cv = m.std_um / m.mean_um * std::exp(u(rng));
                const double dv = std::exp(u(rng));
                if (!recipe) m.volume_fraction *= dv;
                m.mean_um *= std::exp(u(rng));
                m.std_um = m.mean_um * std::clamp(cv, recipe ? 0.31 : 0.11, 1.9);
            }
            mie::FitOptions opt;
            opt.method = ceres ? mie::FitMethod::kCeres : mie::FitMethod::kNelderMead;
            opt.starts = ceres ? 8 : 1;
            opt.seed = static_cast<std::uint64_t>(g + 1);
            opt.fix_volume_fractions = recipe;
            if (recipe) opt.min_cv = 0.3;
            errors.push_back(
                RecoveryError(mie::FitSpectrum(s, guess, Water(), opt), truth, !recipe));
        }
    }
    std::sort(errors.begin(), errors.end());
    state.counters["noise"] = noise;
    state.counters["median_error"] = errors[errors.size() / 2];
    state.counters["p90_error"] = errors[errors.size() * 9 / 10];
    state.counters["recovered_10pct"] = static_cast<double>(
        std::count_if(errors.begin(), errors.end(), [](double e) { return e < std::log(1.1); }));
    state.SetLabel(std::string(ceres ? "ceres 8 starts" : "nelder-mead 1 start") +
                   (recipe ? ", known v, cv >= 0.3" : ", all free"));
}

}  // namespace

BENCHMARK(BM_SphereEfficiencies)
    ->Arg(1)
    ->Arg(10)
    ->Arg(100)
    ->Arg(1000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SpectrumFromScratch)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SpectrumFromKernel)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BulkAdaptive)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Fit)->Args({0, 1})->Args({0, 8})->Args({0, 32})->Args({1, 1})->Unit(
    benchmark::kMillisecond);
BENCHMARK(BM_Stability)
    ->ArgsProduct({{0, 1}, {0, 10, 50}, {0, 1}})
    ->Iterations(1)
    ->Repetitions(1)
    ->Unit(benchmark::kSecond);

BENCHMARK_MAIN();
