// The model choice (analyze.h): each branch of the decision and each warning
// on a surface made to trigger it, and --mode auto resolving to the choice.
#include "microscatter/bsdf/analyze.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "microscatter/microgeom/procedural.h"
#include "test_meshes.h"

namespace bs = microscatter::bsdf;
namespace mg = microscatter::microgeom;

namespace {

constexpr double kPi = 3.14159265358979323846;

// z = h(x, y) on an n × n grid over [0, l]², periodic (h must be).
mg::Mesh Surface(const std::function<double(double, double)>& h, double l, int n) {
    return microscatter::test::Heightfield(h, l, l, n, n, true);
}

// An egg crate of period p and amplitude a.
mg::Mesh EggCrate(double p, double a, int n = 48) {
    return Surface(
        [=](double x, double y) {
            return a * std::sin(2 * kPi * x / p) * std::sin(2 * kPi * y / p);
        },
        p, n);
}

bs::SimulationOptions Options(double theta = 30.0) {
    bs::SimulationOptions o;
    o.mode = bs::Mode::kAuto;
    o.incident = {bs::IncidentDirection{theta, 0.0}};
    return o;
}

bool Mentions(const std::vector<std::string>& lines, const std::string& needle) {
    for (const auto& l : lines) {
        if (l.find(needle) != std::string::npos) return true;
    }
    return false;
}

}  // namespace

TEST(Analyze, FlatPatchNeedsGeometricSingleScattering) {
    const auto a =
        bs::AnalyzeModel(mg::GenerateFlat(mg::FlatParams{}), bs::Material::Mirror(0.9), Options());
    EXPECT_EQ(a.recommended, bs::Mode::kGS);
    EXPECT_LT(a.multiple_weight, 1e-9);
    EXPECT_TRUE(Mentions(a.reasons, "flat"));
}

// Slopes up to 1.26 over 200 µm: light meets the surface again (GM), and the
// features (curvature diameter ~50 µm, 66 wavelengths) are geometric.
TEST(Analyze, LargeSteepFeaturesNeedGeometricMultipleScattering) {
    const auto a = bs::AnalyzeModel(EggCrate(200.0, 40.0), bs::Material::Mirror(1.0), Options(0.0));
    EXPECT_GT(a.feature_wavelengths, 20.0);
    EXPECT_GT(a.multiple_weight, 0.01);
    EXPECT_EQ(a.recommended, bs::Mode::kGM);
}

// 20 nm ripples of 10 µm: optically smooth (g ≈ 0.1), no second bounce: WS.
TEST(Analyze, OpticallySmoothRipplesNeedWaveSingleScattering) {
    const auto a = bs::AnalyzeModel(EggCrate(10.0, 0.02), bs::Material::Mirror(1.0), Options());
    EXPECT_LT(a.rayleigh_g, 2.0);
    EXPECT_LT(a.multiple_weight, 0.01);
    EXPECT_EQ(a.recommended, bs::Mode::kWS);
    EXPECT_TRUE(Mentions(a.reasons, "Rayleigh"));
}

// A V-grating of flat faces (slopes ±0.36): no curvature to measure, so the
// period decides. At 4 µm its orders lie λ/P ≈ 0.19 apart (at 755 nm), many
// bins: a grating, WS. At 400 µm the sun's window (50 µm) does not span a
// period: no grating orders, and the faces reflect as geometric optics says.
TEST(Analyze, PeriodicGratingOfFlatFacesNeedsWaveOptics) {
    auto grating = [](double p) {
        return microscatter::test::Heightfield(
            [p](double x, double) { return 0.18 * p * (1.0 - std::abs(2.0 * x / p - 1.0)); }, p, p,
            2, 1, true);
    };
    const auto fine = bs::AnalyzeModel(grating(4.0), bs::Material::Mirror(1.0), Options(0.0));
    EXPECT_EQ(fine.recommended, bs::Mode::kWS);
    EXPECT_TRUE(Mentions(fine.reasons, "grating"));
    EXPECT_NEAR(fine.order_spacing, fine.wavelength_max_nm * 1e-3 / 4.0, 1e-9);
    const auto coarse = bs::AnalyzeModel(grating(400.0), bs::Material::Mirror(1.0), Options(0.0));
    EXPECT_EQ(coarse.order_spacing, 0.0);
    EXPECT_EQ(coarse.recommended, bs::Mode::kGS);
}

