// The MERL BRDF binary (merl.h, docs/formats/merl.md).
#include "microscatter/bsdf/merl.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "displaced.h"
#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "microscatter/spectral/colour.h"
#include "microscatter/spectral/spectrum.h"

namespace microscatter::bsdf {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kHeaderBytes = 3 * sizeof(std::int32_t);
constexpr std::size_t kFileBytes = kHeaderBytes + 3 * MerlBrdf::kCount * sizeof(double);

Direction Normalised(double x, double y, double z) {
    const double n = std::sqrt(x * x + y * y + z * z);
    return {x / n, y / n, z / n};
}

// Rotation of v about the unit axis a by angle t (Rodrigues).
Direction Rotate(const Direction& v, const Direction& a, double t) {
    const double c = std::cos(t), s = std::sin(t);
    const double dot = v.x * a.x + v.y * a.y + v.z * a.z;
    const Direction cross{a.y * v.z - a.z * v.y, a.z * v.x - a.x * v.z, a.x * v.y - a.y * v.x};
    return {v.x * c + cross.x * s + a.x * dot * (1 - c),
            v.y * c + cross.y * s + a.y * dot * (1 - c),
            v.z * c + cross.z * s + a.z * dot * (1 - c)};
}

// 3 × N, row-major: linear sRGB per wavelength, each standing for its band
// (as the slice pictures colour it); empty for a grey table.
std::vector<double> SrgbWeights(const BsdfTable& table, bool grey) {
    if (grey) return {};
    const std::vector<double>& w = table.wavelengths_nm;
    return spectral::SpectralToLinearSrgbMatrix(spectral::SpectralSampling::FromWavelengths(
                                                    w, std::min(spectral::kVisibleMinNm, w.front()),
                                                    std::max(spectral::kVisibleMaxNm, w.back())))
        .row_major();
}

}  // namespace

void CheckMerlExportable(const BsdfTable& table) {
    std::vector<double> phis;
    for (const IncidentDirection& d : table.incident) {
        if (d.from_below || d.theta_deg == 0.0) continue;
        if (std::none_of(phis.begin(), phis.end(),
                         [&](double p) { return std::abs(p - d.phi_deg) < 1e-9; })) {
            phis.push_back(d.phi_deg);
        }
    }
    const bool any_above = std::any_of(table.incident.begin(), table.incident.end(),
                                       [](const IncidentDirection& d) { return !d.from_below; });
    if (!any_above) {
        throw InvalidArgument(
            "MERL export: the table has no light from above; MERL holds front reflection only: "
            "run bsdfgen run --side above (or both)");
    }
    if (phis.size() > 1) {
        throw InvalidArgument(fmt::format(
            "MERL export: the table's incident directions from above lie at {} azimuths; MERL "
            "holds isotropic reflection only, and this table may be anisotropic: for an "
            "isotropic surface run bsdfgen run --theta-i 0,10,...,80 --phi-i 0 (one azimuth), or "
            "export this table with --format rgl or radiance-klems",
            phis.size()));
    }
}

std::size_t MerlBrdf::Index(const Direction& wi, const Direction& wo) {
    const Direction h = Normalised(wi.x + wo.x, wi.y + wo.y, wi.z + wo.z);
    const double theta_h = std::acos(std::clamp(h.z, -1.0, 1.0));
    const double phi_h = std::atan2(h.y, h.x);
    const Direction d = Rotate(Rotate(wi, {0, 0, 1}, -phi_h), {0, 1, 0}, -theta_h);
    const double theta_d = std::acos(std::clamp(d.z, -1.0, 1.0));
    double phi_d = std::atan2(d.y, d.x);
    // BRDFRead.cpp: θh bins are square-root spaced, θd linear, φd over [0, π)
    // by reciprocity.
    int ih = 0;
    if (theta_h > 0.0) {
        ih = int(std::sqrt(theta_h / (kPi / 2) * kThetaH * kThetaH));
        ih = std::clamp(ih, 0, kThetaH - 1);
    }
    const int id = std::clamp(int(theta_d / (kPi / 2) * kThetaD), 0, kThetaD - 1);
    if (phi_d < 0.0) phi_d += kPi;
    const int ip = std::clamp(int(phi_d / kPi * kPhiD), 0, kPhiD - 1);
    return std::size_t(ip) + std::size_t(id) * kPhiD + std::size_t(ih) * kPhiD * kThetaD;
}

