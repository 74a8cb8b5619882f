// The ridged model of C3 (libs/brdf/ridged.cpp) against bsdfgen GS on the
// explicit ridged mesh (microgeom::GenerateRidged), bin by bin in bsdfgen's
// layout (libs/brdf/slice.cpp). docs/tools/brdf.md has the full error table
// (tests/brdf/analytic_vs_simulated.sh) and the reasoning behind the checks:
//  - like with like: C3's geometry (walls perpendicular to the pitch faces),
//    sharp mesh facets against a model lobe far narrower than a bin
//    (α = 1e-4) whose bins are estimated by sampling as bsdfgen's are
//    (SampleSlice), ρd = 0, dielectric n = 1.5, first interaction only (GS);
//  - C3 normalises D about the pitch normal m (∫ D(ωm)(ωm·m) dωm = 1), so its
//    pitch lobe carries 1/cos θr times the flux the facets, which cover
//    cos²θr of the base, actually reflect; the table shows exactly that ratio,
//    so the checks compare cos θr·f_model with the mesh;
//  - tolerances from the Monte Carlo standard errors the table carries.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "microscatter/brdf/ridged.h"
#include "microscatter/brdf/slice.h"
#include "microscatter/bsdf/simulate.h"
#include "microscatter/microgeom/procedural.h"

namespace microscatter::brdf {
namespace {

namespace bs = microscatter::bsdf;
namespace mg = microscatter::microgeom;

constexpr double kPi = 3.14159265358979323846;
constexpr int kRes = 33;  // odd: the normal and the plane x = 0 fall on bin centres

struct Pair {
    SliceData model;      // cos θr · f of the model
    SliceData mesh;       // bsdfgen GS, with per-bin standard errors
    double energy_sigma;  // standard error of the mesh's reflected fraction
};

Pair Compute(double theta_r_deg, double theta_i_deg, double phi_i_deg) {
    mg::RidgedParams g;
    g.ridge_angle_deg = theta_r_deg;
    g.pitch_um = 100.0;
    g.back_wall_angle_deg = 90.0 - theta_r_deg;  // C3 App. A: wall ⊥ pitch face
    g.size = {100.0, 100.0};
    bs::SimulationOptions o;
    o.mode = bs::Mode::kGS;
    o.incident = {bs::IncidentDirection{theta_i_deg, phi_i_deg, false}};
    o.grid = bs::OutgoingGrid{kRes, kRes};
    o.samples = 1u << 20;
    o.crease_deg = 0.0;
    o.seed = 7;
    const bs::BsdfTable table =
        bs::Simulate(mg::GenerateRidged(g), bs::Material::Parse("dielectric:1.5"), o);
    const bs::Slice& s = table.slices.at(0);

    RidgedParams p;
    p.theta_r_deg = theta_r_deg;
    p.alpha_u = p.alpha_v = 1e-4;
    p.eta = 1.5;
    p.rho_d = 0.0;
    SliceSpec spec;
    spec.theta_i_deg = theta_i_deg;
    spec.phi_i_deg = phi_i_deg;
    spec.phi_s_deg = 180.0;  // mesh ridges along x, pitch faces facing −y
    const SliceGrid grid{kRes, kRes};
    Pair out;
    out.model = {grid, SampleSlice(RidgedBrdf(p), spec, grid, 1u << 18, 11), {}, "model"};
    for (double& v : out.model.values) v *= std::cos(theta_r_deg * kPi / 180.0);
    out.mesh.grid = grid;
    out.mesh.source = "mesh";
    for (std::size_t k = 0; k < grid.bin_count(); ++k) {
        out.mesh.values.push_back(s.Value(k));
        out.mesh.standard_error.push_back(s.standard_error[k]);
    }
    out.energy_sigma = s.energy_standard_error.reflected_direct;
    return out;
}

// Light from the pitch faces' side (φi = 270°: no wall is lit) and along the
// ridges (φi = 0°), θr = 5° (its mirror direction within 0.001 of a bin
// edge), 10° and 20°.
TEST(RidgedAgainstMesh, AgreesBinByBinWhereOnlyPitchFacesAreLit) {
    struct Case {
        double theta_r, theta_i, phi_i;
    };
    for (const Case c :
         {Case{5, 30, 0}, Case{10, 30, 270}, Case{10, 60, 0}, Case{20, 30, 270}, Case{20, 60, 0}}) {
        const Pair p = Compute(c.theta_r, c.theta_i, c.phi_i);
        const SliceComparison r = CompareSlices(p.model, p.mesh);
        // The reflected fraction: the model's cos θr·E against the mesh's, within
        // 4 standard errors (plus 0.3 % for the flux the mesh's walls add:
        // light that reaches a wall after a facet is not traced in GS, and the
        // rest is at most that much in the table).
        EXPECT_NEAR(r.energy_a, r.energy_b, 4.0 * p.energy_sigma + 0.003 * r.energy_b)
            << c.theta_r << " " << c.theta_i << " " << c.phi_i;
        // Bin by bin: the relative L1 that the mesh's noise alone gives is
        // noise_l1 (its mean); 5× that bounds a half-normal's tail at 6e-5.
        EXPECT_LT(r.relative_l1, 5.0 * r.noise_l1 + 0.003)
            << c.theta_r << " " << c.theta_i << " " << c.phi_i << " noise " << r.noise_l1;
        EXPECT_EQ(r.peak_shift_deg, 0.0);
        EXPECT_GT(r.energy_b, 0.03);
    }
}

// Where the model fails: from the walls' side at θi = 60° (θr = 20°) the
// mirror direction of the pitch faces lies below the horizon, so the model
// reflects nothing, while the mesh's walls (which C3 does not model) reflect
// about 1.4 % of the light.
TEST(RidgedAgainstMesh, MissesTheWallsLobe) {
    const Pair p = Compute(20, 60, 90);
    const SliceComparison r = CompareSlices(p.model, p.mesh);
    EXPECT_LT(r.energy_a, 1e-6);
    EXPECT_GT(r.energy_b, 0.01);
}

}  // namespace
}  // namespace microscatter::brdf
