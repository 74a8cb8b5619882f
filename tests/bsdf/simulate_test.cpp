// Statistical and exact checks of the geometric-optics BSDF generator. Monte
// Carlo tolerances come from the estimator's variance: an energy fraction p
// estimated from N paths has σ = sqrt(p(1-p)/N) for a dielectric (paths of
// weight 0 or 1); mirrors and conductors weight paths deterministically, so
// their flat-surface results are exact.
#include "microscatter/bsdf/simulate.h"

#include <gtest/gtest.h>

#include <cmath>

#include "microscatter/core/error.h"
#include "microscatter/microgeom/procedural.h"
#include "microscatter/spectral/fresnel.h"

namespace bs = microscatter::bsdf;
namespace mg = microscatter::microgeom;

namespace {

constexpr double kPi = 3.14159265358979323846;

bs::SimulationOptions Options(std::vector<bs::IncidentDirection> incident, std::uint64_t samples,
                              int res = 64) {
    bs::SimulationOptions o;
    o.incident = std::move(incident);
    o.samples = samples;
    o.grid = bs::OutgoingGrid{res, res};
    return o;
}

mg::Mesh Flat() { return mg::GenerateFlat(mg::FlatParams{}); }

// A symmetric V-groove: both walls at `angle_deg`, grooves along x, pitch along y.
mg::Mesh VGroove(double angle_deg, double pitch_um = 10.0) {
    mg::RidgedParams p;
    p.ridge_angle_deg = angle_deg;
    p.back_wall_angle_deg = angle_deg;
    p.pitch_um = pitch_um;
    p.size = mg::PatchSize{4 * pitch_um, 4 * pitch_um};
    return mg::GenerateRidged(p);
}

bs::Direction Specular(const bs::Direction& wi) { return bs::Direction{-wi.x, -wi.y, wi.z}; }

double BinEnergy(const bs::BsdfTable& t, const bs::Slice& s, std::size_t bin) {
    return s.Value(bin) * t.grid.projected_solid_angle();
}

double Sigma(double p, std::uint64_t n) {
    return std::sqrt(std::max(p * (1 - p), 1e-12) / double(n));
}

}  // namespace

TEST(Simulate, FlatMirrorPutsEverythingInTheSpecularBin) {
    for (double theta : {0.0, 30.0, 60.0, 85.0}) {
        bs::IncidentDirection d{theta, 30.0};
        const auto t = bs::Simulate(Flat(), bs::Material::Mirror(0.7), Options({d}, 4096));
        const bs::Slice& s = t.slices.at(0);
        const std::size_t bin = t.grid.Bin(Specular(d.ToDirection()));
        EXPECT_NEAR(BinEnergy(t, s, bin), 0.7, 1e-6) << theta;
        EXPECT_NEAR(s.energy.reflected_direct, 0.7, 1e-7);  // R is a float
        EXPECT_NEAR(s.energy.absorbed, 0.3, 1e-6);
        EXPECT_EQ(s.energy.reflected_indirect, 0.0);
        EXPECT_EQ(s.energy.lost(), 0.0);
        EXPECT_NEAR(s.energy.total(), 1.0, 1e-9);
    }
}

