// Speed and accuracy of the wave-optics first bounce (libs/bsdf/wave.cpp).
//
// * BM_GratingErrorVsTime: a sinusoidal mirror grating (period 2 µm,
//   amplitude 50 nm, as a periodic tile of 24 chords; λ = 500 nm, θi = 20°,
//   window σ = 2 µm, 25×25 bins) against the model's own order efficiencies
//   by quadrature over one period (tests/bsdf/wave_test.cpp): the L1 error
//   over the orders, for the facet integral at 1-4 directions per bin axis
//   and for the thesis' Monte Carlo estimator at growing samples per bin.
// * BM_RoughErrorVsTime: a Gaussian random rough mirror (8 µm periodic tile,
//   Sq 40 nm, correlation 1 µm; θi = 30°, σ = 4 µm, 33×33 bins): the relative
//   L2 error over the bins against the facet integral at 4 directions a bin
//   axis, for both integrators.
// * BM_HemispheresErrorVsTime: the demo's HEMISPHERES glass tile (20 µm,
//   83 808 triangles, 4x4 identical cells; WS, θi = 30°, 555 nm, sunlight
//   window, 64×64 bins): the relative L2 error against the facet integral
//   at its automatic 6×6 directions a bin.
// Integrator 0 is the facet integral on the host's threads, 1 Monte Carlo,
// 2 the facet integral with its phasor sums in the OpenCL kernel
// (kernels/wave.cl; PoCL on the CPU here, where it shows the kernel's cost
// against the host's shared corner phases, a GPU elsewhere), 3 the
// per-order evaluator on the host (`level`: directions a bin axis, or 0 for
// its automatic choice), 4 the per-order evaluator with its sums in the
// OpenCL kernel.
// * BM_WmSlice: one WM slice of the demo's HEMISPHERES glass patch at 8
//   wavelengths, 128×128 bins and the thesis' 5 M samples (target: at most
//   60 s here), with the integrator --mode WM picks (integrator 5: auto,
//   the per-order evaluator) and, as the baseline, Monte Carlo (1), which
//   auto picked before the per-order evaluator existed: fast, but noise.
// (The same slice's first bounce against the direct facet integral:
// wave_full_benchmark.cpp.)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <map>
#include <memory>

#include "../bsdf/test_meshes.h"
#include "microscatter/bsdf/simulate.h"
#include "microscatter/microgeom/procedural.h"
#include "wave_bench_util.h"

namespace bs = microscatter::bsdf;
namespace mg = microscatter::microgeom;
using cd = std::complex<double>;