// Hemispheres of 2 µm radius: features of 5 wavelengths, and light bounces
// between the caps and the ground: WM, the thesis' model.
TEST(Analyze, WavelengthScaleBumpsNeedTheCombinedModel) {
    const auto a = bs::AnalyzeModel(
        mg::Generate(mg::DefaultProceduralParams(mg::ProceduralKind::kHemispheres)),
        bs::Material::Parse("dielectric:1.5"), Options());
    EXPECT_LT(a.feature_wavelengths, 20.0);
    EXPECT_EQ(a.recommended, bs::Mode::kWM);
}

TEST(Analyze, WarnsWhereTheMethodsFail) {
    // Sub-micrometre features at 755 nm: Kirchhoff's criterion 4π r cosθ/λ below 10.
    const auto small =
        bs::AnalyzeModel(EggCrate(0.8, 0.1, 32), bs::Material::Mirror(1.0), Options(0.0), false);
    EXPECT_TRUE(Mentions(small.warnings, "Eq 3.18")) << small.kirchhoff;
    // Sunlight's window (50 µm) on a 10 µm tile: the tile's period diffracts.
    const auto tile =
        bs::AnalyzeModel(EggCrate(10.0, 0.02), bs::Material::Mirror(1.0), Options(), false);
    EXPECT_TRUE(Mentions(tile.warnings, "C5 Fig. 3"));
    bs::SimulationOptions narrow = Options();
    narrow.wave.coherence_sigma_um = 1.0;
    EXPECT_FALSE(Mentions(
        bs::AnalyzeModel(EggCrate(10.0, 0.02), bs::Material::Mirror(1.0), narrow, false).warnings,
        "C5 Fig. 3"));
    // Grazing incidence.
    const auto grazing =
        bs::AnalyzeModel(EggCrate(10.0, 0.02), bs::Material::Mirror(1.0), Options(85.0), false);
    EXPECT_TRUE(Mentions(grazing.warnings, "grazing"));
    EXPECT_FALSE(Mentions(tile.warnings, "grazing"));
}

TEST(Analyze, AutoModeRecordsItsChoice) {
    bs::SimulationOptions o = Options();
    o.samples = 4096;
    o.grid = bs::OutgoingGrid{16, 16};
    const bs::BsdfTable t =
        bs::Simulate(mg::GenerateFlat(mg::FlatParams{}), bs::Material::Mirror(0.5), o);
    EXPECT_EQ(t.metadata.mode, bs::Mode::kGS);
    EXPECT_NE(t.metadata.notes.find("auto chose GS"), std::string::npos) << t.metadata.notes;
    EXPECT_NEAR(t.slices.at(0).energy.reflected_direct, 0.5, 1e-6);
}

namespace {

// An open (not tileable) patch of a 1D grating along x: the periodic
// structure is inside the patch, not in its tiling.
mg::Mesh OpenGrating(mg::GratingParams p) {
    mg::Mesh m = mg::GenerateGrating(p);
    m.tiling.periodic = false;
    return m;
}

// The sinusoidal mirror grating of issue 13: period 5.25 µm (10.5 λ at
// 500 nm), amplitude 0.096 µm, 52.5 µm open patch, 3 200 triangles.
mg::GratingParams SinusoidalGrating() {
    mg::GratingParams p;
    p.profile = mg::GratingProfile::kSinusoidal;
    p.period_um = 5.25;
    p.depth_um = 2 * 0.096;
    p.chords_per_period = 32;
    p.rows = 5;
    p.size = {52.5, 52.5};
    return p;
}

}  // namespace

