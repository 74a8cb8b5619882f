// The geometric-optics limit of the wave-optics first bounce: where the
// features are large and smooth (λ much smaller than them) and nothing is
// masked or shadowed, WS must approach GS bin by bin, and the test checks at
// which rate, with a tolerance made of GS's Monte Carlo error and a stated
// deterministic allowance.
//
// Surface. A periodic tile of side L = 10 µm holding one convex elliptic
// paraboloid, z = −(sx·x'² + sy·y'²)/L about the tile's centre: slopes ±sx,
// ±sy at the tile border, where neighbouring domes meet in a crease. The
// gradient map is one to one, so every direction gets at most one stationary
// point (no interference fringes between features to resolve) and the GO image
// is a curved rectangle; slopes ≤ 0.35 against light at 26.6° and outgoing
// elevations ≥ 30°: nothing is shadowed or masked (GS says so: not_traced = 0).
//
// Why these numbers. Each crease is a slope discontinuity, so the edges of the
// GO image diffract like a Fresnel knife edge, of width w = √(λ/R) in direction
// cosines (R = L/(2s) ≈ 20 µm the curvature radius). Where an image edge runs
// along a bin edge, the energy that crosses it is ∝ w: λ^½ (measured on a
// 9×9 grid with an image edge on a bin edge: 0.13, 0.089, 0.053 at λ/L =
// 0.05, 0.025, 0.0125). So the slopes and the angle of incidence put the image
// edges at the centres of the bins of a 5×5 grid (Δ = 0.4): u from −0.80 to
// 0.00, v from −0.40 to 0.40 (0.35..0.45 along the bowed v edges), D = Δ/2
// from the nearest bin edge. There the energy that leaves a bin is the knife
// edge's shadow tail beyond D, I ≈ 1/(2π²t²) at t = D/w, which integrates to
// p·w²/(2π²D) = p·λ/(2π² R D) per edge (p the GO energy per unit direction
// cosine across the edge, 0.9/0.8): first order in λ. Counted twice (out of
// one bin, into the next) over the four edges it predicts a relative L1
// distance of 1.25 λ/L.
//
// Convergence study (mirror R = 0.9, 24 cells a side; GS 4 M paths, whose
// noise adds E|ε| = 1.1e-3 to L1):
//     λ/L                 0.2     0.1     0.05     0.025    0.0125   0.00625
//     L1, spacing λ/L     0.328   0.188   0.0634   0.0325   0.0158   0.0073
//     L1, spacing λ/(2L)          0.178   0.0426   0.0291   0.0132
//     L1, spacing λ/(4L)          0.177   0.0429   0.0291
// (spacing: of the directions sampled per bin; λ/L is the Nyquist spacing of
// a tile's |I|², the test's choice, four times cheaper than λ/(2L); the last
// column at 32 cells.) Below λ/L = 0.1 (above it w > D, not yet asymptotic)
// L1/(λ/L) stays at 1.27..1.30 (1.17 last) at spacing λ/L and 0.85..1.16
// converged: first order, the coefficient the knife-edge estimate gives. A
// conductor gives the same within 3 %. GS on this mesh (shading normals) is
// within 5e-4 of the smooth paraboloid's GO (from its exact gradient map), so
// the distance is WS's.
//
// Allowance: 1.6 λ/L for λ/L ≤ 0.05, 25 % above what the test's sampling
// measured, which covers the mesh (16 and 32 cells a side move it by ±6 %). A
// flipped sign in the amplitude costs 1/R − 1 = 11 % of the energy, a cosine
// dropped from the scale 11 % (cos θi) or up to 50 % (cos θo) per bin, the
// surface element dA taken as dA′ 6 %: each outside it at λ/L = 0.025. What
// vanishes at a stationary point (r_p's sign alone, the amplitude away from
// the specular direction) and visibility under masking are beyond this limit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "microscatter/bsdf/simulate.h"
#include "microscatter/bsdf/wave.h"
#include "microscatter/microgeom/mesh.h"
#include "test_meshes.h"

namespace bs = microscatter::bsdf;
namespace mg = microscatter::microgeom;

