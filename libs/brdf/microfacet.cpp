// Microfacet distributions and the Torrance–Sparrow BRDF; see microfacet.h.
#include "microscatter/brdf/microfacet.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "microscatter/core/error.h"
#include "microscatter/spectral/fresnel.h"
#include "microscatter/spectral/ior.h"

namespace microscatter::brdf {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInvSqrtPi = 0.56418958354775628695;

double Dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

Vec3 Normalize(const Vec3& v) {
    const double inv = 1.0 / std::sqrt(Dot(v, v));
    return {v.x * inv, v.y * inv, v.z * inv};
}

Vec3 Cross(const Vec3& a, const Vec3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

void CheckAlpha(const char* name, double alpha) {
    if (!std::isfinite(alpha) || alpha <= 0.0) {
        throw InvalidArgument(
            fmt::format("MicrofacetDistribution: {} = {} is not allowed; it must be finite and > 0",
                        name, alpha));
    }
}

void CheckIndex(const char* factory, std::complex<double> n) {
    if (!std::isfinite(n.real()) || !std::isfinite(n.imag()) || n.real() <= 0.0 || n.imag() < 0.0) {
        throw InvalidArgument(fmt::format(
            "MicrofacetFresnel::{}: index n = {} + {}i is not allowed; n must be finite and > 0 "
            "and k finite and >= 0",
            factory, n.real(), n.imag()));
    }
}

// g(a) = a Λ(a) = (exp(−a²)/√π − a erfc(a))/2 for Beckmann, on [0, kMax], by
// cubic Hermite interpolation of its values and exact derivatives
// g'(a) = −erfc(a)/2. g is smooth down to a = 0 (g(0) = 1/(2√π)) and
// |g| <= 2/√π, so the bound h⁴/384 · max|g| is 4e-12. Λ = g(a)/a then
// costs no erfc and no exp: two std::erfc calls (about 20 ns each) and their
// exps would alone exceed the 50 ns budget of a Beckmann Eval.
class BeckmannLambdaTable {
  public:
    static constexpr int kCells = 1024;
    static constexpr double kMax = 6.0;

    BeckmannLambdaTable() {
        for (int i = 0; i <= kCells; ++i) {
            const double a = i * kMax / kCells;
            value_[i] = 0.5 * (kInvSqrtPi * std::exp(-a * a) - a * std::erfc(a));
            slope_[i] = -0.5 * std::erfc(a);
        }
    }

    // a in [0, kMax].
    double operator()(double a) const {
        constexpr double kH = kMax / kCells;
        const double t = a * (kCells / kMax);
        const int i = std::min(static_cast<int>(t), kCells - 1);
        const double s = t - i, s2 = s * s, s3 = s2 * s;
        return (2.0 * s3 - 3.0 * s2 + 1.0) * value_[i] + (s3 - 2.0 * s2 + s) * kH * slope_[i] +
               (-2.0 * s3 + 3.0 * s2) * value_[i + 1] + (s3 - s2) * kH * slope_[i + 1];
    }

  private:
    std::array<double, kCells + 1> value_{}, slope_{};
};

const BeckmannLambdaTable& BeckmannATimesLambda() {
    static const BeckmannLambdaTable table;
    return table;
}

}  // namespace

std::string ToString(MicrofacetModel model) {
    return model == MicrofacetModel::kBeckmann ? "beckmann" : "ggx";
}

std::string ToString(SmithMasking masking) {
    return masking == SmithMasking::kSeparable ? "separable" : "height-correlated";
}

MicrofacetDistribution::MicrofacetDistribution(MicrofacetModel model, double alpha_u,
                                               double alpha_v)
    : model_(model), alpha_u_(alpha_u), alpha_v_(alpha_v) {
    CheckAlpha("alpha_u", alpha_u);
    CheckAlpha("alpha_v", alpha_v);
}

// Beckmann: Walter et al. 2007, Eq 25; GGX: Walter et al. 2007, Eq 33; both in
// their anisotropic form (Heitz 2014, Eqs 77 and 85), written with slopes
// x̃ = -m.x/m.z, ỹ = -m.y/m.z so that no angle is computed.
double MicrofacetDistribution::D(const Vec3& m) const {
    if (m.z <= 0.0) return 0.0;
    // Written for any length of m (|m|² = len2), so that Eval can pass the
    // unnormalised half vector wi + wo and save a square root and a division.
    const double ex = m.x / alpha_u_, ey = m.y / alpha_v_;
    const double z2 = m.z * m.z, len2 = m.x * m.x + m.y * m.y + z2;
    if (model_ == MicrofacetModel::kBeckmann) {
        const double e = (ex * ex + ey * ey) / z2;
        // exp(-708) is the smallest normal double: skip libm's slow underflow
        // path; D is 0 to double precision there anyway.
        if (e > 708.0) return 0.0;
        return std::exp(-e) * (len2 * len2) / (kPi * alpha_u_ * alpha_v_ * z2 * z2);
    }
    const double s = ex * ex + ey * ey + z2;
    return (len2 * len2) / (kPi * alpha_u_ * alpha_v_ * s * s);
}

// Heitz 2014, Eq 72 (Beckmann) and Eq 86 (GGX) with a = 1/(α_ω tan θ) and the
// azimuthal α_ω² = α_u² cos²φ + α_v² sin²φ (Eq 80). Beckmann is written with
// the tabulated a·Λ(a) (BeckmannLambdaTable above); relative error below 1e-10.
double MicrofacetDistribution::Lambda(const Vec3& w) const {
    const double t2 = alpha_u_ * alpha_u_ * w.x * w.x + alpha_v_ * alpha_v_ * w.y * w.y;
    if (t2 <= 0.0) return 0.0;
    const double z2 = w.z * w.z;
    if (model_ == MicrofacetModel::kBeckmann) {
        // Λ < 2e-19 for a > 6, so 1 + Λ rounds to 1.
        if (z2 > 36.0 * t2) return 0.0;
        const double a = std::abs(w.z) / std::sqrt(t2);
        return BeckmannATimesLambda()(a) / a;
    }
    return 0.5 * (std::sqrt(1.0 + t2 / z2) - 1.0);
}

double MicrofacetDistribution::G1(const Vec3& w) const {
    if (w.z <= 0.0) return 0.0;
    return 1.0 / (1.0 + Lambda(w));
}

double MicrofacetDistribution::G2(const Vec3& wi, const Vec3& wo, SmithMasking masking) const {
    if (wi.z <= 0.0 || wo.z <= 0.0) return 0.0;
    const double li = Lambda(wi), lo = Lambda(wo);
    if (masking == SmithMasking::kSeparable) return 1.0 / ((1.0 + li) * (1.0 + lo));
    return 1.0 / (1.0 + li + lo);
}

// Heitz 2014, Eq 38.
double MicrofacetDistribution::VisibleD(const Vec3& wi, const Vec3& m) const {
    if (wi.z <= 0.0) return 0.0;
    const double c = Dot(wi, m);
    if (c <= 0.0) return 0.0;
    return G1(wi) * c * D(m) / wi.z;
}

namespace {

// erf⁻¹(y) for y in (−1, 1): Giles 2010 ("Approximating the erfinv function",
// GPU Computing Gems), single-precision form (relative error ~1e-7), polished
// by `newton` Newton steps on std::erf (one reaches double precision).
double ErfInv(double y, int newton) {
    y = std::clamp(y, -1.0 + 1e-16, 1.0 - 1e-16);
    double w = -std::log((1.0 - y) * (1.0 + y));
    double x;
    if (w < 5.0) {
        w -= 2.5;
        double p = 2.81022636e-08;
        p = 3.43273939e-07 + p * w;
        p = -3.5233877e-06 + p * w;
        p = -4.39150654e-06 + p * w;
        p = 0.00021858087 + p * w;
        p = -0.00125372503 + p * w;
        p = -0.00417768164 + p * w;
        p = 0.246640727 + p * w;
        p = 1.50140941 + p * w;
        x = p * y;
    } else {
        w = std::sqrt(w) - 3.0;
        double p = -0.000200214257;
        p = 0.000100950558 + p * w;
        p = 0.00134934322 + p * w;
        p = -0.00367342844 + p * w;
        p = 0.00573950773 + p * w;
        p = -0.0076224613 + p * w;
        p = 0.00943887047 + p * w;
        p = 1.00167406 + p * w;
        p = 2.83297682 + p * w;
        x = p * y;
    }
    for (int i = 0; i < newton; ++i) {
        const double d = 2.0 * kInvSqrtPi * std::exp(-x * x);
        if (!(d > 0.0)) break;
        x -= (std::erf(x) - y) / d;
    }
    return x;
}

// Visible slopes of the α = 1 Beckmann distribution for a direction at cos θ
// from n in the x–z plane (Heitz & d'Eon 2014, "Importance sampling
// microfacet-based BSDFs using the distribution of visible normals", EGSR,
// §4 and App. A). The x slope's CDF is
//   C(x) = N (1 + erf(x) + tan θ exp(−x²)/√π),  x < cot θ,
//   N = 1/(1 + erf(cot θ) + tan θ exp(−cot² θ)/√π),
// C'(x) = N (2/√π) exp(−x²)(1 − x tan θ); it is inverted by Newton in x
// (one erf and one exp a step, where pbrt-v3's BeckmannSample11 works in the
// erf domain and needs an erf⁻¹ a step) from pbrt-v3's fitted first guess,
// kept in a bisection bracket, to 1e-11 in probability. The y slope is an
// independent Gaussian of variance ½: erf⁻¹(2u − 1).
void BeckmannVisibleSlopes(double cos_theta, double u1, double u2, double* sx, double* sy) {
    *sy = ErfInv(2.0 * std::clamp(u2, 1e-12, 1.0 - 1e-12) - 1.0, 1);
    if (cos_theta > 0.99999) {
        // Normal incidence: the plain Gaussian (variance ½ per axis).
        *sx = ErfInv(2.0 * std::clamp(u1, 1e-12, 1.0 - 1e-12) - 1.0, 1);
        return;
    }
    const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
    const double tan_theta = sin_theta / cos_theta, cot_theta = cos_theta / sin_theta;
    const double erf_cot = std::erf(cot_theta);
    const double norm =
        1.0 / (1.0 + erf_cot + kInvSqrtPi * tan_theta * std::exp(-cot_theta * cot_theta));
    const double target = std::clamp(u1, 1e-12, 1.0 - 1e-12);
    const double theta = std::acos(cos_theta);
    const double fit = 1.0 + theta * (-0.876 + theta * (0.4265 - 0.0594 * theta));
    double x = ErfInv(erf_cot - (1.0 + erf_cot) * std::pow(1.0 - target, fit), 0);
    double lo = -6.0, hi = cot_theta;  // C(−6) < 1e-15
    for (int it = 0; it < 60; ++it) {
        if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);  // also catches NaN
        const double e = std::exp(-x * x);
        const double value = norm * (1.0 + std::erf(x) + kInvSqrtPi * tan_theta * e) - target;
        if (std::abs(value) < 1e-11) break;
        if (value > 0.0)
            hi = x;
        else
            lo = x;
        const double derivative = norm * 2.0 * kInvSqrtPi * e * (1.0 - x * tan_theta);
        x -= value / derivative;
    }
    *sx = x;
}

}  // namespace

