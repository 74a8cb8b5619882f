// The ridged BRDF of the thesis' C3 (Luongo et al., "Modeling the anisotropic
// reflectance of a surface with microstructure engineered to obtain visible
// contrast after rotation", ICCVW 2017): parallel ridges along u, each a
// right-angled sawtooth whose pitch facet is tilted by the ridge angle θr about
// u (pitch normal m in the n–v plane) and whose ridge wall is perpendicular to
// the pitch facet (C3 App. A: ridge length r = p tan θr for pitch length p).
//
// Frame: the local frame of brdf.h, z = n, x = u ALONG the ridges, y = v
// ACROSS. The pitch normal is m = (0, sin θr, cos θr): the pitch facets face +v
// and the ridge walls, standing at the low (+v) end of each pitch facet, shadow
// directions tilted from m further towards +v.
#pragma once

#include <memory>
#include <string>

#include "microscatter/brdf/brdf.h"

namespace microscatter::spectral {
class IorModel;
}

namespace microscatter::brdf {

struct RidgedParams {
    double theta_r_deg = 10.0;  // ridge angle θr, in (0°, 90°)
    double alpha_u = 0.1;       // Beckmann roughness along u_m = u, > 0
    double alpha_v = 0.1;       // Beckmann roughness along v_m, > 0
    double eta = 1.5;           // relative refractive index of the polymer, > 0
    double rho_d = 0.5;         // diffuse reflectance ρd of the subsurface term, in [0, 1]
    // A dispersive index (spectral::ParseIorSpec, e.g. "bk7"): when set, F_r
    // at each call's wavelength uses its real index and eta is not used. It
    // must be real-valued (a dielectric: the subsurface term needs one).
    std::shared_ptr<const spectral::IorModel> ior;
};

// The pitch normal m = (0, sin θr, cos θr) for a ridge angle θr in radians.
Vec3 RidgedPitchNormal(double theta_r_rad);

// C3 Eq 2/10, G1(ω, m): the fraction of the pitch facet's length visible from
// ω, using the projection ω_p = ω − (ω·u)u of ω onto the n–v plane and the
// signed angle θp from m to ω_p (positive towards +v, the ridge-wall side):
//   G1 = χ+(ω_p·m) [1 − min(1, tan θr tan θp)]   for θp > 0,
//   G1 = χ+(ω_p·m)                                for θp ≤ 0.
// The printed Eq 10 has |tan θr tan θp|, which would also shadow directions on
// the side of m where nothing occludes the facet; the one-sided form is what
// the construction of App. A (Fig. 10) gives, and what ray casting confirms.
// ω is any unit vector with ω.z > 0; θr in radians, in (0, π/2).
// No validation (hot path); RidgedBrdf validates its parameters.
double RidgedG1(const Vec3& w, double theta_r_rad);

// C3 Eq 6: f = f_r + f_ss with
//   f_r  = F_r(ωi·ωh) G D(ωh) / (4 |ωi·n| |ωo·n|),
//   f_ss = (ρd/π) (1 − F_r(ωi·ωh)) (1 − F_r(ωo·ωh)) G D(ωh) / (4 |ωi·n| |ωo·n|),
// G = G1(ωi) G1(ωo) (Eq 1, with Eq 2 about the pitch normal m), D the
// anisotropic Beckmann distribution of Eq 3 about m, F_r the unpolarised
// dielectric Fresnel reflectance (spectral::FresnelDielectric). Only the pitch
// facets are modelled, as in C3: the ridge walls carry no lobe. f is
// reciprocal (every factor is symmetric in ωi, ωo). The index is eta at every
// wavelength, or params.ior at the call's wavelength.
//
// Energy: D is normalised about m (∫ D(ωm)(ωm·m) dωm = 1, C3 Eq 3), so the
// pitch facets reflect as if they covered cos θr of the macro-surface's
// projected area; on the explicit sawtooth of App. A (walls ⊥ facets) they
// cover cos²θr, so the model's reflectance is 1/cos θr times the mesh's
// (+1.5 % at θr = 10°, +6.4 % at 20°; docs/tools/brdf.md, simulated_test.cpp).
//
// Sampling: with probability kLobeProbability a Beckmann normal about m
// (density D(ωm)(ωm·m)) mirrors ωi, otherwise a cosine-weighted direction. A
// mirrored direction below the horizon, or from a normal facing away from ωi,
// is lost (empty Sample), so Pdf integrates to 1 − P(lost) (0 for ωi near n,
// a few % at grazing ωi). Folding the lost mass back (z → −z) would make it
// integrate to 1 but brings the Jacobian's singularity at ωo = −ωi into the
// hemisphere, so it is not done.
class RidgedBrdf final : public Brdf {
  public:
    static constexpr double kLobeProbability = 0.75;

    // InvalidArgument (naming the parameter, its value and allowed range) for
    // θr outside (0°, 90°), α ≤ 0, η ≤ 0, ρd outside [0, 1], any non-finite
    // value, or an ior that is not real-valued.
    explicit RidgedBrdf(const RidgedParams& params);

    std::string Describe() const override;
    double Eval(const Vec3& wi, const Vec3& wo, double wavelength_nm = 550.0) const override;
    std::optional<BrdfSample> Sample(const Vec3& wi, const std::array<double, 3>& u,
                                     double wavelength_nm = 550.0) const override;
    double Pdf(const Vec3& wi, const Vec3& wo, double wavelength_nm = 550.0) const override;

    const RidgedParams& params() const { return params_; }
    const Vec3& pitch_normal() const { return m_; }
    // C3 Eq 3: anisotropic Beckmann D about m, in the frame (u_m = u,
    // v_m = m × u_m, m); normalised as ∫ D(ωm)(ωm·m) dωm = 1.
    double D(const Vec3& wm) const;

  private:
    double LobePdf(const Vec3& wi, const Vec3& wo) const;
    double Eta(double wavelength_nm) const;

    RidgedParams params_;
    double theta_r_rad_;
    Vec3 m_;   // pitch normal
    Vec3 vm_;  // v_m = m × u
};

}  // namespace microscatter::brdf
