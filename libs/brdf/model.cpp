#include "microscatter/brdf/model.h"

#include <fmt/format.h>

#include <cmath>

#include "microscatter/brdf/microfacet.h"
#include "microscatter/brdf/ridged.h"
#include "microscatter/brdf/sinusoid.h"
#include "microscatter/core/error.h"

namespace microscatter::brdf {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

const std::vector<std::string>& ModelNames() {
    static const std::vector<std::string> names = {"ridged", "sinusoid", "beckmann", "ggx"};
    return names;
}

std::unique_ptr<Brdf> MakeModel(const ModelOptions& options) {
    if (options.model == "ridged") {
        RidgedParams p;
        p.theta_r_deg = options.theta_r_deg;
        p.alpha_u = options.alpha_u;
        p.alpha_v = options.alpha_v;
        p.eta = options.eta;
        p.rho_d = options.rho_d;
        p.ior = options.ior;
        return std::make_unique<RidgedBrdf>(p);
    }
    if (options.model == "sinusoid") {
        SinusoidParams p;
        p.profile = ParseSinusoidProfile(options.profile);
        p.amplitude_um = options.amplitude_um;
        p.wavelength_u_um = options.wavelength_u_um;
        p.wavelength_v_um = options.wavelength_v_um;
        p.alpha_u = options.alpha_u;
        p.alpha_v = options.alpha_v;
        p.eta = options.eta;
        p.rho_d = options.rho_d;
        p.ior = options.ior;
        return std::make_unique<SinusoidBrdf>(p);
    }
    if (options.model == "beckmann" || options.model == "ggx") {
        const MicrofacetModel kind =
            options.model == "ggx" ? MicrofacetModel::kGgx : MicrofacetModel::kBeckmann;
        return std::make_unique<MicrofacetBrdf>(
            MicrofacetDistribution(kind, options.alpha_u, options.alpha_v),
            SmithMasking::kHeightCorrelated,
            options.ior ? MicrofacetFresnel::FromIor(options.ior)
                        : MicrofacetFresnel::Dielectric(options.eta));
    }
    throw InvalidArgument(fmt::format("unknown model '{}': allowed {}", options.model,
                                      fmt::join(ModelNames(), ", ")));
}

Vec3 WorldToLocal(const Vec3& w, double phi_s_deg) {
    const double c = std::cos(phi_s_deg * kPi / 180.0), s = std::sin(phi_s_deg * kPi / 180.0);
    return {c * w.x + s * w.y, -s * w.x + c * w.y, w.z};
}

Vec3 LocalToWorld(const Vec3& w, double phi_s_deg) {
    const double c = std::cos(phi_s_deg * kPi / 180.0), s = std::sin(phi_s_deg * kPi / 180.0);
    return {c * w.x - s * w.y, s * w.x + c * w.y, w.z};
}

}  // namespace microscatter::brdf
