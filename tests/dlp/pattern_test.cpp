// Tests of the surface patterns (pattern.h), the printed-surface prediction
// (predict.h) and the calibration images and cure fit (calibrate.h).
#include "microscatter/dlp/pattern.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "microscatter/core/error.h"
#include "microscatter/dlp/calibrate.h"
#include "microscatter/dlp/predict.h"
#include "microscatter/dlp/slice.h"
#include "microscatter/microgeom/metrics.h"
#include "microscatter/microgeom/noise.h"
#include "test_solids.h"

namespace microscatter::dlp {
namespace {

constexpr double kPi = 3.14159265358979323846;

PrinterProfile SmallPrinter() {
    PrinterProfile p;
    p.name = "test";
    p.resolution_x = 128;
    p.resolution_y = 96;
    p.pixel_pitch_um = 10.0;
    p.layer_um = 18.0;
    return p;
}

TEST(Pattern, Parsing) {
    Pattern p = ParsePattern("sinusoid:50,150");
    EXPECT_EQ(p.kind, PatternKind::kSinusoid);
    EXPECT_EQ(p.wavelength_v_um, 150.0);
    p = ParsePattern("noise:A=2,B=16,depth=0.5,seed=3");
    EXPECT_EQ(p.kind, PatternKind::kNoise);
    EXPECT_EQ(p.amplitude, 2.0);
    EXPECT_EQ(p.frequency, 16.0);
    EXPECT_EQ(p.depth, 0.5);
    EXPECT_EQ(p.seed, 3u);
    p = ParsePattern("ridges:10,100,angle=45");
    EXPECT_EQ(p.kind, PatternKind::kRidges);
    EXPECT_EQ(p.angle_deg, 45.0);
    EXPECT_EQ(ParsePattern("none").kind, PatternKind::kNone);
    EXPECT_THROW(ParsePattern("stripes:1,2"), InvalidArgument);
    EXPECT_THROW(ParsePattern("sinusoid:50"), InvalidArgument);
    EXPECT_THROW(ParsePattern("noise:A=x"), InvalidArgument);
    // C4's 10° ridges at 100 µm pitch are 17.6 µm high: they fit 18 µm layers,
    // not 15 µm ones.
    EXPECT_NO_THROW(CheckPattern(ParsePattern("ridges:10,100"), 18.0));
    EXPECT_THROW(CheckPattern(ParsePattern("ridges:10,100"), 15.0), InvalidArgument);
    EXPECT_THROW(CheckPattern(ParsePattern("sinusoid:50,150,depth=1.5"), 18.0), InvalidArgument);
}

TEST(Pattern, SinusoidIsC4Eq3) {
    Pattern p = ParsePattern("sinusoid:50,150");
    for (double x : {0.0, 12.5, 31.0}) {
        for (double y : {37.5, 80.0}) {
            const double want =
                0.5 * std::sin(2 * kPi * x / 50) * std::sin(2 * kPi * y / 150) + 0.5;
            EXPECT_NEAR(PatternValue(p, x, y, 0, 18.0), want, 1e-12);
        }
    }
    const Pattern r = ParsePattern("ridges:10,100");
    EXPECT_NEAR(PatternValue(r, 150.0, 0, 0, 18.0), 50 * std::tan(10 * kPi / 180) / 18, 1e-12);
}

// A box whose top lies on a layer boundary: its top layer's voxels face the
// projector and sit on the full layer below, so they take the pattern; the
// layers below and the box's bottom layer keep their coverage.
TEST(Pattern, OnlyTopSurfaceVoxelsOnCuredMaterial) {
    const PrinterProfile printer = SmallPrinter();
    const microgeom::Mesh box =
        PlaceOnPlatform(testing::Box(800, 600, 54), printer, Placement{1.0});  // 3 layers
    const Slicer slicer(box, printer);
    ASSERT_EQ(slicer.layer_count(), 3);
    const Pattern p = ParsePattern("sinusoid:50,150");
    LayerRegion top = slicer.Layer(2), middle = slicer.Layer(1), bottom = slicer.Layer(0);
    const LayerRegion original_middle = middle;
    ApplyPattern(p, printer, 2, top, middle, {});
    ApplyPattern(p, printer, 1, middle, bottom, slicer.Layer(2));
    EXPECT_EQ(middle.gray, original_middle.gray);  // covered by a full layer above
    int patterned = 0;
    for (int j = 0; j < top.height; ++j) {
        for (int i = 0; i < top.width; ++i) {
            const float c0 = original_middle.at(i, j);
            if (c0 < 1 - 1e-6f) continue;  // the box's edge pixels
            const int gx = top.x0 + i, gy = printer.resolution_y - 1 - (top.y0 + j);
            const double want = PatternValue(p, (gx + 0.5) * 10, (gy + 0.5) * 10, 45, 18);
            EXPECT_NEAR(top.at(i, j), want, 1e-6);
            ++patterned;
        }
    }
    EXPECT_EQ(patterned, 80 * 60);
    // The bottom layer has nothing cured below it: unchanged.
    LayerRegion lowest = slicer.Layer(0);
    const LayerRegion original_lowest = lowest;
    ApplyPattern(p, printer, 0, lowest, {}, {});
    EXPECT_EQ(lowest.gray, original_lowest.gray);
}

// C4 Table 1: roughness rises with the noise amplitude A; here measured on
// the predicted surface (input noise through the cure curve, plus the ground
// noise). B scales the noise laterally, so it changes the slopes, not the
// height distribution: the model's Sq does not depend on B (C4's printed Sq
// does rise with B, which the model does not reproduce); its Sdq rises.
TEST(Predict, RoughnessRisesWithAmplitudeAndSlopesWithFrequency) {
    const double pitch = 7.54, tau = 18.0;
    const int n = 256;
    GrayOptions gray;
    PredictOptions predict;
    auto surface = [&](double a, double b, double ground) {
        Pattern p;
        p.kind = PatternKind::kNoise;
        p.amplitude = a;
        p.frequency = b;
        predict.ground_scale = ground;
        return PredictSurface(PatternLayer(p, n, n, pitch, tau, gray), n, n, pitch, tau, predict);
    };
    double last_sq = 0;
    for (double a : {0.625, 2.0, 3.0}) {
        const double sq = microgeom::HeightmapHeightStats(surface(a, 16, 1.0)).sq_um;
        EXPECT_GT(sq, last_sq * 1.2) << "A = " << a;
        last_sq = sq;
    }
    // Input alone at small A: heights τ·(A/2·noise + ½), so Sq ≈ τ·A/2·σ with
    // the noise's σ = 0.150 (NoiseVariance on a plane), up to the sampling of
    // a 1.9 mm patch of 31–62 µm features (±10 %) and 8-bit rounding.
    const double sigma = std::sqrt(microgeom::NoiseVariance(true));
    const double sq_input = microgeom::HeightmapHeightStats(surface(0.625, 16, 0.0)).sq_um;
    EXPECT_NEAR(sq_input, tau * 0.625 / 2 * sigma, 0.1 * tau * 0.625 / 2 * sigma);
    // Slopes scale with B (ratio 2 from B = 16 to 32 for the continuous
    // noise), but at B = 32 a noise cell is 31 µm, about 4 pixels, and the
    // pixel grid's central differences damp the components near 2 cycles per
    // cell: measured 1.46. The test asks for a clear rise only.
    EXPECT_GT(RmsSlope(surface(0.625, 32, 0.0)), 1.25 * RmsSlope(surface(0.625, 16, 0.0)));
    // The ground noise roughens: C4's printed samples are rougher than their input.
    EXPECT_GT(microgeom::HeightmapHeightStats(surface(0.625, 16, 1.0)).sq_um, 1.5 * sq_input);
}

TEST(Calibrate, ImagesAreWhatC4Prints) {
    PrinterProfile printer = NamedPrinter("dlp9000-1x");
    const auto gradient = CalibrationImage(CalibrationKind::kGradient, printer, CureCurve{});
    EXPECT_EQ(gradient[0], 0);
    EXPECT_EQ(gradient[4 * 100], 100);         // band 100 of 4 columns
    EXPECT_EQ(gradient[1024 + 4 * 7 + 2], 7);  // repeated every 256 bands
    const auto log_gradient = CalibrationImage(CalibrationKind::kLogGradient, printer, CureCurve{});
    EXPECT_EQ(log_gradient[4 * 128],
              std::lround(255 * CureIntensity(CureCurve{}, 128 / 255.0, 18)));
    const auto checker = CalibrationImage(CalibrationKind::kChecker, printer, CureCurve{});
    std::set<int> values(checker.begin(), checker.end());
    EXPECT_EQ(values.size(), 37u);  // black and 36 intensities
    printer.resolution_y = 1000;    // 6 × 1920 µm no longer fits
    EXPECT_THROW(CalibrationImage(CalibrationKind::kChecker, printer, CureCurve{}),
                 InvalidArgument);
}

// Samples of C4's curve with measurement noise: the fit recovers α, β, γ
// within a few standard errors, and the standard errors match the scatter.
TEST(Calibrate, FitRecoversC4Curve) {
    const CureCurve truth;
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0.0, 0.4);  // C4's 0.4 µm vertical resolution
    std::vector<CureSample> samples;
    for (int k = 0; k < 256; ++k) {
        const double i = k / 255.0;
        const double h = truth.alpha_um + truth.beta_um * std::log(i - truth.gamma);
        samples.push_back({i, h > 0 ? h + noise(rng) : 0.0});
    }
    const CureFit fit = FitCureCurve(samples);
    EXPECT_NEAR(fit.curve.alpha_um, truth.alpha_um, 4 * fit.alpha_se_um);
    EXPECT_NEAR(fit.curve.beta_um, truth.beta_um, 4 * fit.beta_se_um);
    EXPECT_NEAR(fit.curve.gamma, truth.gamma, 4 * fit.gamma_se);
    EXPECT_NEAR(fit.rms_residual_um, 0.4, 0.05);
    EXPECT_GT(fit.alpha_se_um, 0.0);
    EXPECT_LT(fit.alpha_se_um, 0.5);
    // Too few usable samples.
    EXPECT_THROW(FitCureCurve({{0.5, 10}, {0.6, 11}, {0.0, 0}}), InvalidArgument);
}

}  // namespace
}  // namespace microscatter::dlp
