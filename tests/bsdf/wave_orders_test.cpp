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

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "microscatter/bsdf/simulate.h"
#include "microscatter/bsdf/wave.h"
#include "microscatter/core/error.h"
#include "microscatter/microgeom/mesh.h"
#include "microscatter/microgeom/procedural.h"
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

// One period of a sinusoidal profile (24 chords), `periods` times, as a
// periodic tile of one row along y.
mg::Mesh SinusoidTile(double period, double amplitude, int periods, double x0 = 0.0) {
    std::vector<std::pair<double, double>> xz;
    for (int i = 0; i <= 24 * periods; ++i) {
        const double x = x0 + period * i / 24;
        xz.push_back({x, amplitude * std::sin(2 * kPi * x / period)});
    }
    mg::Mesh grating = microscatter::test::Profile(xz, period, 1);
    grating.tiling.periodic = true;
    return grating;
}

// The predicted error bound (0.25 of the target) holds, far below it in
// practice (the Chebyshev bound is a worst case): a gentle grating (no
// masking) and a steep one (slopes to 43°: masking toward the grazing
// orders, so the per-bin visibility corrections count) at three angles.
// Breaking the interpolation (one node) or the corrections fails it.
TEST(WaveOrders, SinusoidalGratingMatchesTheFacetIntegral) {
    for (double amplitude : {0.05, 0.3}) {
        const mg::Mesh grating = SinusoidTile(2.0, amplitude, 1);
        for (double theta : {0.0, 30.0, 60.0}) {
            bs::SimulationOptions o = Options(theta, 2.0, 33, {500.0}, bs::WaveIntegrator::kOrders);
            o.wave.target_error = 1e-4;
            const Comparison c = Compare(grating, bs::Material::Mirror(1.0), o);
            EXPECT_LT(c.relative_l2, 0.25 * o.wave.target_error) << amplitude << " " << theta;
            EXPECT_LT(c.energy_difference, 1e-5) << amplitude << " " << theta;
        }
    }
}

// A binary grating of phase depth π (duty 1/2, vertical walls, one period a
// tile) on glass: reflection and transmission orders, the walls' shadows and
// masks at 30°.
TEST(WaveOrders, BinaryGratingOnGlassMatchesTheFacetIntegral) {
    const double period = 2.0, depth = 0.125;
    const std::vector<std::pair<double, double>> xz = {{0.0, 0.0},   {0.5, 0.0}, {0.5, depth},
                                                       {1.5, depth}, {1.5, 0.0}, {2.0, 0.0}};
    mg::Mesh grating = microscatter::test::Profile(xz, period, 1);
    grating.tiling.periodic = true;
    for (double theta : {0.0, 30.0}) {
        bs::SimulationOptions o = Options(theta, 2.0, 33, {500.0}, bs::WaveIntegrator::kOrders);
        o.wave.target_error = 1e-4;
        const Comparison c = Compare(grating, bs::Material::Parse("dielectric:1.5"), o);
        EXPECT_LT(c.relative_l2, 0.25 * o.wave.target_error) << theta;
        EXPECT_LT(c.energy_difference, 1e-5) << theta;
        // Both hemispheres carry light.
        EXPECT_GT(c.orders.slices[0].energy.transmitted_direct, 0.5);
    }
}

// A Gaussian random rough tile (4 µm, Sq 0.1 µm, correlation 0.5 µm: a
// two-dimensional spectrum of orders, slopes to ~0.5) at two wavelengths.
TEST(WaveOrders, RoughTileMatchesTheFacetIntegral) {
    mg::Mesh tile = microscatter::test::RoughTile(4.0, 0.1, 0.5, 64, 7, 24);
    tile.tiling.periodic = true;
    bs::SimulationOptions o = Options(30.0, 2.0, 24, {450.0, 650.0}, bs::WaveIntegrator::kOrders);
    o.wave.target_error = 1e-3;
    const Comparison c = Compare(tile, bs::Material::Parse("dielectric:1.5"), o);
    EXPECT_LT(c.relative_l2, 0.25 * o.wave.target_error);
    EXPECT_LT(c.worst_bright, 0.25 * o.wave.target_error);
    EXPECT_LT(c.energy_difference, 1e-4);
}

// A tile of two identical periods is integrated over one: the same slice as
// the one-period tile (placed so that the window's centre, the footprint's,
// is the same point of the surface), at a quarter of the facet evaluations;
// a copy that differs (one vertex moved) is not taken for one.
TEST(WaveOrders, TileOfIdenticalCellsIsIntegratedOverOne) {
    bs::SimulationOptions o = Options(20.0, 2.0, 33, {500.0}, bs::WaveIntegrator::kFacet);
    const mg::Mesh one = SinusoidTile(2.0, 0.1, 1);
    const mg::Mesh two = SinusoidTile(2.0, 0.1, 2, -1.0);
    const auto a = bs::Simulate(one, bs::Material::Mirror(1.0), o);
    const auto b = bs::Simulate(two, bs::Material::Mirror(1.0), o);
    EXPECT_NE(b.metadata.notes.find("2x1 identical cells"), std::string::npos) << b.metadata.notes;
    EXPECT_EQ(a.metadata.notes.find("identical cells"), std::string::npos);
    double num = 0.0, den = 0.0;
    for (std::size_t k = 0; k < a.slices[0].direct.size(); ++k) {
        const double x = b.slices[0].direct[k], y = a.slices[0].direct[k];
        num += (x - y) * (x - y);
        den += y * y;
    }
    EXPECT_LT(std::sqrt(num / den), 1e-6);
    EXPECT_EQ(b.slices[0].samples, a.slices[0].samples);  // evaluations: one cell's
    mg::Mesh broken = two;
    broken.positions[30].z += 0.01f;
    const auto c = bs::Simulate(broken, bs::Material::Mirror(1.0), o);
    EXPECT_EQ(c.metadata.notes.find("identical cells"), std::string::npos);
}

