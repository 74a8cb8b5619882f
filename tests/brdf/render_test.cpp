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

// What pixel (px, py) of a supersample-1 picture shows for the camera
// straight above at camera_phi 90 (forward −z, up −y, right −x, as
// RenderChecker sets it up): the quad point it sees and f·cos θl there for a
// sample rotation phi.
double ExpectedPixel(const Brdf& brdf, const CheckerRenderOptions& o, int px, int py, double phi,
                     double* qx = nullptr, double* qy = nullptr) {
    const double half = 0.5 * std::sqrt(2.0);
    const double tan_half = 1.05 * half / (o.camera_distance - half);
    const double sx = (2.0 * (px + 0.5) / o.width - 1.0) * tan_half;
    const double sy = (1.0 - 2.0 * (py + 0.5) / o.height) * tan_half;
    const double d = o.camera_distance;
    if (qx) *qx = -d * sx;
    if (qy) *qy = -d * sy;
    const double len = d * std::sqrt(sx * sx + sy * sy + 1.0);
    const Vec3 wo{d * sx / len, d * sy / len, d / len};
    const double t = o.light_theta_deg * kPi / 180.0, p = o.light_phi_deg * kPi / 180.0;
    const Vec3 light{std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
    return brdf.Eval(WorldToLocal(light, phi), WorldToLocal(wo, phi)) * light.z;
}

// C4 Fig. 13 with the sinusoid and the ridges, camera straight above, light
// 30° off at azimuth 20°: at pixels in each quadrant's face and background
// the picture holds f·cos θl of the quadrant's model at the orientation the
// layout gives (render.h), which differs from the orthogonal one's.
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
    int faces = 0, backgrounds = 0;
    for (int py = 30; py < 70; py += 3) {
        for (int px = 30; px < 70; px += 3) {
            double qx = 0.0, qy = 0.0;
            ExpectedPixel(sinusoid, o, px, py, 0.0, &qx, &qy);
            if (std::abs(qx) > 0.49 || std::abs(qy) > 0.49 || std::abs(qx) < 0.01 ||
                std::abs(qy) < 0.01) {
                continue;  // near an edge between quadrants
            }
            const bool diagonal = (qx < 0.0) == (qy > 0.0);
            const Brdf& brdf = diagonal ? static_cast<const Brdf&>(sinusoid) : ridges;
            // The face's tile coordinates, up at −y.
            const double tx = 2.0 * (qx < 0.0 ? qx + 0.5 : qx);
            const double ty = 1.0 - 2.0 * (qy < 0.0 ? qy + 0.5 : qy);
            const double face_phi = qy < 0.0 ? 90.0 : 0.0;
            const bool face = InSmileyFace(tx, ty);
            (face ? faces : backgrounds) += 1;
            const double phi = face ? face_phi : face_phi + 90.0;
            const double expected = ExpectedPixel(brdf, o, px, py, phi);
            const double other = ExpectedPixel(brdf, o, px, py, phi + 90.0);
            EXPECT_NEAR(Pixel(im, px, py), expected, 1e-4 * expected + 1e-9)
                << px << " " << py << " face " << face << " other " << other;
            if (diagonal) {
                EXPECT_GT(std::abs(expected - other), 0.05 * expected);
            }
        }
    }
    EXPECT_GT(faces, 30);
    EXPECT_GT(backgrounds, 30);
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