TEST(Simulate, FlatDielectricFollowsFresnelAndSnell) {
    const double n = 1.5;
    const std::uint64_t samples = 1 << 18;
    for (bool below : {false, true}) {
        for (double theta : {0.0, 30.0, 50.0, 70.0}) {
            bs::IncidentDirection d{theta, 0.0, below};
            const auto t =
                bs::Simulate(Flat(), bs::Material::Parse("dielectric:1.5"), Options({d}, samples));
            const bs::Slice& s = t.slices.at(0);
            const double eta = below ? 1.0 / n : n;
            const double fr =
                microscatter::spectral::FresnelDielectric(std::cos(theta * kPi / 180), eta);
            const double sigma = Sigma(fr, s.samples);
            EXPECT_NEAR(s.energy.reflected(), fr, 3 * sigma + 1e-12) << theta << " below " << below;
            // R + T = 1, nothing lost on a periodic flat dielectric.
            EXPECT_NEAR(s.energy.dssf(), 1.0, 1e-12);
            EXPECT_EQ(s.energy.lost(), 0.0);
            // Everything in two bins: the specular one and Snell's.
            const bs::Direction wi = d.ToDirection();
            const std::size_t spec = t.grid.Bin(Specular(wi));
            EXPECT_NEAR(BinEnergy(t, s, spec), s.energy.reflected(), 1e-6);
            const double sin_t = std::sin(theta * kPi / 180) / eta;
            if (sin_t < 1.0) {
                const double cos_t = std::sqrt(1 - sin_t * sin_t);
                const bs::Direction wt{
                    -wi.x / std::sin(theta * kPi / 180 + 1e-300) * sin_t * (theta > 0 ? 1 : 0), 0.0,
                    below ? cos_t : -cos_t};
                const std::size_t refr = t.grid.Bin(wt);
                EXPECT_NEAR(BinEnergy(t, s, refr), s.energy.transmitted(), 1e-6) << theta;
            } else {
                EXPECT_EQ(s.energy.transmitted(), 0.0) << "total internal reflection";
            }
        }
    }
}

TEST(Simulate, EnergyIsConservedOnEveryGenerator) {
    // No flux may leak through a closed periodic sheet (missed) or be lost on
    // these shallow patches; reflected + transmitted is then 1 for a
    // non-absorbing dielectric, exactly as the paths are counted.
    for (mg::ProceduralKind kind : {mg::ProceduralKind::kFlat, mg::ProceduralKind::kRidged,
                                    mg::ProceduralKind::kSinusoid, mg::ProceduralKind::kHemispheres,
                                    mg::ProceduralKind::kOverhang, mg::ProceduralKind::kAxicon}) {
        const mg::Mesh mesh = mg::Generate(mg::DefaultProceduralParams(kind));
        auto o = Options({{0.0, 0.0}, {45.0, 20.0}, {30.0, 0.0, true}}, 1 << 16, 32);
        const auto t = bs::Simulate(mesh, bs::Material::Parse("dielectric:1.5"), o);
        for (const bs::Slice& s : t.slices) {
            EXPECT_EQ(s.energy.missed, 0.0) << mg::ToString(kind);
            EXPECT_LT(s.energy.lost_depth, 1e-3) << mg::ToString(kind);
            EXPECT_NEAR(s.energy.total(), 1.0, 1e-9);
            EXPECT_GT(s.energy.dssf(), 0.999) << mg::ToString(kind);
        }
    }
}

TEST(Simulate, NinetyDegreeVGrooveRetroreflectsAfterExactlyTwoBounces) {
    bs::SimulationOptions o = Options({{0.0, 0.0}}, 1 << 16, 65);
    o.max_depth = 2;  // a path needing a third interaction would be lost
    const auto t = bs::Simulate(VGroove(45.0), bs::Material::Mirror(0.7), o);
    const bs::Slice& s = t.slices.at(0);
    // Paths that hit within the hit offset (2e-5 of the patch) of the groove's
    // bottom edge restart behind the other wall: a band of about 4·eps/pitch
    // = 3e-4 of the footprint may take one or three interactions instead.
    const double corner = 3e-4;
    EXPECT_NEAR(s.energy.reflected_indirect, 0.49, 0.49 * corner);
    EXPECT_LT(s.energy.reflected_direct, corner);
    EXPECT_LT(s.energy.lost_depth, corner);
    EXPECT_NEAR(s.energy.absorbed, 0.51, corner);
    const std::size_t retro = t.grid.Bin(bs::Direction{0, 0, 1});
    EXPECT_NEAR(BinEnergy(t, s, retro), 0.49, 0.49 * corner);
    // With one interaction allowed, every path is lost to the depth limit
    // (carrying the 0.7 its first reflection left).
    o.max_depth = 1;
    const auto one = bs::Simulate(VGroove(45.0), bs::Material::Mirror(0.7), o);
    EXPECT_NEAR(one.slices[0].energy.lost_depth, 0.7, 0.7 * corner);
    EXPECT_LT(one.slices[0].energy.reflected(), corner);
}

