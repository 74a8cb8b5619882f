// Tests of the checkerboard picture (libs/brdf/render.cpp).
#include "microscatter/brdf/render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "microscatter/brdf/microfacet.h"
#include "microscatter/brdf/model.h"
#include "microscatter/brdf/ridged.h"
#include "microscatter/brdf/sinusoid.h"
#include "microscatter/core/error.h"

namespace microscatter::brdf {
namespace {

constexpr double kPi = 3.14159265358979323846;

RidgedBrdf Ridges() {
    RidgedParams p;
    p.theta_r_deg = 5.0;
    p.alpha_u = 0.1;
    p.alpha_v = 0.1;
    return RidgedBrdf(p);
}

float Pixel(const RadianceImage& im, int x, int y) {
    return im.radiance[static_cast<std::size_t>(y) * static_cast<std::size_t>(im.width) +
                       static_cast<std::size_t>(x)];
}

// Camera straight above (up = −y in the picture for camera_phi = 90), light
// 10° towards +y: the squares whose pitch normal tilts towards the light
// (phi_s = 0) are bright, the orthogonal ones dark; off the quad is black.
TEST(RenderChecker, ShowsTheCheckerboardOfOrientations) {
    const RidgedBrdf brdf = Ridges();
    CheckerRenderOptions o;
    o.width = o.height = 96;
    o.checker_squares = 2;
    o.supersample = 1;
    const RadianceImage im = RenderChecker(brdf, o);
    ASSERT_EQ(im.radiance.size(), 96u * 96u);
    EXPECT_EQ(Pixel(im, 0, 0), 0.0f);  // the picture's corner misses the quad
    // One pixel well inside each of the four squares; squares with (ia + ib)
    // odd are rotated by 90°, so diagonal squares match.
    const float a = Pixel(im, 36, 36), b = Pixel(im, 60, 36), c = Pixel(im, 36, 60),
                d = Pixel(im, 60, 60);
    EXPECT_GT(a, 0.0f);
    EXPECT_GT(b, 0.0f);
    EXPECT_NEAR(a, d, 0.2 * a);  // same parity
    EXPECT_NEAR(b, c, 0.2 * b);
    EXPECT_GT(std::max(a, b), 3.0f * std::min(a, b)) << a << " " << b;

    // The centre pixel of the camera sees the quad's centre along n: the
    // value is f(ωl, n)·cos θl in the frame of the square it falls in.
    o.width = o.height = 97;
    const RadianceImage odd = RenderChecker(brdf, o);
    const double tl = 10.0 * kPi / 180.0;
    const Vec3 light{0.0, std::sin(tl), std::cos(tl)};
    const double even = brdf.Eval(WorldToLocal(light, 0.0), {0, 0, 1}) * light.z;
    const double rotated = brdf.Eval(WorldToLocal(light, 90.0), {0, 0, 1}) * light.z;
    const double centre = Pixel(odd, 48, 48);
    EXPECT_TRUE(std::abs(centre - even) < 1e-4 * even || std::abs(centre - rotated) < 1e-4 * even)
        << centre << " vs " << even << " or " << rotated;
}

// Rotating a one-square quad by 90° turns its pitch normal away from the
// light: bright before, dark after (C3 Fig. 2). (On a checkerboard a 90°
// turn also moves each square onto one of the other parity, so a fixed pixel
// sees its orientation change by 180°.)
TEST(RenderChecker, RotatingTheQuadBy90ChangesItsBrightness) {
    const RidgedBrdf brdf = Ridges();
    CheckerRenderOptions o;
    o.width = o.height = 32;
    o.checker_squares = 1;
    o.supersample = 1;
    const RadianceImage before = RenderChecker(brdf, o);
    o.quad_rotation_deg = 90.0;
    const RadianceImage after = RenderChecker(brdf, o);
    const float b = Pixel(before, 16, 16), a = Pixel(after, 16, 16);
    EXPECT_GT(b, 3.0f * a) << b << " " << a;
    EXPECT_GT(a, 0.0f);
}

TEST(RenderSmileys, FaceIsADiscLessEyesAndMouth) {
    EXPECT_TRUE(InSmileyFace(0.5, 0.5));
    EXPECT_TRUE(InSmileyFace(0.2, 0.5));
    EXPECT_FALSE(InSmileyFace(0.36, 0.62));  // an eye
    EXPECT_FALSE(InSmileyFace(0.64, 0.62));
    EXPECT_FALSE(InSmileyFace(0.5, 0.265));  // the mouth
    EXPECT_TRUE(InSmileyFace(0.5, 0.32));    // above it
    EXPECT_FALSE(InSmileyFace(0.03, 0.03));  // the background
}

// A model that looks the same at every rotation makes the smileys vanish:
// the picture is RenderChecker's, pixel for pixel (the camera, the light and
// the quad are shared).
TEST(RenderSmileys, IsTheCheckerPictureForARotationInvariantModel) {
    const MicrofacetBrdf iso(MicrofacetDistribution(MicrofacetModel::kGgx, 0.3, 0.3),
                             SmithMasking::kHeightCorrelated);
    CheckerRenderOptions o;
    o.width = o.height = 40;
    o.supersample = 1;
    o.light_theta_deg = 30.0;
    const RadianceImage a = RenderSmileys(iso, iso, o), b = RenderChecker(iso, o);
    ASSERT_EQ(a.radiance.size(), b.radiance.size());
    for (std::size_t k = 0; k < a.radiance.size(); ++k) {
        EXPECT_NEAR(a.radiance[k], b.radiance[k], 1e-6f * (1.0f + b.radiance[k])) << k;
    }
}

// C4 Fig. 13 with the sinusoid and the ridges: camera straight above (the
// picture's top is −y and its right −x), light 30° off at azimuth 20°. 97 pixels: the quad
// spans about ±50 pixels about the centre (48, 48), a quadrant centre is
// ~12.5 pixels off it. Face and background of one smiley differ (the two
// orientations), and so do the two sinusoid faces (0° and 90°).
TEST(RenderSmileys, ShowsEachFaceAgainstItsOrthogonalBackground) {
    SinusoidParams sp;
    sp.alpha_u = sp.alpha_v = 0.05;
    const SinusoidBrdf sinusoid(sp);
    RidgedParams rp;
    rp.theta_r_deg = 10.0;
    rp.alpha_u = rp.alpha_v = 0.05;
    const RidgedBrdf ridges(rp);
    CheckerRenderOptions o;
    o.width = o.height = 97;
    o.supersample = 1;
    o.light_theta_deg = 30.0;
    // Not 45°: the product sinusoid is mirror-symmetric about u and v, so a
    // light on the diagonal sees both orientations alike.
    o.light_phi_deg = 20.0;
    const RadianceImage im = RenderSmileys(sinusoid, ridges, o);
    // Quadrant (−x, +y): picture right and down of the centre.
    const float sin_face_top = Pixel(im, 60, 60), sin_background_top = Pixel(im, 50, 50);
    const float sin_face_bottom = Pixel(im, 36, 36);  // quadrant (+x, −y)
    const float ridge_face = Pixel(im, 36, 60), ridge_background = Pixel(im, 46, 50);
    for (float v : {sin_face_top, sin_background_top, sin_face_bottom, ridge_face}) {
        EXPECT_GT(v, 0.0f);
    }
    auto contrast = [](float a, float b) { return std::abs(a - b) / (a + b); };
    EXPECT_GT(contrast(sin_face_top, sin_background_top), 0.05f)
        << sin_face_top << " " << sin_background_top;
    EXPECT_GT(contrast(sin_face_top, sin_face_bottom), 0.05f);
    EXPECT_GT(contrast(ridge_face, ridge_background), 0.05f)
        << ridge_face << " " << ridge_background;
}

TEST(RenderChecker, ValidatesItsOptions) {
    const RidgedBrdf brdf = Ridges();
    auto expect = [&](const CheckerRenderOptions& o, const std::string& needle) {
        try {
            RenderChecker(brdf, o);
            ADD_FAILURE() << needle;
        } catch (const InvalidArgument& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    CheckerRenderOptions o;
    o.width = 0;
    expect(o, "width = 0");
    o = {};
    o.camera_theta_deg = 90.0;
    expect(o, "camera_theta_deg = 90");
    o = {};
    o.camera_distance = 0.5;
    expect(o, "camera_distance");
    o = {};
    o.checker_squares = 0;
    expect(o, "checker_squares");
}

}  // namespace
}  // namespace microscatter::brdf