namespace {

using namespace microscatter::bench;

constexpr double kPi = 3.14159265358979323846;

// A periodic heightfield tile z = h(x, y) on [0, lx] × [0, ly].
mg::Mesh Tile(const std::function<double(double, double)>& h, double lx, double ly, int nx,
              int ny) {
    return microscatter::test::Heightfield(h, lx, ly, nx, ny, true);
}

constexpr double kPeriod = 2.0, kAmplitude = 0.05, kLambda = 0.5, kTheta = 20.0;
constexpr int kChords = 24;

double GratingHeight(double x) { return kAmplitude * std::sin(2 * kPi * x / kPeriod); }

// The model's order efficiency of the chord profile (wave.h's amplitudes, s
// and p, at the local normal), by quadrature over one period.
double OrderEfficiency(int m) {
    const double si = std::sin(kTheta * kPi / 180), ci = std::cos(kTheta * kPi / 180);
    const double xm = -si + m * kLambda / kPeriod, cm = std::sqrt(1 - xm * xm);
    const double k = 2 * kPi / kLambda;
    cd cs = 0.0, cp = 0.0;
    const int per = 400, steps = kChords * per;
    for (int q = 0; q < steps; ++q) {
        const double x = kPeriod * (q + 0.5) / steps;
        const int seg = q / per;
        const double xa = kPeriod * seg / kChords, xb = kPeriod * (seg + 1) / kChords;
        const double dh = (GratingHeight(xb) - GratingHeight(xa)) / (xb - xa);
        const double h = GratingHeight(xa) + dh * (x - xa);
        const double norm = std::sqrt(1 + dh * dh);
        const double cos_i = (-dh * si + ci) / norm, mo = (-dh * xm + cm) / norm;
        // Mirror R = 1: r_s = −1, r_p = +1.
        const cd as = cos_i, ap = -mo;
        const cd e = std::polar(1.0, -k * ((si + xm) * x + (ci + cm) * h)) * norm / double(steps);
        cs += as * e;
        cp += ap * e;
    }
    return 0.5 * (std::norm(cs) + std::norm(cp)) / (ci * cm);
}

bs::SimulationOptions WaveOptions(double theta, double sigma, int res, int integrator,
                                  double level) {
    bs::SimulationOptions o;
    o.mode = bs::Mode::kWS;
    o.incident = {bs::IncidentDirection{theta, 0.0}};
    o.grid = bs::OutgoingGrid{res, res};
    o.wavelengths_nm = {kLambda * 1000};
    o.wave.coherence_sigma_um = sigma;
    o.boundary = bs::Boundary::kPeriodic;
    o.crease_deg = 0.0;
    o.threads = 2;
    if (integrator == 0 || integrator == 2 || integrator == 3 || integrator == 4) {
        o.wave.integrator =
            integrator >= 3 ? bs::WaveIntegrator::kOrders : bs::WaveIntegrator::kFacet;
        o.wave.direction_subsamples = int(level);
        // 2, 4: the sums in the OpenCL kernel (PoCL on this machine's CPU).
        o.backend = integrator == 2 || integrator == 4 ? bs::BackendKind::kOpenCl
                                                       : bs::BackendKind::kEmbree;
    } else {
        o.wave.integrator = bs::WaveIntegrator::kMonteCarlo;
        o.samples = std::uint64_t(level * res * res * kPi / 4);  // `level` samples per bin
    }
    return o;
}

// Integrators 2 and 4 need an OpenCL device.
bool Skip(benchmark::State& state) {
    if (state.range(0) != 2 && state.range(0) != 4) return false;
    const std::vector<std::string> lines = bs::ListOpenClDevices();
    if (!lines.empty() && lines.front().rfind("0:", 0) == 0) return false;
    state.SkipWithError(("no OpenCL device: " + lines.front()).c_str());
    return true;
}

void BM_GratingErrorVsTime(benchmark::State& state) {
    if (Skip(state)) return;
    static const mg::Mesh grating = [] {
        return Tile([](double x, double) { return GratingHeight(x); }, kPeriod, kPeriod, kChords,
                    1);
    }();
    static const std::vector<double> reference = [] {
        std::vector<double> r;
        for (int m = -4; m <= 4; ++m) r.push_back(OrderEfficiency(m));
        return r;
    }();
    const int integrator = int(state.range(0));
    const double level = double(state.range(1));
    const bs::SimulationOptions o = WaveOptions(kTheta, 2.0, 25, integrator, level);
    bs::BsdfTable t;
    for (auto _ : state) t = bs::Simulate(grating, bs::Material::Mirror(1.0), o);
    const bs::Slice& s = t.slices.at(0);
    std::vector<double> e(9, 0.0);
    const double x0 = -std::sin(kTheta * kPi / 180), spacing = kLambda / kPeriod;
    for (std::size_t b = 0; b < t.grid.bins_per_hemisphere(); ++b) {
        const bs::Direction d = t.grid.Centre(b);
        const long m = std::lround((d.x - x0) / spacing);
        if (std::abs(m) <= 4) e[std::size_t(m + 4)] += s.Value(b) * t.grid.projected_solid_angle();
    }
    double l1 = 0.0;
    for (std::size_t m = 0; m < e.size(); ++m) {
        const double xm = x0 + (double(m) - 4) * spacing;
        if (std::abs(xm) < 0.9) l1 += std::abs(e[m] - reference[m]);
    }
    state.counters["l1_error"] = l1;
    state.counters["seconds"] = s.seconds;
    state.counters["samples"] = double(s.samples);
}

// The Gaussian random rough mirror: 8 µm, Sq 40 nm, correlation 1 µm, 400
// cosines, 64 × 64 quads (8192 triangles).
mg::Mesh RoughTile() { return microscatter::test::RoughTile(8.0, 0.04, 1.0, 400, 7, 64); }

void BM_RoughErrorVsTime(benchmark::State& state) {
    if (Skip(state)) return;
    static const mg::Mesh rough = RoughTile();
    static const bs::BsdfTable reference =
        bs::Simulate(rough, bs::Material::Mirror(1.0), WaveOptions(30.0, 4.0, 33, 0, 4));
    const int integrator = int(state.range(0));
    const double level = double(state.range(1));
    const bs::SimulationOptions o = WaveOptions(30.0, 4.0, 33, integrator, level);
    bs::BsdfTable t;
    for (auto _ : state) t = bs::Simulate(rough, bs::Material::Mirror(1.0), o);
    const bs::Slice& s = t.slices.at(0);
    const bs::Slice& r = reference.slices.at(0);
    double num = 0.0, den = 0.0;
    for (std::size_t b = 0; b < r.direct.size(); ++b) {
        num += (s.Value(b) - r.Value(b)) * (s.Value(b) - r.Value(b));
        den += r.Value(b) * r.Value(b);
    }
    state.counters["relative_l2_error"] = std::sqrt(num / den);
    state.counters["seconds"] = s.seconds;
    state.counters["samples"] = double(s.samples);
}

void BM_HemispheresErrorVsTime(benchmark::State& state) {
    if (Skip(state)) return;
    const bs::Material glass = bs::Material::Parse("dielectric:1.5");
    static const bs::BsdfTable reference = [&] {
        bs::SimulationOptions o = HemispheresOptions(64, {555.0});
        o.wave.integrator = bs::WaveIntegrator::kFacet;
        return bs::Simulate(Hemispheres(), glass, o);
    }();
    const int integrator = int(state.range(0));
    const double level = double(state.range(1));
    bs::SimulationOptions o = HemispheresOptions(64, {555.0});
    const bs::SimulationOptions base = WaveOptions(30.0, 2.0, 64, integrator, level);
    o.wave.integrator = base.wave.integrator;
    o.wave.direction_subsamples = base.wave.direction_subsamples;
    o.backend = base.backend;
    o.samples = base.samples;
    bs::BsdfTable t;
    for (auto _ : state) t = bs::Simulate(Hemispheres(), glass, o);
    state.counters["relative_l2_error"] = Errors(t, reference).relative_l2;
    state.counters["seconds"] = t.slices.at(0).seconds;
    state.counters["samples"] = double(t.slices.at(0).samples);
}

void BM_WmSlice(benchmark::State& state) {
    bs::SimulationOptions o = HemispheresOptions(128, {405, 455, 505, 555, 605, 655, 705, 755});
    o.mode = bs::Mode::kWM;
    o.samples = 5'000'000;
    o.wave.integrator =
        state.range(0) == 1 ? bs::WaveIntegrator::kMonteCarlo : bs::WaveIntegrator::kAuto;
    bs::BsdfTable t;
    for (auto _ : state) t = bs::Simulate(Hemispheres(), bs::Material::Parse("dielectric:1.5"), o);
    state.counters["triangles"] = double(Hemispheres().triangle_count());
    state.counters["wave_monte_carlo"] =
        t.metadata.notes.find("integrator mc") != std::string::npos ? 1.0 : 0.0;
    double noise = 0.0;
    for (const bs::Slice& s : t.slices) {
        noise = std::max(noise, s.energy.reflected_direct + s.energy.transmitted_direct);
    }
    // The first bounce's flux (1 for a lossless interface; Monte Carlo's
    // noise floor shows as far more).
    state.counters["first_bounce_flux"] = noise;
    state.counters["samples_per_s"] = benchmark::Counter(
        double(o.samples) * double(state.iterations()), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_GratingErrorVsTime)
    ->ArgsProduct({{0, 2}, {1, 2, 3, 4}})
    ->ArgsProduct({{1}, {30, 100, 300, 1000, 3000, 10000}})
    ->ArgNames({"integrator", "level"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_RoughErrorVsTime)
    ->ArgsProduct({{0, 2}, {1, 2, 3}})
    ->ArgsProduct({{1}, {30, 100, 300, 1000, 3000}})
    ->ArgNames({"integrator", "level"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_GratingErrorVsTime)
    ->ArgsProduct({{3, 4}, {1, 2, 3, 4}})
    ->ArgNames({"integrator", "level"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_RoughErrorVsTime)
    ->ArgsProduct({{3, 4}, {1, 2, 3, 4}})
    ->ArgNames({"integrator", "level"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_HemispheresErrorVsTime)
    ->ArgsProduct({{3}, {1, 2, 4, 6, 8}})
    ->ArgsProduct({{0}, {1, 2, 4}})
    ->ArgsProduct({{1}, {100, 1000, 10000}})
    ->ArgNames({"integrator", "level"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK(BM_WmSlice)
    ->ArgNames({"integrator"})
    ->Arg(5)
    ->Arg(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

BENCHMARK_MAIN();