TEST(Simulate, VGrooveMirrorIsReciprocal) {
    // Specular paths map incident to outgoing directions preserving solid
    // angle, so reciprocity f(a→k) = f(k→a) reads E(a→k)·cos θa = E(k→a)·cos θk
    // for the energy fractions E carried between the two directions.
    // A 60° groove (walls at 30°), light in the plane of the profile (φ = 90°).
    const mg::Mesh mesh = VGroove(30.0);
    const std::uint64_t samples = 1 << 20;
    const double theta_a = 20.0;
    const auto ta = bs::Simulate(mesh, bs::Material::Parse("dielectric:1.5"),
                                 Options({{theta_a, 90.0}}, samples, 90));
    const bs::Slice& sa = ta.slices.at(0);
    // Exit directions: sequences of reflections off the two wall normals.
    const double w = 30.0 * kPi / 180;
    const bs::Direction n1{0, -std::sin(w), std::cos(w)}, n2{0, std::sin(w), std::cos(w)};
    auto reflect = [](bs::Direction d, const bs::Direction& n) {
        const double c = d.x * n.x + d.y * n.y + d.z * n.z;
        return bs::Direction{d.x - 2 * c * n.x, d.y - 2 * c * n.y, d.z - 2 * c * n.z};
    };
    const bs::Direction wa = bs::IncidentDirection{theta_a, 90.0}.ToDirection();
    std::vector<bs::Direction> exits;
    for (int first = 0; first < 2; ++first) {
        bs::Direction d{-wa.x, -wa.y, -wa.z};
        for (int k = 0; k < 3; ++k) {
            d = reflect(d, ((first + k) % 2 == 0) ? n1 : n2);
            if (d.z > 0) exits.push_back(d);
        }
    }
    int checked = 0;
    for (const bs::Direction& wk : exits) {
        const std::size_t bin_k = ta.grid.Bin(wk);
        const double e_ak = BinEnergy(ta, sa, bin_k);
        if (e_ak < 0.01) continue;  // a sequence that does not occur here
        const double theta_k = std::acos(wk.z) * 180 / kPi;
        const double phi_k = std::atan2(wk.y, wk.x) * 180 / kPi;
        const auto tk = bs::Simulate(mesh, bs::Material::Parse("dielectric:1.5"),
                                     Options({{theta_k, phi_k}}, samples, 90));
        const bs::Slice& sk = tk.slices.at(0);
        const double e_ka = BinEnergy(tk, sk, tk.grid.Bin(wa));
        const double lhs = e_ak * std::cos(theta_a * kPi / 180);
        const double rhs = e_ka * wk.z;
        const double sigma = std::hypot(Sigma(e_ak, sa.samples) * std::cos(theta_a * kPi / 180),
                                        Sigma(e_ka, sk.samples) * wk.z);
        EXPECT_NEAR(lhs, rhs, 4 * sigma) << "exit theta " << theta_k << " phi " << phi_k;
        ++checked;
    }
    EXPECT_GE(checked, 2);
}

TEST(Simulate, SameSeedSameResultWhateverTheThreads) {
    const mg::Mesh mesh =
        mg::Generate(mg::DefaultProceduralParams(mg::ProceduralKind::kHemispheres));
    auto o = Options({{30.0, 10.0}}, 1 << 16, 32);
    o.threads = 1;
    const auto a = bs::Simulate(mesh, bs::Material::Parse("dielectric:1.5"), o);
    o.threads = 2;
    const auto b = bs::Simulate(mesh, bs::Material::Parse("dielectric:1.5"), o);
    o.seed = 2;
    const auto c = bs::Simulate(mesh, bs::Material::Parse("dielectric:1.5"), o);
    EXPECT_EQ(a.slices[0].direct, b.slices[0].direct);
    EXPECT_EQ(a.slices[0].indirect, b.slices[0].indirect);
    EXPECT_NE(a.slices[0].direct, c.slices[0].direct);
}

