#include "microscatter/brdf/contrast.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "microscatter/brdf/model.h"
#include "microscatter/core/error.h"

namespace microscatter::brdf {
namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3 InTiltPlane(double angle_deg) {
    const double a = angle_deg * kPi / 180.0;
    return {0.0, std::sin(a), std::cos(a)};
}

void RequireList(const std::vector<double>& list, const char* field, std::size_t min_size) {
    if (list.size() < min_size) {
        throw InvalidArgument(fmt::format("contrast study: {} needs at least {} value{}, got {}",
                                          field, min_size, min_size == 1 ? "" : "s", list.size()));
    }
    for (double v : list) {
        if (!std::isfinite(v)) {
            throw InvalidArgument(fmt::format("contrast study: {} holds {}", field, v));
        }
    }
}

// Camera and light directions for the tilt θc (contrast.h).
std::pair<Vec3, Vec3> RigDirections(const ContrastStudyOptions& o, double tilt_deg) {
    if (o.tilt_plane == TiltPlane::kAlong) {
        return {InTiltPlane(tilt_deg), InTiltPlane(tilt_deg + o.theta_l_deg)};
    }
    const double t = tilt_deg * kPi / 180.0, l = o.theta_l_deg * kPi / 180.0;
    const Vec3 camera{std::sin(t), 0.0, std::cos(t)};
    return {camera, {std::cos(l) * camera.x, std::sin(l), std::cos(l) * camera.z}};
}

// Index of the largest entry (the first of equals).
std::size_t ArgMax(const std::vector<double>& v) {
    return static_cast<std::size_t>(std::max_element(v.begin(), v.end()) - v.begin());
}

}  // namespace

RidgedParams DefaultContrastSurface() {
    RidgedParams p;
    p.alpha_u = p.alpha_v = 0.05;
    p.eta = 1.5;
    p.rho_d = 0.5;
    return p;
}

void ValidateContrastStudy(const ContrastStudyOptions& o) {
    if (!std::isfinite(o.theta_l_deg) || o.theta_l_deg < 0.0 || o.theta_l_deg >= 90.0) {
        throw InvalidArgument(
            fmt::format("contrast study: theta_l = {} deg is outside the allowed range [0, 90)",
                        o.theta_l_deg));
    }
    RequireList(o.camera_tilts_deg, "camera tilts", 1);
    RequireList(o.rotations_deg, "rotations", 2);
    RequireList(o.ridge_angles_deg, "ridge angles", 1);
    for (double c : o.camera_tilts_deg) {
        const double light = o.tilt_plane == TiltPlane::kAlong ? c + o.theta_l_deg : 0.0;
        if (std::abs(c) >= 90.0 || std::abs(light) >= 90.0) {
            throw InvalidArgument(fmt::format(
                "contrast study: camera tilt {} deg puts the camera or the light (at {} deg) "
                "below the horizon; allowed |theta_c| < 90 (and |theta_c + theta_l| < 90 when the "
                "rig tilts along the light's plane)",
                c, c + o.theta_l_deg));
        }
    }
    if (!std::isfinite(o.wavelength_nm) || o.wavelength_nm <= 0.0) {
        throw InvalidArgument(
            fmt::format("contrast study: wavelength = {} nm is outside the allowed range (0, inf)",
                        o.wavelength_nm));
    }
    for (double r : o.ridge_angles_deg) {
        RidgedParams p = o.surface;
        p.theta_r_deg = r;
        RidgedBrdf check(p);  // throws naming the parameter
    }
}

