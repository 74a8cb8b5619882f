// Analytic BRDFs: one interface for every model, in the surface's local frame
// (z = n the macro normal; x = u along the ridges or the first anisotropy
// axis; y = v across). Directions point away from the surface and are unit
// vectors; both must lie in the upper hemisphere (z > 0), else f = 0.
//
// Eval returns f_r in 1/sr WITHOUT the cosine factor; Sample's weight is
// f_r·cos θo / pdf (the cosine included), as pbrt-v4's BSDF::Sample_f does
// with its |cos| term folded in.
#pragma once

#include <array>
#include <optional>
#include <string>

namespace microscatter::brdf {

struct Vec3 {
    double x = 0.0, y = 0.0, z = 1.0;
};

struct BrdfSample {
    Vec3 wo;
    double pdf = 0.0;     // per unit solid angle
    double weight = 0.0;  // Eval(wi, wo)·cos θo / pdf
};

class Brdf {
  public:
    virtual ~Brdf() = default;
    // A one-line description with the parameters ("ggx(alpha_u=0.1, alpha_v=0.2, ...)").
    virtual std::string Describe() const = 0;
    // f_r(wi, wo) in 1/sr, without the cosine.
    virtual double Eval(const Vec3& wi, const Vec3& wo, double wavelength_nm = 550.0) const = 0;
    // Draws wo for wi; u in [0, 1)³ (the third number picks a lobe where a
    // model has several). Empty when the sample is lost (below the horizon).
    virtual std::optional<BrdfSample> Sample(const Vec3& wi, const std::array<double, 3>& u,
                                             double wavelength_nm = 550.0) const = 0;
    // Density of Sample per unit solid angle.
    virtual double Pdf(const Vec3& wi, const Vec3& wo, double wavelength_nm = 550.0) const = 0;
};

}  // namespace microscatter::brdf