TEST(Simulate, SingleScatteringIsTheDirectTermOfMultiple) {
    const mg::Mesh mesh = mg::Generate(mg::DefaultProceduralParams(mg::ProceduralKind::kOverhang));
    auto o = Options({{40.0, 0.0}}, 1 << 16, 32);
    const auto gm = bs::Simulate(mesh, bs::Material::Parse("dielectric:1.5"), o);
    o.mode = bs::Mode::kGS;
    const auto gs = bs::Simulate(mesh, bs::Material::Parse("dielectric:1.5"), o);
    // Same random numbers up to the second interaction: identical direct terms.
    EXPECT_EQ(gm.slices[0].direct, gs.slices[0].direct);
    EXPECT_GT(gs.slices[0].energy.not_traced, 0.01);
    EXPECT_NEAR(gs.slices[0].energy.not_traced,
                gm.slices[0].energy.reflected_indirect + gm.slices[0].energy.transmitted_indirect +
                    gm.slices[0].energy.lost(),
                1e-12);
    for (float v : gs.slices[0].indirect) ASSERT_EQ(v, 0.0f);
}

TEST(Simulate, StandardErrorsMatchTheSpreadOfIndependentRuns) {
    // The per-bin standard error the generator reports must describe the
    // scatter between runs with different seeds (χ²-like check over bins).
    const mg::Mesh mesh =
        mg::Generate(mg::DefaultProceduralParams(mg::ProceduralKind::kHemispheres));
    auto o = Options({{30.0, 0.0}}, 1 << 14, 8);
    std::vector<bs::BsdfTable> runs;
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
        o.seed = seed;
        runs.push_back(bs::Simulate(mesh, bs::Material::Parse("dielectric:1.5"), o));
    }
    double chi2 = 0;
    int dof = 0;
    const auto& a = runs[0].slices[0];
    const auto& b = runs[1].slices[0];
    for (std::size_t bin = 0; bin < runs[0].grid.bin_count(); ++bin) {
        const double var = double(a.standard_error[bin]) * a.standard_error[bin] +
                           double(b.standard_error[bin]) * b.standard_error[bin];
        if (var <= 0 || a.Value(bin) < 1e-3) continue;
        chi2 += std::pow(a.Value(bin) - b.Value(bin), 2) / var;
        ++dof;
    }
    ASSERT_GT(dof, 20);
    // χ² of dof degrees of freedom: mean dof, σ = sqrt(2 dof); 5σ either way.
    EXPECT_NEAR(chi2, dof, 5 * std::sqrt(2.0 * dof));
}

TEST(Simulate, TargetErrorStopsEarly) {
    auto o = Options({{0.0, 0.0}}, 1 << 22, 16);
    o.target_error = 0.02;
    const auto t = bs::Simulate(VGroove(30.0), bs::Material::Parse("dielectric:1.5"), o);
    const bs::Slice& s = t.slices[0];
    EXPECT_LT(s.samples, std::uint64_t(1) << 22);
    EXPECT_LE(std::max(s.relative_error_dssf, s.relative_error_peak), 0.02);
}

TEST(Simulate, NormalisationScalesToUnitDssfAndKeepsRawValues) {
    const mg::Mesh mesh =
        mg::Generate(mg::DefaultProceduralParams(mg::ProceduralKind::kHemispheres));
    auto o = Options({{30.0, 0.0}}, 1 << 14, 16);
    o.normalisation = bs::Normalisation::kDssf;
    const auto t = bs::Simulate(mesh, bs::Material::Parse("conductor:gold"), o);
    ASSERT_EQ(t.wavelengths_nm.size(), 8u);
    for (const bs::Slice& s : t.slices) {
        EXPECT_NEAR(s.normalisation_factor * s.energy.dssf(), 1.0, 1e-12);
        EXPECT_LT(s.energy.dssf(), 0.99);  // gold absorbs
    }
    // Gold reflects red better than blue.
    EXPECT_GT(t.slices.back().energy.dssf(), t.slices.front().energy.dssf() + 0.2);
}

