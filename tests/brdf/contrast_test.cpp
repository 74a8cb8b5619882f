// Tests of C3's contrast study (libs/brdf/contrast.cpp).
#include "microscatter/brdf/contrast.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "microscatter/brdf/microfacet.h"
#include "microscatter/brdf/model.h"
#include "microscatter/brdf/sinusoid.h"
#include "microscatter/core/error.h"

namespace microscatter::brdf {
namespace {

constexpr double kPi = 3.14159265358979323846;

// C3 §5: contrast highest at θc = 0 and at θr = 5°, and stronger between 0°
// and 90° than between 90° and 180° (with the defaults of contrast.h).
TEST(ContrastStudy, ReproducesC3sFindings) {
    const ContrastStudyResult r = RunContrastStudy({});
    EXPECT_TRUE(r.highest_at_zero_tilt);
    EXPECT_TRUE(r.highest_at_smallest_ridge);
    EXPECT_TRUE(r.first_pair_stronger);
    ASSERT_EQ(r.mean_by_tilt.size(), 5u);
    ASSERT_EQ(r.mean_by_ridge.size(), 4u);
    ASSERT_EQ(r.mean_by_pair.size(), 2u);
    EXPECT_EQ(r.pair_names[0], "0-90");
    EXPECT_EQ(r.pair_names[1], "90-180");
    // Contrast falls as the camera tilts either way (C3: "decreasing contrast
    // when the camera is tilted"), clearly: by more than half.
    for (std::size_t i : {0u, 1u, 3u, 4u}) {
        EXPECT_LT(r.mean_by_tilt[i], 0.5 * r.mean_by_tilt[2]) << i;
    }
}

// Tilting along the light's plane brings the facets' mirror direction back
// into the camera at θc = ±(θr − θl/2): the findings fail there (the reason
// kAcross is the default; docs/tools/brdf.md).
TEST(ContrastStudy, TiltAlongTheLightsPlaneMovesThePeak) {
    ContrastStudyOptions o;
    o.tilt_plane = TiltPlane::kAlong;
    EXPECT_FALSE(RunContrastStudy(o).highest_at_zero_tilt);
}

// Each exposure is f(ωl, ωc)·cos θl,n in the rotated frame over the largest;
// each contrast the difference of neighbours; each mean the plain average.
TEST(ContrastStudy, ExposuresContrastsAndMeansFollowTheirDefinitions) {
    ContrastStudyOptions o;
    o.surface.alpha_u = 0.08;
    o.surface.alpha_v = 0.12;
    const ContrastStudyResult r = RunContrastStudy(o);
    double max = 0.0;
    for (const auto& by_tilt : r.exposure) {
        for (const auto& by_rot : by_tilt) {
            for (double h : by_rot) max = std::max(max, h);
        }
    }
    EXPECT_DOUBLE_EQ(max, 1.0);
    // θr = 10° (index 1), θc = −10° (index 1), φs = 90° (index 1), by hand.
    RidgedParams p = o.surface;
    p.theta_r_deg = 10.0;
    const RidgedBrdf brdf(p);
    const double t = -10.0 * kPi / 180.0, l = 10.0 * kPi / 180.0;
    const Vec3 camera{std::sin(t), 0.0, std::cos(t)};
    const Vec3 light{std::cos(l) * camera.x, std::sin(l), std::cos(l) * camera.z};
    const double h = brdf.Eval(WorldToLocal(light, 90.0), WorldToLocal(camera, 90.0)) * light.z;
    EXPECT_NEAR(r.exposure[1][1][1] * r.max_exposure, h, 1e-12 * h);
    EXPECT_GT(h, 0.0);
    EXPECT_DOUBLE_EQ(r.contrast[1][1][0], std::abs(r.exposure[1][1][0] - r.exposure[1][1][1]));
    double sum = 0.0;
    for (std::size_t ir = 0; ir < 4; ++ir) {
        for (std::size_t p2 = 0; p2 < 2; ++p2) sum += r.contrast[ir][3][p2];
    }
    EXPECT_NEAR(r.mean_by_tilt[3], sum / 8.0, 1e-15);
    sum = 0.0;
    for (std::size_t ic = 0; ic < 5; ++ic) {
        for (std::size_t ir = 0; ir < 4; ++ir) sum += r.contrast[ir][ic][1];
    }
    EXPECT_NEAR(r.mean_by_pair[1], sum / 20.0, 1e-15);
}

TEST(ContrastStudy, ValidatesItsOptions) {
    auto expect = [](const ContrastStudyOptions& o, const std::string& needle) {
        try {
            RunContrastStudy(o);
            ADD_FAILURE() << needle;
        } catch (const InvalidArgument& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    ContrastStudyOptions o;
    o.theta_l_deg = 95.0;
    expect(o, "theta_l = 95");
    o = {};
    o.rotations_deg = {0.0};
    expect(o, "rotations needs at least 2");
    o = {};
    o.camera_tilts_deg = {};
    expect(o, "camera tilts");
    o = {};
    o.camera_tilts_deg = {95.0};
    expect(o, "below the horizon");
    o = {};
    o.ridge_angles_deg = {5.0, 90.0};
    expect(o, "theta_r_deg = 90");
    o = {};
    o.surface.alpha_u = 0.0;
    expect(o, "alpha_u");
}

// C4 §5 (Fig. 14): "the difference in contrast between the two different
// pattern orientations is not as strong as for the ridged pattern". The
// smiley's sinusoid (A = 9 µm, λu = 150, λv = 50 µm) against its ridges
// (θr = 10°), both with α = 0.05, camera straight down, light at 30° circling.
TEST(OrientationContrast, RidgesContrastMoreThanTheSinusoid) {
    SinusoidParams sp;
    sp.alpha_u = sp.alpha_v = 0.05;
    RidgedParams rp;
    rp.theta_r_deg = 10.0;
    rp.alpha_u = rp.alpha_v = 0.05;
    const OrientationContrastOptions o;
    const OrientationContrastResult sinusoid = RunOrientationContrast(SinusoidBrdf(sp), o);
    const OrientationContrastResult ridges = RunOrientationContrast(RidgedBrdf(rp), o);
    ASSERT_EQ(sinusoid.contrast.size(), 8u);
    // The ridges' peak contrast is their whole range (one orientation lit, the
    // other dark); the sinusoid's about half of it. Their means are alike: the
    // ridges light up at fewer azimuths (docs/tools/brdf.md).
    EXPECT_GT(ridges.peak_contrast, 0.95);
    EXPECT_GT(ridges.peak_contrast, sinusoid.peak_contrast + 0.3)
        << ridges.peak_contrast << " " << sinusoid.peak_contrast;
    EXPECT_GT(sinusoid.peak_contrast, 0.2);  // anisotropic, though less so
    EXPECT_NE(sinusoid.model.find("sinusoid"), std::string::npos);
}

// The exposures are f(ωl, ωc)·cos θl in the two rotated frames, the contrast
// their difference over the largest, and a
// rotation-invariant model shows no contrast at all.
TEST(OrientationContrast, ExposuresAreTheBrdfInBothOrientations) {
    RidgedParams rp;
    rp.theta_r_deg = 10.0;
    const RidgedBrdf ridges(rp);
    OrientationContrastOptions o;
    o.light_azimuths_deg = {70.0};
    o.camera_theta_deg = 5.0;
    const OrientationContrastResult r = RunOrientationContrast(ridges, o);
    const double t = 30.0 * kPi / 180.0, p = 70.0 * kPi / 180.0, c = 5.0 * kPi / 180.0;
    const Vec3 light{std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
    const Vec3 camera{std::sin(c), 0.0, std::cos(c)};
    const double h0 = ridges.Eval(WorldToLocal(light, 0.0), WorldToLocal(camera, 0.0)) * light.z;
    const double h90 = ridges.Eval(WorldToLocal(light, 90.0), WorldToLocal(camera, 90.0)) * light.z;
    EXPECT_NEAR(r.exposure_0[0], h0, 1e-12 * h0);
    EXPECT_NEAR(r.exposure_90[0], h90, 1e-12 * h0);
    EXPECT_NEAR(r.contrast[0], std::abs(h0 - h90) / std::max(h0, h90), 1e-12);
    EXPECT_EQ(r.max_exposure, std::max(h0, h90));
    EXPECT_GT(r.contrast[0], 0.05);

    const MicrofacetBrdf iso(MicrofacetDistribution(MicrofacetModel::kGgx, 0.2, 0.2),
                             SmithMasking::kHeightCorrelated);
    EXPECT_LT(RunOrientationContrast(iso, {}).mean_contrast, 1e-12);
}

TEST(OrientationContrast, ValidatesItsOptions) {
    const MicrofacetBrdf iso(MicrofacetDistribution(MicrofacetModel::kGgx, 0.2, 0.2),
                             SmithMasking::kHeightCorrelated);
    auto expect = [&](const OrientationContrastOptions& o, const std::string& needle) {
        try {
            RunOrientationContrast(iso, o);
            ADD_FAILURE() << needle;
        } catch (const InvalidArgument& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    OrientationContrastOptions o;
    o.light_theta_deg = 90.0;
    expect(o, "light_theta = 90");
    o = {};
    o.camera_theta_deg = -1.0;
    expect(o, "camera_theta = -1");
    o = {};
    o.light_azimuths_deg.clear();
    expect(o, "light azimuths needs at least 1");
}

}  // namespace
}  // namespace microscatter::brdf