Vec3 MicrofacetDistribution::SampleNormal(const Vec3& wi, const std::array<double, 2>& u) const {
    if (model_ == MicrofacetModel::kBeckmann) {
        // Heitz & d'Eon 2014, §4: stretch wi to α = 1, draw visible slopes,
        // rotate them to wi's azimuth, unstretch.
        const Vec3 ws = Normalize({alpha_u_ * wi.x, alpha_v_ * wi.y, wi.z});
        double sx, sy;
        BeckmannVisibleSlopes(ws.z, u[0], u[1], &sx, &sy);
        const double r = std::hypot(ws.x, ws.y);
        const double cp = r > 0.0 ? ws.x / r : 1.0, sp = r > 0.0 ? ws.y / r : 0.0;
        const double rx = cp * sx - sp * sy, ry = sp * sx + cp * sy;
        return Normalize({-alpha_u_ * rx, -alpha_v_ * ry, 1.0});
    }
    // Heitz 2018, Listing 1: stretch wi to the α = 1 configuration, sample the
    // projected hemisphere (a disk, half of it warped by the visible area),
    // unstretch.
    const Vec3 vh = Normalize({alpha_u_ * wi.x, alpha_v_ * wi.y, wi.z});
    const double lensq = vh.x * vh.x + vh.y * vh.y;
    const Vec3 t1 = lensq > 0.0 ? Vec3{-vh.y / std::sqrt(lensq), vh.x / std::sqrt(lensq), 0.0}
                                : Vec3{1.0, 0.0, 0.0};
    const Vec3 t2 = Cross(vh, t1);
    const double r = std::sqrt(u[0]);
    const double phi = 2.0 * kPi * u[1];
    const double p1 = r * std::cos(phi);
    double p2 = r * std::sin(phi);
    const double s = 0.5 * (1.0 + vh.z);
    p2 = (1.0 - s) * std::sqrt(std::max(0.0, 1.0 - p1 * p1)) + s * p2;
    const double p3 = std::sqrt(std::max(0.0, 1.0 - p1 * p1 - p2 * p2));
    const Vec3 nh{p1 * t1.x + p2 * t2.x + p3 * vh.x, p1 * t1.y + p2 * t2.y + p3 * vh.y,
                  p1 * t1.z + p2 * t2.z + p3 * vh.z};
    return Normalize({alpha_u_ * nh.x, alpha_v_ * nh.y, std::max(0.0, nh.z)});
}