ContrastStudyResult RunContrastStudy(const ContrastStudyOptions& options) {
    ValidateContrastStudy(options);
    ContrastStudyResult r;
    r.options = options;
    const auto& tilts = options.camera_tilts_deg;
    const auto& rotations = options.rotations_deg;
    const auto& ridges = options.ridge_angles_deg;
    const std::size_t pairs = rotations.size() - 1;
    for (std::size_t p = 0; p < pairs; ++p) {
        r.pair_names.push_back(fmt::format("{}-{}", rotations[p], rotations[p + 1]));
    }
    // C3 §4: H = k·f(ωl, ωc)·cos θl,n for every configuration.
    r.exposure.assign(ridges.size(), std::vector<std::vector<double>>(
                                         tilts.size(), std::vector<double>(rotations.size())));
    for (std::size_t ir = 0; ir < ridges.size(); ++ir) {
        RidgedParams p = options.surface;
        p.theta_r_deg = ridges[ir];
        const RidgedBrdf brdf(p);
        for (std::size_t ic = 0; ic < tilts.size(); ++ic) {
            const auto [camera, light] = RigDirections(options, tilts[ic]);
            for (std::size_t is = 0; is < rotations.size(); ++is) {
                const double f =
                    brdf.Eval(WorldToLocal(light, rotations[is]),
                              WorldToLocal(camera, rotations[is]), options.wavelength_nm);
                r.exposure[ir][ic][is] = f * light.z;
                r.max_exposure = std::max(r.max_exposure, f * light.z);
            }
        }
    }
    const double scale = r.max_exposure > 0.0 ? 1.0 / r.max_exposure : 0.0;
    r.contrast.assign(ridges.size(),
                      std::vector<std::vector<double>>(tilts.size(), std::vector<double>(pairs)));
    r.mean_by_tilt.assign(tilts.size(), 0.0);
    r.mean_by_ridge.assign(ridges.size(), 0.0);
    r.mean_by_pair.assign(pairs, 0.0);
    for (std::size_t ir = 0; ir < ridges.size(); ++ir) {
        for (std::size_t ic = 0; ic < tilts.size(); ++ic) {
            auto& h = r.exposure[ir][ic];
            for (double& v : h) v *= scale;
            for (std::size_t p = 0; p < pairs; ++p) {
                const double c = std::abs(h[p] - h[p + 1]);
                r.contrast[ir][ic][p] = c;
                r.mean_by_tilt[ic] += c / double(ridges.size() * pairs);
                r.mean_by_ridge[ir] += c / double(tilts.size() * pairs);
                r.mean_by_pair[p] += c / double(ridges.size() * tilts.size());
            }
        }
    }
    const std::size_t zero_tilt =
        static_cast<std::size_t>(std::find(tilts.begin(), tilts.end(), 0.0) - tilts.begin());
    r.highest_at_zero_tilt = zero_tilt < tilts.size() && ArgMax(r.mean_by_tilt) == zero_tilt;
    const std::size_t smallest =
        static_cast<std::size_t>(std::min_element(ridges.begin(), ridges.end()) - ridges.begin());
    r.highest_at_smallest_ridge = ArgMax(r.mean_by_ridge) == smallest;
    r.first_pair_stronger = pairs >= 2 && r.mean_by_pair[0] > r.mean_by_pair[1];
    return r;
}

void ValidateOrientationContrast(const OrientationContrastOptions& o) {
    auto angle = [](double v, const char* field) {
        if (!std::isfinite(v) || v < 0.0 || v >= 90.0) {
            throw InvalidArgument(fmt::format(
                "orientation contrast: {} = {} deg is outside the allowed range [0, 90)", field,
                v));
        }
    };
    angle(o.camera_theta_deg, "camera_theta");
    angle(o.light_theta_deg, "light_theta");
    if (!std::isfinite(o.camera_phi_deg)) {
        throw InvalidArgument(fmt::format("orientation contrast: camera_phi = {} deg is not finite",
                                          o.camera_phi_deg));
    }
    RequireList(o.light_azimuths_deg, "light azimuths", 1);
    if (!std::isfinite(o.wavelength_nm) || o.wavelength_nm <= 0.0) {
        throw InvalidArgument(fmt::format(
            "orientation contrast: wavelength = {} nm is outside the allowed range (0, inf)",
            o.wavelength_nm));
    }
}

// C4 §5, Fig. 14: exposures of the two orientations of one pattern.
OrientationContrastResult RunOrientationContrast(const Brdf& brdf,
                                                 const OrientationContrastOptions& options) {
    ValidateOrientationContrast(options);
    auto direction = [](double theta_deg, double phi_deg) {
        const double t = theta_deg * kPi / 180.0, p = phi_deg * kPi / 180.0;
        return Vec3{std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
    };
    OrientationContrastResult r;
    r.options = options;
    r.model = brdf.Describe();
    const Vec3 camera = direction(options.camera_theta_deg, options.camera_phi_deg);
    for (double phi_l : options.light_azimuths_deg) {
        const Vec3 light = direction(options.light_theta_deg, phi_l);
        double h[2];
        for (int k = 0; k < 2; ++k) {
            const double phi_s = 90.0 * k;
            h[k] = brdf.Eval(WorldToLocal(light, phi_s), WorldToLocal(camera, phi_s),
                             options.wavelength_nm) *
                   light.z;
        }
        r.exposure_0.push_back(h[0]);
        r.exposure_90.push_back(h[1]);
        r.max_exposure = std::max({r.max_exposure, h[0], h[1]});
    }
    const double scale = r.max_exposure > 0.0 ? 1.0 / r.max_exposure : 0.0;
    for (std::size_t i = 0; i < r.exposure_0.size(); ++i) {
        r.contrast.push_back(std::abs(r.exposure_0[i] - r.exposure_90[i]) * scale);
        r.mean_contrast += r.contrast.back() / double(r.exposure_0.size());
        r.peak_contrast = std::max(r.peak_contrast, r.contrast.back());
    }
    return r;
}

}  // namespace microscatter::brdf