// Rayleigh g ≈ 3.3 (at 30°) and features of ~30 wavelengths: rough and large, which
// once gave GS, whose smooth lobe misses the grating's orders. They lie
// λ/Λ = 0.144 apart (at 755 nm), 18 bins at 256²: the spectrum's line makes
// it WS.
TEST(Analyze, OpenSinusoidalGratingNeedsWaveOptics) {
    const mg::Mesh mesh = OpenGrating(SinusoidalGrating());
    ASSERT_EQ(mesh.triangle_count(), 3200u);
    bs::SimulationOptions o = Options();
    o.grid = bs::OutgoingGrid{256, 256};
    const auto a = bs::AnalyzeModel(mesh, bs::Material::Mirror(1.0), o);
    EXPECT_FALSE(a.periodic);
    EXPECT_GT(a.rayleigh_g, 2.0);
    EXPECT_NEAR(a.grating_period_um, 5.25, 1e-6);
    EXPECT_NEAR(a.grating_amplitude_um, 0.096, 0.05 * 0.096);
    EXPECT_GT(a.grating_line_fraction, 0.9);
    EXPECT_NEAR(a.grating_order_spacing, a.wavelength_max_nm * 1e-3 / 5.25, 1e-9);
    EXPECT_EQ(a.recommended, bs::Mode::kWS);
    EXPECT_TRUE(Mentions(a.reasons, "grating of period 5.25 um")) << a.reasons.front();
    EXPECT_TRUE(Mentions(a.reasons, "18 bins")) << a.reasons.front();
    // The curvature follows the profile across the grooves (the crests'
    // diameter 2/(A k²) = 14.5 µm, the median some 60 % more), not the long
    // edges slanted along them (once 1.95e3 µm).
    EXPECT_GT(a.feature_um, 14.0);
    EXPECT_LT(a.feature_um, 30.0) << a.feature_um;
}

TEST(Analyze, OpenBinaryGratingIsFoundInTheSpectrum) {
    mg::GratingParams p;
    p.profile = mg::GratingProfile::kBinary;
    p.period_um = 4.0;
    p.depth_um = 0.125;
    p.duty = 0.3;
    p.size = {40.0, 40.0};
    const auto a = bs::AnalyzeModel(OpenGrating(p), bs::Material::Mirror(1.0), Options(), false);
    EXPECT_NEAR(a.grating_period_um, 4.0, 1e-6);
    EXPECT_GT(a.grating_line_fraction, 0.9);  // the fundamental holds 0.67, harmonics the rest
    EXPECT_TRUE(Mentions(a.reasons, "grating of period 4 um"));
    EXPECT_NE(a.recommended, bs::Mode::kGS);
}

// Not every spectrum has a dominant line: a Gaussian rough patch's power is
// spread over many frequencies.
TEST(Analyze, RoughPatchIsNoGrating) {
    mg::Mesh rough = microscatter::test::RoughTile(40.0, 0.3, 2.0, 256, 7, 160);
    rough.tiling.periodic = false;
    const auto a = bs::AnalyzeModel(rough, bs::Material::Mirror(1.0), Options(), false);
    EXPECT_EQ(a.grating_period_um, 0.0) << a.grating_line_fraction;
    EXPECT_LT(a.grating_line_fraction, 0.4);
    EXPECT_FALSE(Mentions(a.reasons, "grating"));
}

// The line must be resolved by the coherence window and modulate the phase.
TEST(Analyze, GratingNeedsAResolvedLineAndAPhaseModulation) {
    // σ = 1 µm: lines 1/(2π σ) = 0.16 /µm wide; 1/5.25 µm = 0.19 /µm is within 3 widths.
    bs::SimulationOptions narrow = Options();
    narrow.wave.coherence_sigma_um = 1.0;
    const auto unresolved = bs::AnalyzeModel(OpenGrating(SinusoidalGrating()),
                                             bs::Material::Mirror(1.0), narrow, false);
    EXPECT_EQ(unresolved.grating_period_um, 0.0);
    EXPECT_FALSE(Mentions(unresolved.reasons, "grating"));
    // 2 nm: 2kA = 0.03 rad, first orders of 2e-4: found, but no reason for
    // wave optics of its own (the Rayleigh criterion still asks for it).
    mg::GratingParams shallow = SinusoidalGrating();
    shallow.depth_um = 0.004;
    const auto faint =
        bs::AnalyzeModel(OpenGrating(shallow), bs::Material::Mirror(1.0), Options(), false);
    EXPECT_NEAR(faint.grating_period_um, 5.25, 1e-6);
    EXPECT_FALSE(Mentions(faint.reasons, "grating"));
    EXPECT_TRUE(Mentions(faint.reasons, "Rayleigh"));
}