double MicrofacetDistribution::NormalPdf(const Vec3& wi, const Vec3& m) const {
    return VisibleD(wi, m);
}

MicrofacetFresnel MicrofacetFresnel::None() { return MicrofacetFresnel(); }

MicrofacetFresnel MicrofacetFresnel::Dielectric(double eta) {
    CheckIndex("Dielectric", {eta, 0.0});
    MicrofacetFresnel f;
    f.kind_ = Kind::kDielectric;
    f.index_ = {eta, 0.0};
    return f;
}

MicrofacetFresnel MicrofacetFresnel::Conductor(std::complex<double> n) {
    CheckIndex("Conductor", n);
    MicrofacetFresnel f;
    f.kind_ = Kind::kConductor;
    f.index_ = n;
    return f;
}

MicrofacetFresnel MicrofacetFresnel::FromIor(std::shared_ptr<const spectral::IorModel> ior) {
    if (!ior) throw InvalidArgument("MicrofacetFresnel::FromIor: the index model is null");
    MicrofacetFresnel f;
    f.kind_ = Kind::kIorModel;
    f.ior_ = std::move(ior);
    return f;
}

double MicrofacetFresnel::Evaluate(double cos_h, double wavelength_nm) const {
    // cos_h = wi·h is >= 0 for a reflection half vector; the clamp only removes
    // rounding past 1.
    cos_h = std::clamp(cos_h, 0.0, 1.0);
    std::complex<double> n = index_;
    switch (kind_) {
        case Kind::kNone:
            return 1.0;
        case Kind::kDielectric:
            return spectral::FresnelDielectric(cos_h, n.real());
        case Kind::kConductor:
            break;
        case Kind::kIorModel:
            n = ior_->Evaluate(wavelength_nm);
            if (ior_->real_valued()) return spectral::FresnelDielectric(cos_h, n.real());
            break;
    }
    return spectral::FresnelReflectanceTransmittance(cos_h, 1.0, n).Reflectance();
}