namespace {

constexpr double kTileUm = 10.0;
constexpr double kSlopeX = 0.241, kSlopeY = 0.251;
constexpr double kThetaDeg = 26.6;
constexpr int kCells = 24;  // facets of L/24: below the Fresnel zone √(λR) ≥ 2.2 µm
constexpr int kGrid = 5;

// The dome tile, periodic, normals up. Vertices on the tile border carry the
// crease exactly; facets of L/24 keep the triangles' deviation from the
// paraboloid at 2 nm (0.1 rad of phase at λ = 250 nm).
mg::Mesh DomeTile() {
    mg::Mesh mesh = microscatter::test::Heightfield(
        [](double x, double y) {
            const double dx = x - 0.5 * kTileUm, dy = y - 0.5 * kTileUm;
            return -(kSlopeX * dx * dx + kSlopeY * dy * dy) / kTileUm;
        },
        kTileUm, kTileUm, kCells, kCells, true);
    mesh.source = "test dome tile";
    return mesh;
}

bs::SimulationOptions Options(bs::Mode mode) {
    bs::SimulationOptions o;
    o.mode = mode;
    o.incident = {bs::IncidentDirection{kThetaDeg, 0.0}};
    o.grid = bs::OutgoingGrid{kGrid, kGrid};
    o.boundary = bs::Boundary::kPeriodic;
    // Shading normals for GS, so that it sees the smooth paraboloid the wave
    // sees (the facets are finer than its Fresnel zone): neighbouring facets
    // differ by 1.2°, the border crease by 27°, which must stay sharp.
    o.crease_deg = 10.0;
    return o;
}

// GS once per material: the geometric result does not depend on λ.
bs::BsdfTable Geometric(const mg::Mesh& mesh, const bs::Material& material) {
    bs::SimulationOptions o = Options(bs::Mode::kGS);
    o.wavelengths_nm = {500.0};
    o.samples = 1'000'000;
    return bs::Simulate(mesh, material, o);
}

// WS by the facet integral, the whole tile coherent (no window: a Gaussian
// window on a periodic tile makes each order a peak of width λ/(2√2πσ) that
// needs seven times the directions). |I|² of a tile of side L has no
// structure finer than λ/L in direction cosines: sampled at that spacing a
// bin is integrated up to an O(λ) error at its edges (the study), where the
// automatic choice (at most 8 a side: 8 at 500 nm, a quarter of this spacing
// at 125 nm) aliases it.
bs::BsdfTable Wave(const mg::Mesh& mesh, const bs::Material& material, double lambda_nm) {
    bs::SimulationOptions o = Options(bs::Mode::kWS);
    o.wavelengths_nm = {lambda_nm};
    o.wave.coherence_sigma_um = 0.0;
    o.wave.integrator = bs::WaveIntegrator::kFacet;
    const double bin = 2.0 / kGrid;
    o.wave.direction_subsamples = int(std::ceil(bin * kTileUm / (lambda_nm * 1e-3)));
    return bs::Simulate(mesh, material, o);
}

struct Distance {
    double l1 = 0.0;     // Σ|E_ws − E_gs| / Σ E_gs over the bins' energies
    double noise = 0.0;  // 3 Σ se_gs / Σ E_gs: bounds what GS's noise adds to l1
};

Distance Compare(const bs::BsdfTable& ws, const bs::BsdfTable& gs) {
    const bs::Slice& w = ws.slices.at(0);
    const bs::Slice& g = gs.slices.at(0);
    const double omega = gs.grid.projected_solid_angle();
    double diff = 0.0, total = 0.0, se = 0.0;
    for (std::size_t b = 0; b < gs.grid.bin_count(); ++b) {
        diff += std::abs(w.Value(b) - g.Value(b)) * omega;
        total += g.Value(b) * omega;
        se += double(g.standard_error[b]) * omega;
    }
    return {diff / total, 3.0 * se / total};
}

double Allowance(double lambda_nm) { return 1.6 * lambda_nm * 1e-3 / kTileUm; }

// GS sees no second hit (nothing masked), and all its energy lies in the 3×3
// bins the image was placed on (u in [−1, 0.2], |v| < 0.6).
void ExpectImageAsDesigned(const bs::BsdfTable& gs) {
    const bs::Slice& g = gs.slices.at(0);
    EXPECT_LT(g.energy.not_traced, 1e-4);
    double inside = 0.0;
    for (std::size_t b = 0; b < gs.grid.bins_per_hemisphere(); ++b) {
        const bs::Direction d = gs.grid.Centre(b);
        if (d.x < 0.2 && std::abs(d.y) < 0.6) inside += g.Value(b);
    }
    EXPECT_NEAR(inside * gs.grid.projected_solid_angle(), g.energy.reflected_direct, 1e-6);
}

}  // namespace

TEST(WaveLimit, MirrorDomesConvergeToGeometricOpticsAtFirstOrder) {
    const mg::Mesh mesh = DomeTile();
    const bs::Material mirror = bs::Material::Mirror(0.9);
    const bs::BsdfTable gs = Geometric(mesh, mirror);
    ExpectImageAsDesigned(gs);
    std::vector<Distance> d;
    for (double lambda : {1000.0, 500.0, 250.0}) {
        d.push_back(Compare(Wave(mesh, mirror, lambda), gs));
        RecordProperty("l1_" + std::to_string(int(lambda)) + "nm", std::to_string(d.back().l1));
        RecordProperty("noise_" + std::to_string(int(lambda)) + "nm",
                       std::to_string(d.back().noise));
        if (lambda <= 500.0) {
            EXPECT_LT(d.back().l1, Allowance(lambda) + d.back().noise) << lambda << " nm";
        }
    }
    // First order: a quarter of λ/L, a quarter of the distance (measured 5.8,
    // 6.1 with converged sampling; the λ^½ of an image edge on a bin edge
    // would give 2). The noise bound (0.008) is a quarter of the smallest distance.
    EXPECT_GT(d[0].l1, d[1].l1 + d[1].noise);
    EXPECT_GT(d[1].l1, d[2].l1 + d[2].noise);
    EXPECT_GT(d[0].l1, 3.0 * (d[2].l1 + d[2].noise));
}

// A conductor of low reflectance (n = 2.9 + 3.0i, iron-like: R = 0.52, r_s
// and r_p of unequal magnitude and phase, both varying over the dome's
// 12°..41° of local incidence), so that the complex Fresnel path is the one
// compared and an error in the amplitude's Dirichlet/Neumann split costs 1/R
// of the energy. The phase of r varying with the angle shifts the wave's
// image by O(λ) as well; the distance stays within the mirror's allowance
// (measured 0.064 and 0.032).
TEST(WaveLimit, ConductorDomesConvergeToGeometricOptics) {
    const mg::Mesh mesh = DomeTile();
    const bs::Material metal = bs::Material::Parse("conductor:2.9+3.0i");
    const bs::BsdfTable gs = Geometric(mesh, metal);
    ExpectImageAsDesigned(gs);
    for (double lambda : {500.0, 250.0}) {
        const Distance d = Compare(Wave(mesh, metal, lambda), gs);
        RecordProperty("l1_" + std::to_string(int(lambda)) + "nm", std::to_string(d.l1));
        RecordProperty("noise_" + std::to_string(int(lambda)) + "nm", std::to_string(d.noise));
        EXPECT_LT(d.l1, Allowance(lambda) + d.noise) << lambda << " nm";
    }
}
