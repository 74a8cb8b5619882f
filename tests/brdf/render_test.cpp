// Tests of the checkerboard picture (libs/brdf/render.cpp).
#include "microscatter/brdf/render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "microscatter/brdf/model.h"
#include "microscatter/brdf/ridged.h"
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