MerlBrdf MerlBrdf::FromTable(const TabulatedBsdf& bsdf) {
    const BsdfTable& table = bsdf.table();
    CheckMerlExportable(table);
    const std::vector<double>& wavelengths = table.wavelengths_nm;
    const bool grey = table.metadata.achromatic || wavelengths.size() == 1;
    const std::vector<double> weights = SrgbWeights(table, grey);
    // The colour of the table's f for one pair (both above the horizon).
    // Between the slices by displacement (displaced.h).
    const DisplacedEval displaced(bsdf, false);
    // The colour of a pair (both above the horizon).
    auto colour = [&](const Direction& wi, const Direction& wo, std::vector<double>& f) {
        if (grey) {
            const double v = displaced(wi, wo, wavelengths.front());
            return std::array<double, 3>{v, v, v};
        }
        for (std::size_t l = 0; l < wavelengths.size(); ++l)
            f[l] = displaced(wi, wo, wavelengths[l]);
        std::array<double, 3> rgb{};
        for (int c = 0; c < 3; ++c) {
            for (std::size_t w = 0; w < f.size(); ++w) rgb[c] += weights[c * f.size() + w] * f[w];
        }
        return rgb;
    };
    // The pair at bin coordinates (fractional indices) (a, b, c).
    auto pair = [](double a, double b, double c, Direction* wi, Direction* wo) {
        const double u = a / kThetaH;
        const double theta_h = u * u * kPi / 2;
        const double theta_d = b / kThetaD * kPi / 2, phi_d = c / kPhiD * kPi;
        const Direction h{std::sin(theta_h), 0.0, std::cos(theta_h)};
        const Direction d{std::sin(theta_d) * std::cos(phi_d), std::sin(theta_d) * std::sin(phi_d),
                          std::cos(theta_d)};
        *wi = Rotate(d, {0, 1, 0}, theta_h);
        const double dot = wi->x * h.x + wi->y * h.y + wi->z * h.z;
        *wo = {2 * dot * h.x - wi->x, 2 * dot * h.y - wi->y, 2 * dot * h.z - wi->z};
        return wi->z > 0.0 && wo->z > 0.0;
    };
    MerlBrdf out;
    out.values_.assign(3 * kCount, -1.0);
    tbb::parallel_for(0, kThetaH, [&](int ih) {
        std::vector<double> f(wavelengths.size());
        Direction wi, wo;
        for (int id = 0; id < kThetaD; ++id) {
            for (int ip = 0; ip < kPhiD; ++ip) {
                std::array<double, 3> rgb{};
                if (pair(ih + 0.5, id + 0.5, ip + 0.5, &wi, &wo)) {
                    rgb = colour(wi, wo, f);
                } else {
                    // The centre lies below the horizon, but a lookup may
                    // still land in this bin from above it: the mean over
                    // the bin's valid part (3 × 3 × 3 points), or invalid
                    // (−1) when none is.
                    int valid = 0;
                    for (int k = 0; k < 27; ++k) {
                        if (!pair(ih + (k % 3 + 0.5) / 3, id + (k / 3 % 3 + 0.5) / 3,
                                  ip + (k / 9 + 0.5) / 3, &wi, &wo)) {
                            continue;
                        }
                        const auto c = colour(wi, wo, f);
                        for (int ch = 0; ch < 3; ++ch) rgb[ch] += c[ch];
                        ++valid;
                    }
                    if (valid == 0) continue;  // stays −1: invalid
                    for (double& c : rgb) c /= valid;
                }
                const std::size_t index =
                    std::size_t(ip) + std::size_t(id) * kPhiD + std::size_t(ih) * kPhiD * kThetaD;
                // Out-of-gamut colours may have a negative channel; the format
                // reads negative as invalid, so clamp to 0.
                for (int c = 0; c < 3; ++c) {
                    out.values_[c * kCount + index] = std::max(0.0, rgb[c]) / kScale[c];
                }
            }
        }
    });
    return out;
}

MerlBrdf MerlBrdf::Read(const std::string& path) {
    const std::string bytes = ReadFileToString(path);
    if (bytes.size() < kHeaderBytes) {
        throw DataError(fmt::format(
            "{}: not a MERL BRDF: {} bytes, shorter than its 12-byte header", path, bytes.size()));
    }
    std::int32_t dims[3];
    std::memcpy(dims, bytes.data(), sizeof(dims));
    if (dims[0] != kThetaH || dims[1] != kThetaD || dims[2] != kPhiD) {
        throw DataError(fmt::format(
            "{}: not a MERL BRDF: dimensions {} x {} x {}, the format's are 90 x 90 x 180", path,
            dims[0], dims[1], dims[2]));
    }
    if (bytes.size() != kFileBytes) {
        throw DataError(fmt::format(
            "{}: MERL BRDF of {} bytes, {} expected (12-byte header and "
            "three planes of 90 x 90 x 180 doubles){}",
            path, bytes.size(), kFileBytes, bytes.size() < kFileBytes ? ": truncated" : ""));
    }
    MerlBrdf out;
    out.values_.resize(3 * kCount);
    std::memcpy(out.values_.data(), bytes.data() + kHeaderBytes, 3 * kCount * sizeof(double));
    for (std::size_t i = 0; i < out.values_.size(); ++i) {
        if (!std::isfinite(out.values_[i])) {
            throw DataError(fmt::format("{}: MERL BRDF value {} (plane {}) is not finite", path,
                                        i % kCount, "RGB"[i / kCount]));
        }
    }
    return out;
}

