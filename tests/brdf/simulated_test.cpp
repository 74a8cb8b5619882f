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

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "brdf_test_util.h"
#include "microscatter/brdf/ridged.h"
#include "microscatter/brdf/sinusoid.h"
#include "microscatter/brdf/slice.h"
#include "microscatter/bsdf/simulate.h"
#include "microscatter/microgeom/procedural.h"

namespace microscatter::brdf {
namespace {

namespace bs = microscatter::bsdf;
namespace mg = microscatter::microgeom;
namespace bt = microscatter::brdf::test_util;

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

// ---------------------------------------------------------------------------
// The sinusoid model of C4 App. B (libs/brdf/sinusoid.cpp) against bsdfgen GS
// on microgeom's sinusoid mesh (one period, periodic, smooth shading normals).
// Like with like: smooth facets (α = 0, D exact from the profile), ρd = 0,
// dielectric n = 1.5, first interaction only (GS: a path that meets the
// surface again is not counted, which is the masking G models). The model's
// bins are estimated by its own sampler (exact normals of the profile), with
// 4× the mesh's paths; the tolerances use both slices' standard errors. The
// sampler's weights Eval/Pdf cancel D, so these tests check the sampled
// normals, G, Fresnel and the Jacobian; sinusoid_test.cpp checks D against the
// height field's gradients and Eval against the sampler.

constexpr std::uint64_t kMeshPaths = 1u << 20, kModelSamples = 1u << 22;

struct SinusoidPair {
    SliceData model, mesh;
    double energy_sigma_model = 0.0, energy_sigma_mesh = 0.0;
    double noise_l1 = 0.0;  // √(2/π) Σ √(σa² + σb²) / Σ|b|: the L1 noise alone gives
};

SinusoidPair ComputeSinusoid(double amplitude, double lu, double lv, double theta_i_deg,
                             double phi_i_deg) {
    mg::SinusoidParams g;
    g.amplitude_um = amplitude;
    g.wavelength_u_um = lu;
    g.wavelength_v_um = lv;
    g.size = {lu, lv};
    // λ/128: at the default λ/32 the interpolated shading normals round the
    // slope density's edges enough to show at 2^20 paths (χ² 4-10× its dof).
    g.resolution_um = std::min(lu, lv) / 128.0;
    bs::SimulationOptions o;
    o.mode = bs::Mode::kGS;
    o.incident = {bs::IncidentDirection{theta_i_deg, phi_i_deg, false}};
    o.grid = bs::OutgoingGrid{kRes, kRes};
    o.samples = kMeshPaths;
    o.seed = 5;
    const bs::BsdfTable table =
        bs::Simulate(mg::GenerateSinusoid(g), bs::Material::Parse("dielectric:1.5"), o);
    const bs::Slice& s = table.slices.at(0);

    SinusoidParams p;
    p.amplitude_um = amplitude;
    p.wavelength_u_um = lu;
    p.wavelength_v_um = lv;
    p.eta = 1.5;
    p.rho_d = 0.0;
    SliceSpec spec;
    spec.theta_i_deg = theta_i_deg;
    spec.phi_i_deg = phi_i_deg;
    const SliceGrid grid{kRes, kRes};
    SinusoidPair out;
    std::vector<double> model_sigma;
    out.model = {grid, SampleSlice(SinusoidBrdf(p), spec, grid, kModelSamples, 13, &model_sigma),
                 model_sigma, "model"};
    out.mesh.grid = grid;
    out.mesh.source = "mesh";
    double sum_b = 0.0, sum_sigma = 0.0, var_model = 0.0;
    for (std::size_t k = 0; k < grid.bin_count(); ++k) {
        out.mesh.values.push_back(s.Value(k));
        out.mesh.standard_error.push_back(s.standard_error[k]);
        sum_b += std::abs(s.Value(k));
        sum_sigma += std::hypot(model_sigma[k], double(s.standard_error[k]));
        var_model += model_sigma[k] * model_sigma[k];
    }
    out.noise_l1 = std::sqrt(2.0 / kPi) * sum_sigma / sum_b;
    out.energy_sigma_mesh = s.energy_standard_error.reflected_direct;
    // The bins' errors are nearly independent (one sample lands in one bin).
    out.energy_sigma_model = std::sqrt(var_model) * grid.projected_solid_angle();
    return out;
}

// True when no ray from direction (x, y, z) meets the surface
// A sin(ku x) sin(kv y) twice: the slope of any vertical cross-section along
// the azimuth (cos φ, sin φ) is at most A (ku |cos φ| + kv |sin φ|), so a ray
// steeper than that clears every crest.
bool Unmasked(double x, double y, double amplitude, double lu, double lv) {
    const double r = std::hypot(x, y);
    if (r >= 1.0) return false;
    const double z = std::sqrt(1.0 - r * r);
    // tan θ (A ku |cos φ| + A kv |sin φ|) < 1, written without dividing by r.
    return amplitude * 2.0 * kPi * (std::abs(x) / lu + std::abs(y) / lv) < z;
}

// Bins whose four corners are unmasked (the condition is convex in (x, y)
// within the disk, so the whole bin is).
std::vector<bool> UnmaskedBins(const SliceGrid& grid, double amplitude, double lu, double lv) {
    std::vector<bool> out(grid.bin_count());
    for (int j = 0; j < grid.height; ++j) {
        for (int i = 0; i < grid.width; ++i) {
            const double x0 = -1.0 + 2.0 * i / grid.width, x1 = -1.0 + 2.0 * (i + 1) / grid.width;
            const double y0 = 1.0 - 2.0 * (j + 1) / grid.height, y1 = 1.0 - 2.0 * j / grid.height;
            out[static_cast<std::size_t>(j) * grid.width + i] =
                Unmasked(x0, y0, amplitude, lu, lv) && Unmasked(x1, y0, amplitude, lu, lv) &&
                Unmasked(x0, y1, amplitude, lu, lv) && Unmasked(x1, y1, amplitude, lu, lv);
        }
    }
    return out;
}

// χ² of model against mesh over the selected bins, each term
// (a − b)² / (σa² + σb²) from both slices' standard errors. A bin where the
// mesh expects fewer than kMinCount paths (estimated from the model's relative
// error and the ratio of sample counts) has no usable error of its own (often
// 0 paths, σ = 0): such bins are pooled into one term, as the χ² harness pools
// sparse cells. Also the selected bins' fluxes Σ f·4/(WH) and the standard
// error of their difference.
struct BinStatistics {
    double chi2 = 0.0;
    int dof = 0;
    double p_value = 0.0;
    double flux_a = 0.0, flux_b = 0.0;
    double flux_sigma = 0.0;
};

BinStatistics Statistics(const SinusoidPair& p, const std::vector<bool>& select) {
    constexpr double kMinCount = 20.0;
    BinStatistics s;
    const double omega = p.model.grid.projected_solid_angle();
    double var = 0.0, pooled_a = 0.0, pooled_b = 0.0, pooled_var = 0.0;
    for (std::size_t k = 0; k < select.size(); ++k) {
        if (!select[k]) continue;
        const double a = p.model.values[k], b = p.mesh.values[k];
        const double sa = p.model.standard_error[k], sb = p.mesh.standard_error[k];
        const double v = sa * sa + sb * sb;
        s.flux_a += a * omega;
        s.flux_b += b * omega;
        var += v * omega * omega;
        const double mesh_count =
            sa > 0.0 ? (a / sa) * (a / sa) * double(kMeshPaths) / double(kModelSamples) : 0.0;
        if (mesh_count >= kMinCount && sb > 0.0) {
            s.chi2 += (a - b) * (a - b) / v;
            ++s.dof;
        } else {
            pooled_a += a;
            pooled_b += b;
            pooled_var += v;
        }
    }
    if (pooled_var > 0.0) {
        s.chi2 += (pooled_a - pooled_b) * (pooled_a - pooled_b) / pooled_var;
        ++s.dof;
    }
    s.flux_sigma = std::sqrt(var);
    s.p_value = bt::ChiSquarePValue(s.chi2, s.dof);
    return s;
}

std::vector<bool> Not(std::vector<bool> v) {
    v.flip();
    return v;
}

struct SinusoidCase {
    double amplitude, lu, lv, theta_i, phi_i;
};

// Where nothing is masked or shadowed (the incident direction and the bins of
// UnmaskedBins) App. B's G is 1 and the mesh meets no second surface, so the
// model is exact there: its D and Fresnel against the mesh, bin by bin. A
// gentle isotropic sinusoid (A = 2 µm, λ = 50 µm) and the smiley's pattern of
// C4 Fig. 13 (A = 9 µm, λu = 150, λv = 50 µm), lit along u and along v.
TEST(SinusoidAgainstMesh, AgreesBinByBinWhereNothingIsMasked) {
    const std::vector<SinusoidCase> cases = {
        {2, 50, 50, 30, 0}, {2, 50, 50, 60, 45}, {9, 150, 50, 0, 0}, {9, 150, 50, 30, 90}};
    const double level = bt::SidakLevel(0.01, static_cast<int>(cases.size()));
    for (const SinusoidCase& c : cases) {
        const double ti = c.theta_i * kPi / 180.0, pi = c.phi_i * kPi / 180.0;
        ASSERT_TRUE(Unmasked(std::sin(ti) * std::cos(pi), std::sin(ti) * std::sin(pi), c.amplitude,
                             c.lu, c.lv));
        const SinusoidPair p = ComputeSinusoid(c.amplitude, c.lu, c.lv, c.theta_i, c.phi_i);
        const auto unmasked = UnmaskedBins(p.model.grid, c.amplitude, c.lu, c.lv);
        const BinStatistics u = Statistics(p, unmasked);
        std::printf(
            "sinusoid A=%g lu=%g lv=%g theta_i=%g phi_i=%g: unmasked bins chi2 %.1f / %d "
            "(p %.3g), flux model %.5f mesh %.5f +- %.5f\n",
            c.amplitude, c.lu, c.lv, c.theta_i, c.phi_i, u.chi2, u.dof, u.p_value, u.flux_a,
            u.flux_b, u.flux_sigma);
        EXPECT_GE(u.p_value, level) << "chi2 " << u.chi2 << " dof " << u.dof;
        EXPECT_NEAR(u.flux_a, u.flux_b, 4.0 * u.flux_sigma);
        EXPECT_GT(u.flux_b, 0.01);  // the check saw the lobe
        EXPECT_GT(u.dof, 30);
    }
}

// Where the model departs: App. B's G1 is the visible fraction of a whole
// period, back-facing flanks included, while the facets that send light to a
// grazing ωo face it and are visible more often than that. On the smiley's
// pattern lit at 30° along u, the model's flux into the masked bins is about
// two thirds of the mesh's (docs/tools/brdf.md); the unmasked bins still agree.
TEST(SinusoidAgainstMesh, AppendixBMaskingIsTooStrongForTheSmileysPattern) {
    const SinusoidPair p = ComputeSinusoid(9, 150, 50, 30, 0);
    const auto unmasked = UnmaskedBins(p.model.grid, 9, 150, 50);
    const BinStatistics u = Statistics(p, unmasked), m = Statistics(p, Not(unmasked));
    std::printf(
        "sinusoid A=9 lu=150 lv=50 theta_i=30 phi_i=0: masked bins flux model %.5f "
        "mesh %.5f +- %.5f; unmasked %.5f %.5f +- %.5f\n",
        m.flux_a, m.flux_b, m.flux_sigma, u.flux_a, u.flux_b, u.flux_sigma);
    EXPECT_NEAR(u.flux_a, u.flux_b, 4.0 * u.flux_sigma);
    EXPECT_LT(m.flux_a, m.flux_b - 20.0 * m.flux_sigma);
    EXPECT_GT(m.flux_a / m.flux_b, 0.5);
    EXPECT_LT(m.flux_a / m.flux_b, 0.8);
}

}  // namespace
}  // namespace microscatter::brdf
