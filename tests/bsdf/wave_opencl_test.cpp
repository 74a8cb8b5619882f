// The wave-optics facet integral's OpenCL kernel (kernels/wave.cl) against
// the host's evaluator (wave.cpp): the same formulas (kernels/phase.h) on the
// same rows, so the slices agree to rounding (the host shares corner phases
// between facets and sums in another order; relative 1e-9 of the slice's
// peak allows for phases of 10^3 rad). Cases: an open rough patch under the
// window (its linearisation, the masked and coherent rows), a periodic
// grating (the reciprocal-lattice sum), and a dielectric lit from inside
// (transmission, total internal reflection). The per-order evaluator's
// kernel (order_sums) likewise on a grating and on glass lit from inside.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "microscatter/bsdf/simulate.h"
#include "test_meshes.h"

namespace bs = microscatter::bsdf;
namespace mg = microscatter::microgeom;

namespace {

constexpr double kPi = 3.14159265358979323846;

bool HaveOpenClDevice() {
    const std::vector<std::string> lines = bs::ListOpenClDevices();
    return !lines.empty() && lines.front().rfind("0:", 0) == 0;
}

bs::SimulationOptions Options(double theta, double sigma, bool from_below = false) {
    bs::SimulationOptions o;
    o.mode = bs::Mode::kWS;
    o.incident = {bs::IncidentDirection{theta, 0.0, from_below}};
    o.grid = bs::OutgoingGrid{24, 24};
    o.wavelengths_nm = {450.0, 600.0};
    o.wave.coherence_sigma_um = sigma;
    o.wave.integrator = bs::WaveIntegrator::kFacet;
    o.crease_deg = 0.0;
    o.threads = 2;
    return o;
}

void ExpectSameSlices(const mg::Mesh& mesh, const bs::Material& material, bs::SimulationOptions o) {
    o.backend = bs::BackendKind::kEmbree;
    const bs::BsdfTable host = bs::Simulate(mesh, material, o);
    o.backend = bs::BackendKind::kOpenCl;
    const bs::BsdfTable device = bs::Simulate(mesh, material, o);
    EXPECT_NE(device.metadata.notes.find(o.wave.integrator == bs::WaveIntegrator::kOrders
                                             ? "directions per bin, on OpenCL"
                                             : "phasor sums on OpenCL"),
              std::string::npos)
        << device.metadata.notes;
    ASSERT_EQ(host.slices.size(), device.slices.size());
    for (std::size_t i = 0; i < host.slices.size(); ++i) {
        const bs::Slice& a = host.slices[i];
        const bs::Slice& b = device.slices[i];
        double peak = 0.0;
        for (float v : a.direct) peak = std::max(peak, double(v));
        ASSERT_GT(peak, 0.0);
        for (std::size_t k = 0; k < a.direct.size(); ++k) {
            // float storage: 1e-7 of the value, 1e-9 of the peak for the rest.
            const double tol = 1e-9 * peak + 2e-7 * std::abs(double(a.direct[k]));
            ASSERT_NEAR(a.direct[k], b.direct[k], tol) << "slice " << i << " bin " << k;
            ASSERT_NEAR(a.coherent[k], b.coherent[k], tol) << "slice " << i << " bin " << k;
        }
        EXPECT_NEAR(a.energy.reflected_direct, b.energy.reflected_direct, 1e-9);
        EXPECT_NEAR(a.energy.transmitted_direct, b.energy.transmitted_direct, 1e-9);
        EXPECT_NEAR(a.wave.masked_wave, b.wave.masked_wave, 1e-9);
        EXPECT_NEAR(a.wave.coherent_reflected, b.wave.coherent_reflected, 1e-9);
        EXPECT_EQ(a.wave.masked_geometric, b.wave.masked_geometric);  // host-side in both
    }
}

}  // namespace

TEST(WaveOpenCl, RoughOpenPatchUnderTheWindowMatchesTheHost) {
    if (!HaveOpenClDevice()) GTEST_SKIP() << bs::ListOpenClDevices().front();
    // Steep enough that some facets mask others at 50°.
    const mg::Mesh patch = microscatter::test::Heightfield(
        [](double x, double y) {
            return 0.4 * std::sin(2 * kPi * x / 3.1) * std::cos(2 * kPi * y / 2.3) +
                   0.1 * std::sin(2 * kPi * (x + y) / 1.3);
        },
        8.0, 8.0, 16, 16);
    bs::SimulationOptions o = Options(50.0, 2.0);
    o.boundary = bs::Boundary::kOpen;
    ExpectSameSlices(patch, bs::Material::Parse("conductor:gold"), o);
}

TEST(WaveOpenCl, PeriodicGratingLatticeSumMatchesTheHost) {
    if (!HaveOpenClDevice()) GTEST_SKIP() << bs::ListOpenClDevices().front();
    const mg::Mesh grating = microscatter::test::Heightfield(
        [](double x, double) { return 0.15 * std::sin(2 * kPi * x / 2.0); }, 2.0, 0.5, 24, 1, true);
    bs::SimulationOptions o = Options(20.0, 3.0);
    o.boundary = bs::Boundary::kPeriodic;
    ExpectSameSlices(grating, bs::Material::Mirror(1.0), o);
}

TEST(WaveOpenCl, DielectricLitFromInsideMatchesTheHost) {
    if (!HaveOpenClDevice()) GTEST_SKIP() << bs::ListOpenClDevices().front();
    const mg::Mesh bumps = microscatter::test::Heightfield(
        [](double x, double y) {
            return 0.2 * std::sin(2 * kPi * x / 4.0) * std::sin(2 * kPi * y / 4.0);
        },
        4.0, 4.0, 12, 12, true);
    bs::SimulationOptions o = Options(35.0, 0.0, true);
    o.boundary = bs::Boundary::kPeriodic;
    ExpectSameSlices(bumps, bs::Material::Parse("dielectric:1.5"), o);
}

TEST(WaveOpenCl, PerOrderSumsMatchTheHost) {
    if (!HaveOpenClDevice()) GTEST_SKIP() << bs::ListOpenClDevices().front();
    const mg::Mesh grating = microscatter::test::Heightfield(
        [](double x, double) { return 0.3 * std::sin(2 * kPi * x / 2.0); }, 2.0, 0.5, 24, 1, true);
    bs::SimulationOptions o = Options(40.0, 3.0);
    o.boundary = bs::Boundary::kPeriodic;
    o.wave.integrator = bs::WaveIntegrator::kOrders;
    ExpectSameSlices(grating, bs::Material::Mirror(1.0), o);
    const mg::Mesh bumps = microscatter::test::Heightfield(
        [](double x, double y) {
            return 0.2 * std::sin(2 * kPi * x / 4.0) * std::sin(2 * kPi * y / 4.0);
        },
        4.0, 4.0, 12, 12, true);
    o = Options(35.0, 2.0, true);
    o.boundary = bs::Boundary::kPeriodic;
    o.wave.integrator = bs::WaveIntegrator::kOrders;
    ExpectSameSlices(bumps, bs::Material::Parse("dielectric:1.5"), o);
}
