// The sinusoid BRDF of the thesis' C4 Appendix B: its masking and shadowing
// G1 and 2-D product form, and the model itself (SinusoidBrdf), which C4
// describes as C3's ridged model "with the main difference that we here use a
// different G"; C4 names no distribution D for it, so D here is the one the
// profile itself has (exact, below).
//
// Frame: the local frame of brdf.h (z = n, x = u, y = v). Lengths in any one
// unit (the result depends only on the slope amplitude 2πA/Λ).
#pragma once

#include <memory>
#include <string>

#include "microscatter/brdf/brdf.h"

namespace microscatter::spectral {
class IorModel;
}

namespace microscatter::brdf {

// C4 App. B Eq 4–5 for the 1-D profile h(x) = A sin(2πx/Λ) (C4 writes A cos(kx);
// a phase shift, so G1 is the same): the fraction (in horizontal measure) of
// one period visible from a direction at angle theta_rad ∈ [0, π/2] from n
// (the sign of the angle does not matter: the profile is symmetric about a peak).
// With the ray slope s = cot θ, the tangent point x0 solves h'(x0) = s on the
// concave flank (Eq 4); if |s/(Ak)| ≥ 1 nothing is shadowed and G1 = 1.
// Otherwise the tangent line h(x0) + s(x − x0) meets the profile again at x1,
// the one root of the tangent-line gap in the monotone bracket
// (x0 − Λ, −x0] (found by bisection, to 1e-13 Λ), and G1 = 1 − |x1 − x0|/Λ.
// InvalidArgument for amplitude < 0, wavelength ≤ 0, non-finite values or
// theta_rad outside [0, π/2]. A flat profile (amplitude = 0) gives 1 at every
// angle; A > 0 at θ = π/2 gives 0.
double SinusoidG1(double theta_rad, double amplitude, double wavelength);

// The same for a direction ω (unit, ω.z > 0) projected onto the n–x plane
// (proj_x) or the n–y plane (!proj_x) before taking its angle from n.
double SinusoidG1Projected(const Vec3& w, bool proj_x, double amplitude, double wavelength);

// C4 App. B, 2-D extension for f(x, y) = A sin(2πx/Λx) sin(2πy/Λy):
// G1(ω) = G1(ω_x) G1(ω_y), ω_x and ω_y the projections of ω onto the n–u and
// n–v planes, each with the 1-D profile of amplitude A and its own wavelength.
double SinusoidG1_2D(const Vec3& w, double amplitude, double wavelength_u, double wavelength_v);

// ---------------------------------------------------------------------------
// The sinusoid BRDF of C4 App. B.
//
// C4 App. B takes C3's model (ridged.h, Eq 6) and changes G: here G is the
// product form above and D is the sinusoid's own normal distribution, exact
// from the profile (C4 names none; see docs/tools/brdf.md):
//   f = [F_r(ωi·ωh) + (ρd/π)(1 − F_r(ωi·ωh))(1 − F_r(ωo·ωh))] G D(ωh) / (4 |ωi·n| |ωo·n|),
// G = G1(ωi) G1(ωo) with G1 of SinusoidG1_2D (product profile) or of the
// n–u projection alone (1-D profile), F_r the unpolarised dielectric Fresnel
// reflectance. D is a height field's: D(ωm) = P(sx, sy) / (ωm·n)⁴ with
// (sx, sy) = (ωm.x, ωm.y)/ωm.z the slopes of the facet and P their density
// over the profile's horizontal area, so ∫ D(ωm)(ωm·n) dωm = 1 (unlike C3's
// D, normalised about its pitch normal).
//
// Slope densities (ku = 2π/λu, kv = 2π/λv, slope amplitudes au = A ku, av = A kv):
//  - 1-D profile A sin(ku x): sx = au cos ξ with ξ uniform, the arcsine law
//    P(sx) = 1 / (π √(au² − sx²)) on |sx| < au; sy = 0 (a Dirac, so the 1-D
//    profile needs roughness).
//  - Product A sin(ku x) sin(kv y): with ξ = ku x, η = kv y uniform,
//    p = sx/au = cos ξ sin η, q = sy/av = sin ξ cos η, so p + q = sin(ξ + η)
//    and q − p = sin(ξ − η); ξ + η and ξ − η are independent and uniform on
//    the torus (the linear map is a 2-to-1 covering that keeps the uniform
//    measure), so s = p + q and t = q − p are independent arcsine variables and
//    P(sx, sy) = 2 / (π² au av √(1 − s²) √(1 − t²)) on the square |s|, |t| < 1.
// Roughness (alpha_u, alpha_v > 0): the facets carry a Beckmann roughness
// added to the profile's height, so slopes add and P is the profile's density
// convolved with the Gaussian of variance α²/2 per axis (Beckmann's slope
// density); tabulated once at construction (a histogram of the profile's
// slopes over a fine phase grid, blurred by that Gaussian, looked up
// by cubic convolution, within 0.2 % of the exact convolution), analytic along v
// for the 1-D profile.
//
// Sampling: with probability kLobeProbability a facet normal drawn exactly
// from D(ωm)(ωm·n) (a uniform phase, plus Gaussian slopes when rough) mirrors
// ωi, otherwise a cosine-weighted direction; mirrored directions below the
// horizon or from back-facing normals are lost (empty Sample), as in
// RidgedBrdf.
enum class SinusoidProfile { kProduct, kOneD };

// "product", "1d"; the inverse ParseSinusoidProfile (InvalidArgument listing them).
const char* ToString(SinusoidProfile profile);
SinusoidProfile ParseSinusoidProfile(const std::string& name);

struct SinusoidParams {
    SinusoidProfile profile = SinusoidProfile::kProduct;
    // A (µm), > 0. 9 µm: a grey pattern spanning one 18 µm layer of C4's
    // printer, I = ½ sin sin + ½ (C4 Eq 3), gives A = τ/2 (an assumption: C4
    // states no amplitude for its smileys).
    double amplitude_um = 9.0;
    double wavelength_u_um = 150.0;  // λu along u (x of the local frame), > 0
    double wavelength_v_um = 50.0;   // λv along v, > 0; product profile only
    // Beckmann roughness of the facets (slope-space convolution), >= 0; both 0
    // (smooth facets, the product profile only) or both > 0.
    double alpha_u = 0.0;
    double alpha_v = 0.0;
    double eta = 1.5;    // relative refractive index, > 0
    double rho_d = 0.5;  // ρd of the subsurface term, [0, 1]
    // A dispersive, real-valued index instead of eta, as RidgedParams::ior.
    std::shared_ptr<const spectral::IorModel> ior;
};

class SinusoidSlopeTable;

class SinusoidBrdf final : public Brdf {
  public:
    static constexpr double kLobeProbability = 0.75;
    // The roughness table's cells per axis at most (InvalidArgument when a
    // roughness far below the slope amplitude would need more).
    static constexpr int kMaxTableCells = 1024;

