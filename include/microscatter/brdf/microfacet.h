// Microfacet BRDFs: anisotropic Beckmann and GGX (Trowbridge–Reitz)
// distributions with Smith masking–shadowing, and the Torrance–Sparrow
// reflection model built on them.
//
// Frame as in brdf.h: z = n, x = u (alpha_u is the roughness along x), y = v
// (alpha_v along y). A microfacet normal m and all directions are unit vectors
// in that frame. alpha is the RMS slope scale of the slope distribution
// (Walter et al. 2007, "Microfacet models for refraction through rough
// surfaces", EGSR; Heitz 2014, "Understanding the masking-shadowing function in
// microfacet-based BRDFs", JCGT 3(2)).
//
// Sampling (one Sample/Pdf pair, consistent with each other): visible normals
// for both, so Pdf(wi, wo) = G1(wi) D(h) / (4 cos θi) and no drawn normal
// faces away from wi.
//  - GGX: Heitz 2018, "Sampling the GGX distribution of visible normals",
//    JCGT 7(4).
//  - Beckmann: Heitz & d'Eon 2014, "Importance sampling microfacet-based BSDFs
//    using the distribution of visible normals", EGSR (the x slope by Newton–
//    bisection on its CDF, after pbrt-v3's BeckmannSample11, to 1e-11). It
//    replaces D(m)·cos θm sampling, which at α = 0.6, θi = 80° lost 43 % of
//    its samples to back-facing normals and mirror directions below the
//    horizon; visible normals lose 1.9 % there (microfacet_test.cpp).
//  In both, a drawn m whose mirror direction falls below the horizon is lost
//  (Sample returns empty), so ∫ Pdf dωo over the upper hemisphere is 1 minus
//  that lost mass (a few per cent for rough surfaces at grazing incidence).
#pragma once

#include <array>
#include <complex>
#include <memory>
#include <optional>
#include <string>

#include "microscatter/brdf/brdf.h"

namespace microscatter::spectral {
class IorModel;
}

namespace microscatter::brdf {

enum class MicrofacetModel { kBeckmann, kGgx };
// Smith G2: separable G1(wi)·G1(wo), or height-correlated 1/(1 + Λ(wi) + Λ(wo))
// (Heitz 2014, Eqs 98 and 99). Height-correlated >= separable everywhere.
enum class SmithMasking { kSeparable, kHeightCorrelated };

std::string ToString(MicrofacetModel model);
std::string ToString(SmithMasking masking);

class MicrofacetDistribution {
  public:
    // alpha_u, alpha_v finite and > 0, else InvalidArgument naming the
    // parameter and its value.
    MicrofacetDistribution(MicrofacetModel model, double alpha_u, double alpha_v);

    MicrofacetModel model() const { return model_; }
    double alpha_u() const { return alpha_u_; }
    double alpha_v() const { return alpha_v_; }

    // Normal distribution D(m) in 1/sr, normalised so ∫ D(m) cos θm dm = 1;
    // 0 for m.z <= 0. m need not be unit length (D of m/|m| is returned).
    double D(const Vec3& m) const;
    // Smith Λ(ω) for the direction's azimuthal alpha; 0 at ω = n.
    double Lambda(const Vec3& w) const;
    // Smith G1(ω) = 1/(1 + Λ(ω)) (Heitz 2014, Eq 43), without the local
    // χ+(ω·m) factor; 0 for w.z <= 0.
    double G1(const Vec3& w) const;
    double G2(const Vec3& wi, const Vec3& wo, SmithMasking masking) const;

    // Draws a microfacet normal for the incident direction wi (wi.z > 0), u in
    // [0, 1)², from the distribution of visible normals VisibleD (see above).
    Vec3 SampleNormal(const Vec3& wi, const std::array<double, 2>& u) const;
    // Density of SampleNormal per unit solid angle of m.
    double NormalPdf(const Vec3& wi, const Vec3& m) const;
    // Distribution of visible normals D_wi(m) = G1(wi) max(0, wi·m) D(m) / cos θi
    // (Heitz 2014, Eq 38), = NormalPdf.
    double VisibleD(const Vec3& wi, const Vec3& m) const;

  private:
    MicrofacetModel model_;
    double alpha_u_, alpha_v_;
};

// The Fresnel factor of the Torrance–Sparrow model, for light arriving from a
// medium of index 1 (air). The factories validate: InvalidArgument for a
// non-finite or non-positive n, a negative k or a null model.
class MicrofacetFresnel {
  public:
    enum class Kind { kNone, kDielectric, kConductor, kIorModel };
    // F = 1: a non-absorbing surface (white furnace tests).
    static MicrofacetFresnel None();
    // Real relative index eta = n_surface / n_air; spectral::FresnelDielectric.
    static MicrofacetFresnel Dielectric(double eta);
    // Complex index n + ik (k >= 0); spectral::FresnelReflectanceTransmittance.
    static MicrofacetFresnel Conductor(std::complex<double> n);
    // An index model evaluated at each call's wavelength_nm (real-valued models
    // take the dielectric path). Not null.
    static MicrofacetFresnel FromIor(std::shared_ptr<const spectral::IorModel> ior);

    Kind kind() const { return kind_; }
    // Unpolarised reflectance at the microfacet cosine cos_h in [0, 1].
    double Evaluate(double cos_h, double wavelength_nm) const;
    std::string Describe() const;

  private:
    Kind kind_ = Kind::kNone;
    std::complex<double> index_{1.0, 0.0};
    std::shared_ptr<const spectral::IorModel> ior_;
};

// Torrance–Sparrow reflection (Walter et al. 2007, Eq 20):
//   f_r(wi, wo) = D(h) G2(wi, wo) F(wi·h) / (4 cos θi cos θo),  h = (wi+wo)/|wi+wo|.
// Single scattering only: with F = 1 its albedo is <= 1, the deficit being
// the energy that multiple scattering would return.
class MicrofacetBrdf final : public Brdf {
  public:
    MicrofacetBrdf(MicrofacetDistribution distribution, SmithMasking masking,
                   MicrofacetFresnel fresnel = MicrofacetFresnel::None());

    const MicrofacetDistribution& distribution() const { return distribution_; }
    SmithMasking masking() const { return masking_; }
    const MicrofacetFresnel& fresnel() const { return fresnel_; }

    std::string Describe() const override;
    double Eval(const Vec3& wi, const Vec3& wo, double wavelength_nm = 550.0) const override;
    // u[2] is unused (one lobe).
    std::optional<BrdfSample> Sample(const Vec3& wi, const std::array<double, 3>& u,
                                     double wavelength_nm = 550.0) const override;
    double Pdf(const Vec3& wi, const Vec3& wo, double wavelength_nm = 550.0) const override;

  private:
    MicrofacetDistribution distribution_;
    SmithMasking masking_;
    MicrofacetFresnel fresnel_;
};

}  // namespace microscatter::brdf