void MerlBrdf::Write(const std::string& path) const {
    std::string bytes(kFileBytes, '\0');
    const std::int32_t dims[3] = {kThetaH, kThetaD, kPhiD};
    std::memcpy(bytes.data(), dims, sizeof(dims));
    std::memcpy(bytes.data() + kHeaderBytes, values_.data(), values_.size() * sizeof(double));
    WriteFileAtomically(path, bytes);
}

std::array<double, 3> MerlBrdf::Eval(const Direction& wi, const Direction& wo) const {
    if (wi.z <= 0.0 || wo.z <= 0.0) return {0.0, 0.0, 0.0};
    const std::size_t index = Index(wi, wo);
    std::array<double, 3> out{};
    for (int c = 0; c < 3; ++c) out[c] = std::max(0.0, values_[c * kCount + index] * kScale[c]);
    return out;
}

std::array<double, 3> MerlBrdf::Hemispherical(double theta_i_deg, int steps) const {
    // Over the half vector h, in the format's own θh spacing (θh = u²·π/2,
    // midpoints in u), so that the specular peak is resolved as finely as
    // the file holds it: dωo = 4 (wi·h) dωh, dωh = sin θh dθh dφh.
    const double ti = theta_i_deg * kPi / 180.0;
    const Direction wi{std::sin(ti), 0.0, std::cos(ti)};
    std::array<double, 3> sum{};
    const int n_u = std::max(1, steps), n_phi = 4 * n_u;
    for (int a = 0; a < n_u; ++a) {
        const double u = (a + 0.5) / n_u;
        const double theta_h = u * u * kPi / 2;
        const double d_theta = u * kPi / n_u;  // dθh/du · du
        for (int b = 0; b < n_phi; ++b) {
            const double phi = 2 * kPi * (b + 0.5) / n_phi;
            const Direction h{std::sin(theta_h) * std::cos(phi), std::sin(theta_h) * std::sin(phi),
                              std::cos(theta_h)};
            const double dot = wi.x * h.x + wi.y * h.y + wi.z * h.z;
            if (dot <= 0.0) continue;
            const Direction wo{2 * dot * h.x - wi.x, 2 * dot * h.y - wi.y, 2 * dot * h.z - wi.z};
            if (wo.z <= 0.0) continue;
            const double weight = wo.z * 4 * dot * std::sin(theta_h) * d_theta * (2 * kPi / n_phi);
            const std::array<double, 3> f = Eval(wi, wo);
            for (int c = 0; c < 3; ++c) sum[c] += f[c] * weight;
        }
    }
    return sum;
}

std::vector<MerlBrdf::EnergyCheck> MerlBrdf::CompareEnergy(const TabulatedBsdf& bsdf,
                                                           int steps) const {
    const BsdfTable& table = bsdf.table();
    const std::vector<double>& wavelengths = table.wavelengths_nm;
    const bool grey = table.metadata.achromatic || wavelengths.size() == 1;
    const std::vector<double> weights = SrgbWeights(table, grey);
    std::vector<EnergyCheck> out;
    for (std::size_t k = 0; k < table.incident.size(); ++k) {
        const IncidentDirection& d = table.incident[k];
        if (d.from_below) continue;
        std::array<double, 3> want{};
        for (std::size_t w = 0; w < wavelengths.size(); ++w) {
            const Slice& s = table.At(k, w);
            const double e = s.energy.reflected() * s.normalisation_factor;
            for (int c = 0; c < 3; ++c) {
                want[c] += grey ? (w == 0 ? e : 0.0) : weights[c * wavelengths.size() + w] * e;
            }
        }
        const std::array<double, 3> got = Hemispherical(d.theta_deg, steps);
        // Luminance (Rec. 709 / sRGB weights), as the eye and most comparisons see it.
        auto luminance = [](const std::array<double, 3>& c) {
            return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        };
        out.push_back({d.theta_deg, luminance(want), luminance(got)});
    }
    return out;
}

std::string MerlBrdf::Describe() const {
    std::size_t valid = 0;
    for (std::size_t i = 0; i < kCount; ++i) valid += values_[i] >= 0.0;
    std::string out = fmt::format(
        "MERL BRDF binary: isotropic RGB reflection, 90 x 90 x 180 bins (theta_h, theta_d, "
        "phi_d), {} of {} valid\n  hemispherical reflectance (R, G, B) through the published "
        "lookup:\n",
        valid, kCount);
    for (double t : {0.0, 30.0, 60.0, 80.0}) {
        const auto h = Hemispherical(t, 360);
        out += fmt::format("    theta_i {:>4.0f} deg: {:.4f} {:.4f} {:.4f}\n", t, h[0], h[1], h[2]);
    }
    return out;
}

}  // namespace microscatter::bsdf
