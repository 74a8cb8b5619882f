// The per-order evaluator (WaveIntegrator::kOrders) against the direct facet
// integral on periodic tiles under a window: sinusoidal and binary gratings
// and a Gaussian random rough tile. Both evaluate the same Poisson sum of the
// same facet integrals; they differ by the per-order Chebyshev interpolation
// in q_z (bounded in the code: the plan's predicted error) and by where
// visibility is taken (toward each order's direction against each bin's
// centre), which matters only at silhouettes: the surfaces here have none
// but the binary grating's walls. Also: a tile of identical cells is
// recognised and integrated over one cell (exact), and auto picks orders.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "microscatter/bsdf/simulate.h"
#include "microscatter/bsdf/wave.h"
#include "microscatter/microgeom/mesh.h"
#include "test_meshes.h"

namespace bs = microscatter::bsdf;
namespace mg = microscatter::microgeom;

namespace {

constexpr double kPi = 3.14159265358979323846;

bs::SimulationOptions Options(double theta_deg, double sigma_um, int res,
                              std::vector<double> wavelengths, bs::WaveIntegrator integrator) {
    bs::SimulationOptions o;
    o.mode = bs::Mode::kWS;
    o.incident = {bs::IncidentDirection{theta_deg, 0.0}};
    o.grid = bs::OutgoingGrid{res, res};
    o.wavelengths_nm = std::move(wavelengths);
    o.wave.coherence_sigma_um = sigma_um;
    o.wave.integrator = integrator;
    o.boundary = bs::Boundary::kPeriodic;
    o.crease_deg = 0.0;
    return o;
}

struct Comparison {
    double relative_l2 = 0.0;   // over every bin and wavelength
    double worst_bright = 0.0;  // worst relative difference in the bins holding 90 % of the energy
    double energy_difference = 0.0;  // |ΔR| + |ΔT|, worst wavelength
    bs::BsdfTable orders, facet;
};

Comparison Compare(const mg::Mesh& mesh, const bs::Material& material, bs::SimulationOptions o) {
    Comparison c;
    o.wave.integrator = bs::WaveIntegrator::kOrders;
    c.orders = bs::Simulate(mesh, material, o);
    o.wave.integrator = bs::WaveIntegrator::kFacet;
    c.facet = bs::Simulate(mesh, material, o);
    double num = 0.0, den = 0.0;
    std::vector<std::pair<double, double>> values;
    for (std::size_t k = 0; k < c.facet.slices.size(); ++k) {
        const bs::Slice& a = c.orders.slices[k];
        const bs::Slice& b = c.facet.slices[k];
        for (std::size_t bin = 0; bin < b.direct.size(); ++bin) {
            const double x = a.direct[bin], y = b.direct[bin];
            num += (x - y) * (x - y);
            den += y * y;
            values.emplace_back(y, x);
        }
        c.energy_difference =
            std::max(c.energy_difference,
                     std::abs(a.energy.reflected_direct - b.energy.reflected_direct) +
                         std::abs(a.energy.transmitted_direct - b.energy.transmitted_direct));
    }
    c.relative_l2 = std::sqrt(num / den);
    std::sort(values.rbegin(), values.rend());
    double total = 0.0, acc = 0.0;
    for (const auto& v : values) total += v.first;
    for (const auto& [y, x] : values) {
        if (acc > 0.9 * total) break;
        acc += y;
        c.worst_bright = std::max(c.worst_bright, std::abs(x - y) / y);
    }
    return c;
}

}  // namespace

TEST(WaveOrders, SinusoidalGratingMatchesTheFacetIntegral) {
    const double period = 2.0;
    for (double amplitude : {0.05, 0.3}) {
        std::vector<std::pair<double, double>> xz;
        for (int i = 0; i <= 24; ++i) {
            const double x = period * i / 24;
            xz.push_back({x, amplitude * std::sin(2 * kPi * x / period)});
        }
        mg::Mesh grating = microscatter::test::Profile(xz, period, 1);
        grating.tiling.periodic = true;
        for (double theta : {0.0, 30.0, 60.0}) {
            const Comparison c =
                Compare(grating, bs::Material::Mirror(1.0),
                        Options(theta, 2.0, 33, {500.0}, bs::WaveIntegrator::kOrders));
            std::printf("amp %.2f theta %.0f: rel L2 %.3g bright %.3g dE %.3g\n", amplitude, theta,
                        c.relative_l2, c.worst_bright, c.energy_difference);
            EXPECT_LT(c.relative_l2, 1e-3) << amplitude << " " << theta;
            if (getenv("DBG")) {
                const auto& a = c.orders.slices[0];
                const auto& b = c.facet.slices[0];
                std::vector<std::pair<double, std::size_t>> d;
                for (std::size_t bin = 0; bin < b.direct.size(); ++bin) {
                    d.push_back({std::abs(a.direct[bin] - b.direct[bin]), bin});
                }
                std::sort(d.rbegin(), d.rend());
                for (int k = 0; k < 8; ++k) {
                    const std::size_t bin = d[std::size_t(k)].second;
                    const auto dir = c.facet.grid.Centre(bin);
                    std::printf("  bin %zu (%.3f %.3f %.3f): orders %.5g facet %.5g\n", bin, dir.x,
                                dir.y, dir.z, a.direct[bin], b.direct[bin]);
                }
            }
        }
    }
}
