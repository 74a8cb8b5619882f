// Building a model by name, for tools and studies that let the user pick one:
// "ridged" (C3, ridged.h), "sinusoid" (C4 App. B, sinusoid.h), "beckmann" and
// "ggx" (Torrance–Sparrow with height-correlated Smith masking and dielectric
// Fresnel, microfacet.h).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "microscatter/brdf/brdf.h"

namespace microscatter::spectral {
class IorModel;
}

namespace microscatter::brdf {

struct ModelOptions {
    std::string model = "ridged";  // "ridged", "sinusoid", "beckmann", "ggx"
    double theta_r_deg = 10.0;     // ridged only: ridge angle, (0, 90)
    // Roughness along u (x of the local frame) and v, > 0 (sinusoid: >= 0,
    // both 0 for smooth facets).
    double alpha_u = 0.1;
    double alpha_v = 0.1;
    double eta = 1.5;    // relative refractive index, > 0
    double rho_d = 0.2;  // ridged and sinusoid: diffuse reflectance of C3 Eq 6, [0, 1]
    // sinusoid only (SinusoidParams): "product" or "1d", A and λu, λv in µm.
    std::string profile = "product";
    double amplitude_um = 9.0;
    double wavelength_u_um = 150.0;
    double wavelength_v_um = 50.0;
    // A dispersive index instead of eta (spectral::ParseIorSpec: "bk7",
    // "water", "cauchy:...", a metal for beckmann/ggx); null: eta.
    std::shared_ptr<const spectral::IorModel> ior;
};

// The names MakeModel accepts.
const std::vector<std::string>& ModelNames();

// The model, validated by its constructor (InvalidArgument naming the
// parameter, its value and range); InvalidArgument listing ModelNames() for an
// unknown name.
std::unique_ptr<Brdf> MakeModel(const ModelOptions& options);

// The rotation of a sample about n by phi_s (degrees): the model's local u axis
// lies at azimuth phi_s in the world frame, v at phi_s + 90°. WorldToLocal
// takes a world direction into the model's frame; LocalToWorld is its inverse.
Vec3 WorldToLocal(const Vec3& w, double phi_s_deg);
Vec3 LocalToWorld(const Vec3& w, double phi_s_deg);

}  // namespace microscatter::brdf