std::string MicrofacetFresnel::Describe() const {
    switch (kind_) {
        case Kind::kNone:
            return "none";
        case Kind::kDielectric:
            return fmt::format("dielectric(eta={})", index_.real());
        case Kind::kConductor:
            return fmt::format("conductor(n={}, k={})", index_.real(), index_.imag());
        case Kind::kIorModel:
            return fmt::format("ior({})", ior_->name());
    }
    return "unknown";
}

MicrofacetBrdf::MicrofacetBrdf(MicrofacetDistribution distribution, SmithMasking masking,
                               MicrofacetFresnel fresnel)
    : distribution_(distribution), masking_(masking), fresnel_(std::move(fresnel)) {}

std::string MicrofacetBrdf::Describe() const {
    return fmt::format("{}(alpha_u={}, alpha_v={}, masking={}, fresnel={})",
                       ToString(distribution_.model()), distribution_.alpha_u(),
                       distribution_.alpha_v(), ToString(masking_), fresnel_.Describe());
}

// Walter et al. 2007, Eq 20 (reflection), with Smith G2 of Heitz 2014 (Eqs 98,
// 99); the χ+ factors of G2 are 1 for the half vector of two upper directions.
double MicrofacetBrdf::Eval(const Vec3& wi, const Vec3& wo, double wavelength_nm) const {
    if (wi.z <= 0.0 || wo.z <= 0.0) return 0.0;
    const Vec3 s{wi.x + wo.x, wi.y + wo.y, wi.z + wo.z};
    const double f = fresnel_.kind() == MicrofacetFresnel::Kind::kNone
                         ? 1.0
                         : fresnel_.Evaluate(Dot(wi, s) / std::sqrt(Dot(s, s)), wavelength_nm);
    return distribution_.D(s) * distribution_.G2(wi, wo, masking_) * f / (4.0 * wi.z * wo.z);
}