    // InvalidArgument naming the parameter, its value and allowed range: A ≤ 0,
    // λ ≤ 0, α < 0, one α zero and the other not, α = 0 with the 1-D profile,
    // α too small for the table, η ≤ 0, ρd outside [0, 1], non-finite values,
    // an absorbing ior.
    explicit SinusoidBrdf(const SinusoidParams& params);

    std::string Describe() const override;
    double Eval(const Vec3& wi, const Vec3& wo, double wavelength_nm = 550.0) const override;
    std::optional<BrdfSample> Sample(const Vec3& wi, const std::array<double, 3>& u,
                                     double wavelength_nm = 550.0) const override;
    double Pdf(const Vec3& wi, const Vec3& wo, double wavelength_nm = 550.0) const override;

    const SinusoidParams& params() const { return params_; }
    // P(sx, sy): the density of the facets' slopes per unit horizontal area.
    double SlopeDensity(double sx, double sy) const;
    // D(ωm) = P(ωm.x/ωm.z, ωm.y/ωm.z)/ωm.z⁴; 0 for ωm.z ≤ 0.
    double D(const Vec3& wm) const;
    // G1 of one direction (ω.z > 0): the App. B product, or its u factor alone
    // for the 1-D profile; tabulated once (within 1e-5 of SinusoidG1_2D).
    double G1(const Vec3& w) const;
    // A facet normal drawn from D(ωm)(ωm·n), u in [0, 1)³.
    Vec3 SampleNormal(const std::array<double, 3>& u) const;

  private:
    double Eta(double wavelength_nm) const;
    double LobePdf(const Vec3& wi, const Vec3& wo) const;

    SinusoidParams params_;
    double slope_u_ = 0.0, slope_v_ = 0.0;             // au, av (av = 0 for the 1-D profile)
    std::shared_ptr<const SinusoidSlopeTable> table_;  // null when smooth
};

}  // namespace microscatter::brdf