// auto on the demo's HEMISPHERES glass tile (4x4 cells) picks the per-order
// evaluator, and its reason names every integrator's prediction; with a
// budget nothing meets it refuses before working, saying what would help;
// an open patch, where only the facet integral and Monte Carlo apply, is
// refused rather than given Monte Carlo's noise.
TEST(WaveOrders, AutoPicksAnExactIntegratorOrRefuses) {
    const mg::Mesh mesh = mg::GenerateHemispheres(mg::HemispheresParams{});
    bs::SimulationOptions o =
        Options(30.0, bs::kSunCoherenceSigmaUm, 16, {555.0}, bs::WaveIntegrator::kAuto);
    const auto t = bs::Simulate(mesh, bs::Material::Parse("dielectric:1.5"), o);
    EXPECT_NE(t.metadata.notes.find("orders: the cheapest predicted"), std::string::npos)
        << t.metadata.notes;
    EXPECT_NE(t.metadata.notes.find("4x4 identical cells"), std::string::npos);
    EXPECT_NEAR(t.slices[0].energy.reflected_direct + t.slices[0].energy.transmitted_direct, 1.0,
                0.05);

    o.wave.time_budget_s = 1e-3;
    try {
        bs::Simulate(mesh, bs::Material::Parse("dielectric:1.5"), o);
        ADD_FAILURE() << "expected a refusal";
    } catch (const microscatter::InvalidArgument& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("no integrator is predicted"), std::string::npos) << what;
        EXPECT_NE(what.find("--res"), std::string::npos) << what;
    }

    // WM: refused before its path tracing (2e8 paths would take minutes).
    {
        bs::SimulationOptions wm = o;
        wm.mode = bs::Mode::kWM;
        wm.samples = 200'000'000;
        const auto start = std::chrono::steady_clock::now();
        EXPECT_THROW(bs::Simulate(mesh, bs::Material::Parse("dielectric:1.5"), wm),
                     microscatter::InvalidArgument);
        EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                  30.0);
    }

    // Open, 0.5 s: the facet integral is predicted slower, Monte Carlo noisy.
    o.boundary = bs::Boundary::kOpen;
    o.wave.time_budget_s = 0.5;
    o.samples = 100000;
    EXPECT_THROW(bs::Simulate(mesh, bs::Material::Parse("dielectric:1.5"), o),
                 microscatter::InvalidArgument);
}

// Visibility shared between neighbouring bins (WaveOptions::
// share_visibility) against a ray per bin and facet (the default), on
// HEMISPHERES glass (caps casting shadows and masking each other, 30°, 48²
// bins): the shared flags differ where a facet's visibility flips between
// neighbouring traced bins in a way the bin between them does not follow
// (silhouettes). Measured: relative L2 2.5e-3 of the slice with 3.2x fewer
// rays; held to 5e-3 and 1e-3 of the flux.
TEST(WaveOrders, SharedVisibilityMatchesARayPerBinAndFacet) {
    const mg::Mesh mesh = mg::GenerateHemispheres(mg::HemispheresParams{});
    bs::SimulationOptions o =
        Options(30.0, bs::kSunCoherenceSigmaUm, 48, {555.0}, bs::WaveIntegrator::kOrders);
    const auto exact = bs::Simulate(mesh, bs::Material::Parse("dielectric:1.5"), o);
    o.wave.share_visibility = true;
    const auto shared = bs::Simulate(mesh, bs::Material::Parse("dielectric:1.5"), o);
    const bs::Slice& a = shared.slices[0];
    const bs::Slice& b = exact.slices[0];
    double num = 0.0, den = 0.0;
    for (std::size_t k = 0; k < b.direct.size(); ++k) {
        num += (a.direct[k] - b.direct[k]) * (a.direct[k] - b.direct[k]);
        den += double(b.direct[k]) * b.direct[k];
    }
    EXPECT_GT(std::sqrt(num / den), 0.0);  // the sharing took effect
    EXPECT_LT(std::sqrt(num / den), 5e-3);
    EXPECT_NEAR(a.energy.reflected_direct, b.energy.reflected_direct, 1e-3);
    EXPECT_NEAR(a.energy.transmitted_direct, b.energy.transmitted_direct, 1e-3);
    EXPECT_LT(double(a.rays), 0.6 * double(b.rays));
}
