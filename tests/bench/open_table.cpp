// Opening a large BSDF table as a renderer does (TabulatedBsdf::Open): the
// time to open it, to evaluate at random directions (slices read on demand
// into the cache), the slices read and the peak memory.
//   bench_open_table TABLE [CACHE_MIB] [EVALS]
#include <fmt/format.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <random>

#include "microscatter/bsdf/tabulated.h"

namespace bs = microscatter::bsdf;

int main(int argc, char** argv) {
    if (argc < 2) {
        fmt::print(stderr, "usage: bench_open_table TABLE [CACHE_MIB] [EVALS]\n");
        return 2;
    }
    const std::size_t cache_mib = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 256;
    const int evals = argc > 3 ? std::atoi(argv[3]) : 100000;
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    const bs::TabulatedBsdf bsdf = bs::TabulatedBsdf::Open(argv[1], cache_mib << 20);
    const auto t1 = Clock::now();
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    auto hemisphere = [&](bool upper) {
        const double z = u(rng), phi = 2.0 * M_PI * u(rng), r = std::sqrt(1.0 - z * z);
        return bs::Direction{r * std::cos(phi), r * std::sin(phi), upper ? z : -z};
    };
    const double first = bsdf.Eval(hemisphere(true), hemisphere(true), 550.0);
    const auto t2 = Clock::now();
    double sum = first;
    for (int k = 0; k < evals; ++k) {
        sum += bsdf.Eval(hemisphere(true), hemisphere(u(rng) < 0.5), 400.0 + 350.0 * u(rng));
    }
    const auto t3 = Clock::now();
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    auto s = [](Clock::time_point a, Clock::time_point b) {
        return std::chrono::duration<double>(b - a).count();
    };
    fmt::print(
        "open {:.3f} s; first Eval {:.3f} s; {} Evals at random wi, wo, lambda {:.2f} s ({:.1f} us "
        "each); {} slices read; cache {} MiB; peak memory {:.0f} MiB (checksum {:.6g})\n",
        s(t0, t1), s(t1, t2), evals, s(t2, t3), 1e6 * s(t2, t3) / evals, bsdf.slices_loaded(),
        cache_mib, double(usage.ru_maxrss) / 1024.0, sum);
    return 0;
}