TEST(Simulate, RejectsBadInputBeforeWork) {
    const mg::Mesh flat = Flat();
    const auto dielectric = bs::Material::Parse("dielectric:1.5");
    EXPECT_THROW(bs::Simulate(flat, dielectric, Options({{90.0, 0.0}}, 100)),
                 microscatter::InvalidArgument);
    EXPECT_THROW(bs::Simulate(flat, dielectric, Options({{30.0, 0.0}}, 100, 0)),
                 microscatter::InvalidArgument);
    EXPECT_THROW(bs::Simulate(flat, dielectric, Options({{30.0, 0.0}}, 0)),
                 microscatter::InvalidArgument);
    EXPECT_THROW(bs::Material::Parse("dielectric:0"), microscatter::InvalidArgument);
    EXPECT_THROW(bs::Material::Parse("dielectric:-1.5"), microscatter::InvalidArgument);
    EXPECT_THROW(bs::Material::Parse("mirror:1.2"), microscatter::InvalidArgument);
    EXPECT_THROW(bs::Material::Parse("conductor:1.2-7i"), microscatter::InvalidArgument);
    // Periodic asked for on a patch that does not tile.
    mg::Mesh open = flat;
    open.tiling.periodic = false;
    auto o = Options({{30.0, 0.0}}, 100);
    o.boundary = bs::Boundary::kPeriodic;
    EXPECT_THROW(bs::Simulate(open, dielectric, o), microscatter::InvalidArgument);
    // Inconsistent orientation: no telling which side is the material.
    mg::FlatParams fine;
    fine.resolution_um = 2.0;
    mg::Mesh flipped = mg::GenerateFlat(fine);
    std::swap(flipped.triangles[3][0], flipped.triangles[3][1]);
    EXPECT_THROW(bs::Simulate(flipped, dielectric, Options({{30.0, 0.0}}, 100)),
                 microscatter::InvalidArgument);
    o.boundary.reset();
    o.mode = bs::Mode::kWM;
    o.wave.coherence_sigma_um = -1.0;
    EXPECT_THROW(bs::Simulate(flat, dielectric, o), microscatter::InvalidArgument);
}

TEST(Simulate, OpenBoundaryCountsPathsLeavingThroughTheSides) {
    // A 90° V-groove patch (4 pitches of 10 µm) without wrapping, at normal
    // incidence: every wall sends light horizontally across the groove to the
    // opposite wall. The border cuts a pitch face at mid-height on both
    // sides, so the upper halves of the first pitch face (2.5 µm wide) and of
    // the last back wall (2.5 µm) send theirs out through the sides: 5/40.
    mg::Mesh mesh = VGroove(45.0);
    auto o = Options({{0.0, 0.0}}, 1 << 14, 16);
    o.boundary = bs::Boundary::kOpen;
    const auto open = bs::Simulate(mesh, bs::Material::Mirror(1.0), o);
    const auto& e = open.slices[0].energy;
    // A mirror sheet transmits nothing: what goes below went around its edges.
    EXPECT_EQ(e.transmitted(), 0.0);
    EXPECT_NEAR(e.lost_sideways, 0.125, 4 * Sigma(0.125, open.slices[0].samples));
    EXPECT_NEAR(open.slices[0].energy.total(), 1.0, 1e-9);
    // Light at 80° across the grooves: nothing passes a mirror sheet; what
    // goes around its edge leaves through a side (lost).
    auto grazing = o;
    grazing.incident = {{80.0, 90.0}};
    const auto g = bs::Simulate(mesh, bs::Material::Mirror(1.0), grazing).slices[0].energy;
    EXPECT_EQ(g.transmitted(), 0.0);
    EXPECT_NEAR(g.total(), 1.0, 1e-9);
    o.boundary = bs::Boundary::kPeriodic;
    const auto periodic = bs::Simulate(mesh, bs::Material::Mirror(1.0), o);
    EXPECT_EQ(periodic.slices[0].energy.lost_sideways, 0.0);
    EXPECT_NEAR(periodic.slices[0].energy.reflected(), 1.0, 1e-9);
}
