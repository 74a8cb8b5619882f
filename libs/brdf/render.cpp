#include "microscatter/brdf/render.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "microscatter/brdf/model.h"
#include "microscatter/core/error.h"

namespace microscatter::brdf {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

Vec3 Spherical(double theta_deg, double phi_deg) {
    const double t = theta_deg * kDeg, p = phi_deg * kDeg;
    return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

void RequireRange(bool ok, const char* field, double value, const char* range) {
    if (!ok) {
        throw InvalidArgument(fmt::format("checker render: {} = {} is outside the allowed range {}",
                                          field, value, range));
    }
}

}  // namespace

void ValidateCheckerRender(const CheckerRenderOptions& o) {
    RequireRange(o.width >= 1 && o.width <= 8192, "width", o.width, "[1, 8192]");
    RequireRange(o.height >= 1 && o.height <= 8192, "height", o.height, "[1, 8192]");
    RequireRange(o.checker_squares >= 1 && o.checker_squares <= 1024, "checker_squares",
                 o.checker_squares, "[1, 1024]");
    RequireRange(o.supersample >= 1 && o.supersample <= 16, "supersample", o.supersample,
                 "[1, 16]");
    RequireRange(
        std::isfinite(o.camera_theta_deg) && o.camera_theta_deg >= 0.0 && o.camera_theta_deg < 90.0,
        "camera_theta_deg", o.camera_theta_deg, "[0, 90)");
    RequireRange(
        std::isfinite(o.light_theta_deg) && o.light_theta_deg >= 0.0 && o.light_theta_deg < 90.0,
        "light_theta_deg", o.light_theta_deg, "[0, 90)");
    RequireRange(std::isfinite(o.camera_distance) && o.camera_distance > 1.0, "camera_distance",
                 o.camera_distance, "(1, inf)");
    RequireRange(std::isfinite(o.wavelength_nm) && o.wavelength_nm > 0.0, "wavelength_nm",
                 o.wavelength_nm, "(0, inf)");
    for (const auto& [field, v] : {std::pair<const char*, double>{"phi_s_deg", o.phi_s_deg},
                                   {"quad_rotation_deg", o.quad_rotation_deg},
                                   {"camera_phi_deg", o.camera_phi_deg},
                                   {"light_phi_deg", o.light_phi_deg}}) {
        RequireRange(std::isfinite(v), field, v, "(finite)");
    }
}

namespace {

// The quad seen by the camera: for each ray that meets it at quad
// coordinates (qx, qy) ∈ [−½, ½]², surface(qx, qy) gives the BRDF there and
// its sample rotation (relative to the quad).
template <class Surface>
RadianceImage RenderQuad(const CheckerRenderOptions& o, Surface&& surface) {
    const Vec3 wc = Spherical(o.camera_theta_deg, o.camera_phi_deg);
    const Vec3 camera{wc.x * o.camera_distance, wc.y * o.camera_distance, wc.z * o.camera_distance};
    const Vec3 forward{-wc.x, -wc.y, -wc.z};
    // Up: the direction of decreasing θ on the camera's sphere (-∂ωc/∂θ), so
    // the far side of the quad is at the top and θc = 0 is continuous with it.
    const double ct = std::cos(o.camera_theta_deg * kDeg), st = std::sin(o.camera_theta_deg * kDeg);
    const double cp = std::cos(o.camera_phi_deg * kDeg), sp = std::sin(o.camera_phi_deg * kDeg);
    const Vec3 up{-ct * cp, -ct * sp, st};
    const Vec3 right{forward.y * up.z - forward.z * up.y, forward.z * up.x - forward.x * up.z,
                     forward.x * up.y - forward.y * up.x};
    // Vertical field of view: the quad's half-diagonal seen from the closest it
    // can be, with a 5 % margin.
    const double half = 0.5 * std::sqrt(2.0);
    const double tan_half = 1.05 * half / (o.camera_distance - half);
    const double aspect = double(o.width) / double(o.height);
    const Vec3 light = Spherical(o.light_theta_deg, o.light_phi_deg);
    const double cq = std::cos(o.quad_rotation_deg * kDeg),
                 sq = std::sin(o.quad_rotation_deg * kDeg);
    const int n = o.supersample;

    RadianceImage image;
    image.width = o.width;
    image.height = o.height;
    image.radiance.assign(static_cast<std::size_t>(o.width) * static_cast<std::size_t>(o.height),
                          0.0f);
    for (int py = 0; py < o.height; ++py) {
        for (int px = 0; px < o.width; ++px) {
            double sum = 0.0;
            for (int b = 0; b < n; ++b) {
                for (int a = 0; a < n; ++a) {
                    const double sx =
                        (2.0 * (px + (a + 0.5) / n) / o.width - 1.0) * tan_half * aspect;
                    const double sy = (1.0 - 2.0 * (py + (b + 0.5) / n) / o.height) * tan_half;
                    const Vec3 d{forward.x + sx * right.x + sy * up.x,
                                 forward.y + sx * right.y + sy * up.y,
                                 forward.z + sx * right.z + sy * up.z};
                    if (d.z >= 0.0) continue;  // above the horizon: misses the plane
                    const double t = -camera.z / d.z;
                    const double x = camera.x + t * d.x, y = camera.y + t * d.y;
                    // Quad coordinates: undo the quad's rotation.
                    const double qx = cq * x + sq * y, qy = -sq * x + cq * y;
                    if (std::abs(qx) > 0.5 || std::abs(qy) > 0.5) continue;
                    const auto [brdf, phi_quad] = surface(qx, qy);
                    const double phi = phi_quad + o.quad_rotation_deg;
                    Vec3 wo{camera.x - x, camera.y - y, camera.z};
                    const double len = std::sqrt(wo.x * wo.x + wo.y * wo.y + wo.z * wo.z);
                    wo = {wo.x / len, wo.y / len, wo.z / len};
                    sum += brdf->Eval(WorldToLocal(light, phi), WorldToLocal(wo, phi),
                                      o.wavelength_nm) *
                           light.z;
                }
            }
            image.radiance[static_cast<std::size_t>(py) * static_cast<std::size_t>(o.width) +
                           static_cast<std::size_t>(px)] =
                static_cast<float>(sum / (double(n) * double(n)));
        }
    }
    return image;
}

}  // namespace

RadianceImage RenderChecker(const Brdf& brdf, const CheckerRenderOptions& o) {
    ValidateCheckerRender(o);
    return RenderQuad(o, [&](double qx, double qy) {
        const int ia =
            std::min(o.checker_squares - 1, static_cast<int>((qx + 0.5) * o.checker_squares));
        const int ib =
            std::min(o.checker_squares - 1, static_cast<int>((qy + 0.5) * o.checker_squares));
        return std::pair<const Brdf*, double>{&brdf,
                                              o.phi_s_deg + ((ia + ib) % 2 == 1 ? 90.0 : 0.0)};
    });
}

bool InSmileyFace(double tx, double ty) {
    auto inside = [&](double cx, double cy, double r) {
        return (tx - cx) * (tx - cx) + (ty - cy) * (ty - cy) < r * r;
    };
    if (!inside(0.5, 0.5, 0.42)) return false;
    if (inside(0.36, 0.62, 0.07) || inside(0.64, 0.62, 0.07)) return false;
    const double r = std::hypot(tx - 0.5, ty - 0.5);
    const bool mouth = r > 0.2 && r < 0.27 && ty < 0.42;
    return !mouth;
}

// C4 Fig. 13; see render.h.
RadianceImage RenderSmileys(const Brdf& diagonal, const Brdf& antidiagonal,
                            const CheckerRenderOptions& o) {
    ValidateCheckerRender(o);
    return RenderQuad(o, [&](double qx, double qy) {
        const int ia = qx < 0.0 ? 0 : 1, ib = qy < 0.0 ? 1 : 0;  // ib = 0: the top row (+y)
        const double tx = qx + 0.5 - ia * 0.5, ty = qy + 0.5 - (1 - ib) * 0.5;
        const bool diag = ia == ib;
        // Top row: orientation φs; bottom row: φs + 90° (the swapped pattern).
        const double face = o.phi_s_deg + (ib == 1 ? 90.0 : 0.0);
        // The face's up is −y, the picture's top in the default view (render.h).
        const double phi = InSmileyFace(2.0 * tx, 1.0 - 2.0 * ty) ? face : face + 90.0;
        return std::pair<const Brdf*, double>{diag ? &diagonal : &antidiagonal, phi};
    });
}

}  // namespace microscatter::brdf
