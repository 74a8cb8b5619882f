#include "microscatter/brdf/ridged.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "microscatter/core/error.h"
#include "microscatter/spectral/fresnel.h"
#include "microscatter/spectral/ior.h"

namespace microscatter::brdf {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

Vec3 Normalize(const Vec3& a) {
    const double len = std::sqrt(Dot(a, a));
    return {a.x / len, a.y / len, a.z / len};
}

void Require(bool ok, const char* field, double value, const char* range) {
    if (!ok) {
        throw InvalidArgument(fmt::format("RidgedBrdf: {} = {} is outside the allowed range {}",
                                          field, value, range));
    }
}

}  // namespace

Vec3 RidgedPitchNormal(double theta_r_rad) {
    return {0.0, std::sin(theta_r_rad), std::cos(theta_r_rad)};
}

// C3 Eq 2/10 (App. A, Eq 7-9), one-sided: only the ridge wall at the low end of
// the facet occludes it, so only θp > 0 (towards +v) is shadowed; see ridged.h.
double RidgedG1(const Vec3& w, double theta_r_rad) {
    const Vec3 m = RidgedPitchNormal(theta_r_rad);
    // ω_p = ω − (ω·u)u = (0, ω.y, ω.z); only its direction matters.
    if (w.y * m.y + w.z * m.z <= 0.0) return 0.0;  // χ+(ω_p·m / ω_p·n), ω_p·n = ω.z > 0
    const double theta_p = std::atan2(w.y, w.z) - theta_r_rad;
    if (theta_p <= 0.0) return 1.0;
    // For ω.z > 0, θp < 90° − θr, so tan θr tan θp < 1 and the min of Eq 10 never
    // binds: the shadow reaches the whole facet only at the horizon.
    return 1.0 - std::min(1.0, std::tan(theta_r_rad) * std::tan(theta_p));
}

RidgedBrdf::RidgedBrdf(const RidgedParams& params) : params_(params) {
    Require(
        std::isfinite(params.theta_r_deg) && params.theta_r_deg > 0.0 && params.theta_r_deg < 90.0,
        "theta_r_deg", params.theta_r_deg, "(0, 90) degrees");
    Require(std::isfinite(params.alpha_u) && params.alpha_u > 0.0, "alpha_u", params.alpha_u,
            "(0, inf)");
    Require(std::isfinite(params.alpha_v) && params.alpha_v > 0.0, "alpha_v", params.alpha_v,
            "(0, inf)");
    Require(std::isfinite(params.eta) && params.eta > 0.0, "eta", params.eta, "(0, inf)");
    Require(std::isfinite(params.rho_d) && params.rho_d >= 0.0 && params.rho_d <= 1.0, "rho_d",
            params.rho_d, "[0, 1]");
    if (params.ior && !params.ior->real_valued()) {
        throw InvalidArgument(fmt::format(
            "RidgedBrdf: ior '{}' is absorbing (complex); the ridged model needs a dielectric",
            params.ior->name()));
    }
    theta_r_rad_ = params.theta_r_deg * kPi / 180.0;
    m_ = RidgedPitchNormal(theta_r_rad_);
    vm_ = {0.0, m_.z, -m_.y};  // m × u with u = (1, 0, 0)
}

std::string RidgedBrdf::Describe() const {
    return fmt::format("ridged(theta_r_deg={}, alpha_u={}, alpha_v={}, eta={}, rho_d={})",
                       params_.theta_r_deg, params_.alpha_u, params_.alpha_v,
                       params_.ior ? params_.ior->name() : fmt::format("{}", params_.eta),
                       params_.rho_d);
}

double RidgedBrdf::Eta(double wavelength_nm) const {
    return params_.ior ? params_.ior->RealIndex(wavelength_nm) : params_.eta;
}

// C3 Eq 3 written with Cartesian slopes: tan²θm (cos²φm/αu² + sin²φm/αv²)
// = (x²/αu² + y²/αv²)/z² in the frame (u_m, v_m, m).
double RidgedBrdf::D(const Vec3& wm) const {
    const double z = Dot(wm, m_);
    if (z <= 0.0) return 0.0;
    const double x = wm.x;
    const double y = Dot(wm, vm_);
    const double au = params_.alpha_u, av = params_.alpha_v;
    const double z2 = z * z;
    const double e = (x * x / (au * au) + y * y / (av * av)) / z2;
    return std::exp(-e) / (kPi * au * av * z2 * z2);
}

