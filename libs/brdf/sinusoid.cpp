#include "microscatter/brdf/sinusoid.h"

#include <fmt/format.h>

#include <cmath>

#include "microscatter/core/error.h"

namespace microscatter::brdf {
namespace {

constexpr double kPi = 3.14159265358979323846;

void Require(bool ok, const char* field, double value, const char* range) {
    if (!ok) {
        throw InvalidArgument(fmt::format("SinusoidG1: {} = {} is outside the allowed range {}",
                                          field, value, range));
    }
}

void CheckProfile(double amplitude, double wavelength) {
    Require(std::isfinite(amplitude) && amplitude >= 0.0, "amplitude", amplitude, "[0, inf)");
    Require(std::isfinite(wavelength) && wavelength > 0.0, "wavelength", wavelength, "(0, inf)");
}

// Eq 4-5 on the unit profile h(ξ) = sin ξ (ξ = kx, slope amplitude a = Ak),
// which leaves G1 unchanged: h'(ξ) = a cos ξ in the scaled units. The light
// comes from +ξ; s = cot θ is the ray slope in the original units.
double G1Unchecked(double theta_rad, double amplitude, double wavelength) {
    if (amplitude == 0.0) return 1.0;
    const double k = 2.0 * kPi / wavelength;
    const double a = amplitude * k;  // largest slope of the profile
    const double s = std::cos(theta_rad) / std::sin(theta_rad);
    if (!(s < a)) return 1.0;  // |s/(Ak)| ≥ 1: no tangent ray, no shadow (θ = 0 lands here)
    // Tangent point on the concave rising flank: a cos ξ0 = s, ξ0 ∈ (0, π/2].
    const double xi0 = std::acos(s / a);
    // Gap between the tangent line and the profile, in units of A:
    //   g(ξ) = sin ξ0 + (s/a)(ξ − ξ0) − sin ξ.
    // g' = s/a − cos ξ > 0 on (ξ0 − 2π, −ξ0) and < 0 on (−ξ0, ξ0), so g rises
    // from g(ξ0 − 2π) = −2π s/a < 0 to g(−ξ0) > 0 and falls to g(ξ0) = 0: the
    // intersection x1 is the one root in the bracket [ξ0 − 2π, −ξ0], found by
    // bisection (robust near grazing and near the tangent limit s → a, where
    // Newton's derivative vanishes).
    const double sa = s / a;
    const double h0 = std::sin(xi0);
    auto gap = [&](double xi) { return h0 + sa * (xi - xi0) - std::sin(xi); };
    double lo = xi0 - 2.0 * kPi, hi = -xi0;
    for (int it = 0; it < 200 && hi - lo > 1e-13 * 2.0 * kPi; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (gap(mid) < 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    const double xi1 = 0.5 * (lo + hi);
    const double g1 = 1.0 - (xi0 - xi1) / (2.0 * kPi);
    return std::fmin(1.0, std::fmax(0.0, g1));  // only round-off can leave [0, 1]
}

}  // namespace

// C4 App. B Eq 4-5; see sinusoid.h.
double SinusoidG1(double theta_rad, double amplitude, double wavelength) {
    CheckProfile(amplitude, wavelength);
    Require(std::isfinite(theta_rad) && theta_rad >= 0.0 && theta_rad <= 0.5 * kPi, "theta_rad",
            theta_rad, "[0, pi/2]");
    return G1Unchecked(theta_rad, amplitude, wavelength);
}

double SinusoidG1Projected(const Vec3& w, bool proj_x, double amplitude, double wavelength) {
    CheckProfile(amplitude, wavelength);
    Require(std::isfinite(w.z) && w.z >= 0.0, "w.z", w.z, "[0, 1]");
    const double t = proj_x ? w.x : w.y;
    return G1Unchecked(std::atan2(std::abs(t), w.z), amplitude, wavelength);
}

// C4 App. B: G1(ω) = G1(ω_x) G1(ω_y).
double SinusoidG1_2D(const Vec3& w, double amplitude, double wavelength_u, double wavelength_v) {
    return SinusoidG1Projected(w, true, amplitude, wavelength_u) *
           SinusoidG1Projected(w, false, amplitude, wavelength_v);
}

}  // namespace microscatter::brdf