// Mirror of the sampled normal: dωm/dωo = 1/(4 |wo·m|) (Walter et al. 2007, Eq 14).
std::optional<BrdfSample> MicrofacetBrdf::Sample(const Vec3& wi, const std::array<double, 3>& u,
                                                 double wavelength_nm) const {
    if (wi.z <= 0.0) return std::nullopt;
    const Vec3 m = distribution_.SampleNormal(wi, {u[0], u[1]});
    const double c = Dot(wi, m);
    if (c <= 0.0) return std::nullopt;
    const Vec3 wo{2.0 * c * m.x - wi.x, 2.0 * c * m.y - wi.y, 2.0 * c * m.z - wi.z};
    if (wo.z <= 0.0) return std::nullopt;
    const double pdf = distribution_.NormalPdf(wi, m) / (4.0 * c);
    if (!(pdf > 0.0)) return std::nullopt;
    const double f = fresnel_.Evaluate(c, wavelength_nm);
    const double value =
        distribution_.D(m) * distribution_.G2(wi, wo, masking_) * f / (4.0 * wi.z * wo.z);
    BrdfSample sample;
    sample.wo = wo;
    sample.pdf = pdf;
    sample.weight = value * wo.z / pdf;
    return sample;
}

double MicrofacetBrdf::Pdf(const Vec3& wi, const Vec3& wo, double) const {
    if (wi.z <= 0.0 || wo.z <= 0.0) return 0.0;
    const Vec3 h = Normalize({wi.x + wo.x, wi.y + wo.y, wi.z + wo.z});
    return distribution_.NormalPdf(wi, h) / (4.0 * Dot(wo, h));
}

}  // namespace microscatter::brdf