// C3 Eq 6 (reflection + subsurface term), G of Eq 1 with G1 of Eq 2 about m.
double RidgedBrdf::Eval(const Vec3& wi, const Vec3& wo, double wavelength_nm) const {
    if (wi.z <= 0.0 || wo.z <= 0.0) return 0.0;
    const Vec3 h = Normalize({wi.x + wo.x, wi.y + wo.y, wi.z + wo.z});
    const double d = D(h);
    if (d == 0.0) return 0.0;
    const double g = RidgedG1(wi, theta_r_rad_) * RidgedG1(wo, theta_r_rad_);
    // ωi·ωh = ωo·ωh for the reflection half vector, so F_r(ωi) = F_r(ωo).
    const double fr = spectral::FresnelDielectric(Dot(wi, h), Eta(wavelength_nm));
    const double ft = 1.0 - fr;
    return g * d * (fr + params_.rho_d / kPi * ft * ft) / (4.0 * wi.z * wo.z);
}

// Density of wo = reflect(wi, ωm) with ωm ~ D(ωm)(ωm·m), counting only the
// normals that Sample keeps (wi·ωm > 0): pbrt-v3's D-sampling Jacobian
// 1/(4 wo·ωh). For wo in the upper hemisphere wi·ωh > 0 always.
double RidgedBrdf::LobePdf(const Vec3& wi, const Vec3& wo) const {
    const Vec3 h = Normalize({wi.x + wo.x, wi.y + wo.y, wi.z + wo.z});
    const double cos_oh = Dot(wo, h);
    if (!(cos_oh > 0.0)) return 0.0;
    return D(h) * Dot(h, m_) / (4.0 * cos_oh);
}

double RidgedBrdf::Pdf(const Vec3& wi, const Vec3& wo, double /*wavelength_nm*/) const {
    if (wi.z <= 0.0 || wo.z <= 0.0) return 0.0;
    return kLobeProbability * LobePdf(wi, wo) + (1.0 - kLobeProbability) * wo.z / kPi;
}

std::optional<BrdfSample> RidgedBrdf::Sample(const Vec3& wi, const std::array<double, 3>& u,
                                             double wavelength_nm) const {
    if (wi.z <= 0.0) return std::nullopt;
    Vec3 wo;
    if (u[2] < kLobeProbability) {
        // Anisotropic Beckmann normal about m (pbrt-v3 BeckmannDistribution::Sample_wh,
        // φ written with atan2 to keep the quadrant).
        const double au = params_.alpha_u, av = params_.alpha_v;
        const double phi =
            std::atan2(av * std::sin(2.0 * kPi * u[1]), au * std::cos(2.0 * kPi * u[1]));
        const double c = std::cos(phi), s = std::sin(phi);
        const double tan2 = -std::log(1.0 - u[0]) / (c * c / (au * au) + s * s / (av * av));
        const double cos_t = 1.0 / std::sqrt(1.0 + tan2);
        const double sin_t = std::sqrt(std::max(0.0, 1.0 - cos_t * cos_t));
        const double lx = sin_t * c, ly = sin_t * s;
        const Vec3 wm{lx, ly * vm_.y + cos_t * m_.y, ly * vm_.z + cos_t * m_.z};
        const double cos_im = Dot(wi, wm);
        if (cos_im <= 0.0) return std::nullopt;  // a back-facing normal: lost
        wo = {2.0 * cos_im * wm.x - wi.x, 2.0 * cos_im * wm.y - wi.y, 2.0 * cos_im * wm.z - wi.z};
    } else {
        const double r = std::sqrt(u[0]);
        const double phi = 2.0 * kPi * u[1];
        wo = {r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0, 1.0 - u[0]))};
    }
    if (wo.z <= 0.0) return std::nullopt;
    wo = Normalize(wo);
    const double pdf = Pdf(wi, wo, wavelength_nm);
    if (!(pdf > 0.0)) return std::nullopt;
    return BrdfSample{wo, pdf, Eval(wi, wo, wavelength_nm) * wo.z / pdf};
}

}  // namespace microscatter::brdf
