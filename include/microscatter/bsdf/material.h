// The material of a microgeometry surface: the surface is an interface whose
// normals point into the incident medium (outside, default vacuum) and whose
// other side is the material (C5 §3.2: smooth microfacets).
#pragma once

#include <complex>
#include <memory>
#include <string>
#include <string_view>

#include "microscatter/spectral/ior.h"

namespace microscatter::bsdf {

enum class MaterialKind {
    kDielectric,  // reflects with probability F_r, refracts with 1 - F_r
    kConductor,   // reflects with weight F_r of the complex index
    kMirror,      // reflects with a constant reflectance R (for comparisons)
};

class Material {
  public:
    // From a command-line spec:
    //   dielectric:1.5, dielectric:bk7, dielectric:water, dielectric:sellmeier:...
    //   conductor:1.2+7.1i, conductor:gold (any spectral::ParseIorSpec metal or n,k)
    //   mirror:0.7 (R in [0, 1])
    // optionally followed by "@outside" naming the incident medium's index
    // ("dielectric:1.5@1.33" for a glass in water; default 1 = vacuum).
    // InvalidArgument naming the spec, the part and the allowed values.
    static Material Parse(std::string_view spec);
    static Material Dielectric(std::shared_ptr<const spectral::IorModel> inside,
                               std::shared_ptr<const spectral::IorModel> outside = nullptr);
    static Material Conductor(std::shared_ptr<const spectral::IorModel> inside,
                              std::shared_ptr<const spectral::IorModel> outside = nullptr);
    static Material Mirror(double reflectance);

    MaterialKind kind() const { return kind_; }
    const std::string& spec() const { return spec_; }
    // Whether the result is the same at every wavelength (then one is traced).
    bool wavelength_independent() const;
    // Index inside (the material) and outside at a wavelength.
    std::complex<double> InsideIndex(double wavelength_nm) const;
    double OutsideIndex(double wavelength_nm) const;
    double mirror_reflectance() const { return mirror_reflectance_; }
    // Whether every wavelength in [min_nm, max_nm] lies in the IOR models'
    // domains; InvalidArgument naming the model and its domain otherwise.
    void CheckWavelengths(double min_nm, double max_nm) const;
    // One line for reports: "dielectric N-BK7 (Schott Sellmeier) in vacuum".
    std::string Describe() const;

  private:
    Material() = default;
    MaterialKind kind_ = MaterialKind::kMirror;
    std::shared_ptr<const spectral::IorModel> inside_;
    std::shared_ptr<const spectral::IorModel> outside_;
    double mirror_reflectance_ = 1.0;
    std::string spec_;
};

}  // namespace microscatter::bsdf
