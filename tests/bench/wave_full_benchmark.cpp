// The wave-optics first bounce of the demo's HEMISPHERES glass slice at
// the thesis' size (20 µm tile, 128×128 bins, 8 wavelengths, θi = 30°,
// sunlight window, WS): the per-order evaluator against the direct facet
// integral over every bin and wavelength. Minutes (the facet integral, on
// one of the tile's 4×4 cells); run with one repetition:
//   scripts/bench.sh --repetitions 1 wave_full
#include <benchmark/benchmark.h>

#include "wave_bench_util.h"

namespace {

using namespace microscatter::bench;

void BM_WmSliceAccuracy(benchmark::State& state) {
    const bs::Material glass = bs::Material::Parse("dielectric:1.5");
    bs::SimulationOptions o = HemispheresOptions(128, {405, 455, 505, 555, 605, 655, 705, 755});
    o.wave.integrator = bs::WaveIntegrator::kFacet;
    const bs::BsdfTable reference = bs::Simulate(Hemispheres(), glass, o);
    o.wave.integrator = bs::WaveIntegrator::kOrders;
    bs::BsdfTable t;
    for (auto _ : state) t = bs::Simulate(Hemispheres(), glass, o);
    const SliceErrors e = Errors(t, reference);
    state.counters["relative_l2_error"] = e.relative_l2;
    state.counters["worst_bright_bin"] = e.worst_bright;
    state.counters["facet_seconds"] = reference.slices.at(0).seconds;
    state.counters["seconds"] = t.slices.at(0).seconds;
}

}  // namespace

BENCHMARK(BM_WmSliceAccuracy)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

BENCHMARK_MAIN();
