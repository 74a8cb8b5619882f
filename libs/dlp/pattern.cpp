// Surface patterns (pattern.h).
#include "microscatter/dlp/pattern.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "microscatter/core/error.h"
#include "microscatter/microgeom/noise.h"
#include "text.h"

namespace microscatter::dlp {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Full voxels: coverage within round-off of 1.
constexpr float kFull = 1.0f - 1e-6f;

float At(const LayerRegion& r, int x, int y) {
    if (r.empty() || x < r.x0 || y < r.y0 || x >= r.x0 + r.width || y >= r.y0 + r.height) {
        return 0.0f;
    }
    return r.at(x - r.x0, y - r.y0);
}

}  // namespace

Pattern ParsePattern(std::string_view text) {
    Pattern p;
    if (text == "none" || text.empty()) return p;
    auto fail = [&](const char* why) {
        return InvalidArgument(fmt::format(
            "--pattern '{}': {} (expected sinusoid:λu,λv, noise:A=..,B=.., ridges:angle,pitch "
            "or none, optionally with ,depth=D and ,angle=DEG)",
            text, why));
    };
    const std::size_t colon = text.find(':');
    const std::string_view kind = text.substr(0, colon);
    if (colon == std::string_view::npos) throw fail("no parameters");
    const auto parts = detail::Split(text.substr(colon + 1), ',');
    std::vector<double> values;
    for (std::string_view part : parts) {
        const std::size_t eq = part.find('=');
        const std::string_view key =
            eq == std::string_view::npos ? "" : detail::Trim(part.substr(0, eq));
        const auto v =
            detail::ParseDouble(eq == std::string_view::npos ? part : part.substr(eq + 1));
        if (!v) throw fail("a parameter is not a number");
        if (key == "depth") {
            p.depth = *v;
        } else if (key == "angle") {
            p.angle_deg = *v;
        } else if (key == "seed") {
            if (*v < 0 || *v != std::floor(*v)) throw fail("seed must be a whole number ≥ 0");
            p.seed = static_cast<std::uint64_t>(*v);
        } else if (kind == "noise" && (key == "A" || key == "B")) {
            (key == "A" ? p.amplitude : p.frequency) = *v;
        } else if (key.empty()) {
            values.push_back(*v);
        } else {
            throw fail("unknown parameter name");
        }
    }
    auto take = [&](double& a, double& b) {
        if (values.size() == 2) {
            a = values[0];
            b = values[1];
        } else if (!values.empty()) {
            throw fail("expected two values");
        }
    };
    if (kind == "sinusoid") {
        p.kind = PatternKind::kSinusoid;
        take(p.wavelength_u_um, p.wavelength_v_um);
    } else if (kind == "noise") {
        p.kind = PatternKind::kNoise;
        take(p.amplitude, p.frequency);
    } else if (kind == "ridges") {
        p.kind = PatternKind::kRidges;
        take(p.ridge_angle_deg, p.ridge_pitch_um);
    } else {
        throw fail("unknown pattern");
    }
    return p;
}

void CheckPattern(const Pattern& p, double layer_um) {
    auto positive = [](double v, const char* what) {
        if (!(std::isfinite(v) && v > 0)) {
            throw InvalidArgument(fmt::format("pattern {} = {} must be finite and > 0", what, v));
        }
    };
    if (!(p.depth > 0 && p.depth <= 1)) {
        throw InvalidArgument(fmt::format(
            "pattern depth = {} is outside (0, 1]: a pattern cannot reach deeper than its layer",
            p.depth));
    }
    if (!std::isfinite(p.angle_deg)) throw InvalidArgument("pattern angle must be finite");
    switch (p.kind) {
        case PatternKind::kNone:
            break;
        case PatternKind::kSinusoid:
            positive(p.wavelength_u_um, "λu (µm)");
            positive(p.wavelength_v_um, "λv (µm)");
            break;
        case PatternKind::kNoise:
            positive(p.frequency, "B");
            if (!(std::isfinite(p.amplitude) && p.amplitude >= 0)) {
                throw InvalidArgument(
                    fmt::format("pattern A = {} must be finite and >= 0", p.amplitude));
            }
            break;
        case PatternKind::kRidges: {
            positive(p.ridge_pitch_um, "pitch (µm)");
            if (!(p.ridge_angle_deg > 0 && p.ridge_angle_deg < 90)) {
                throw InvalidArgument(
                    fmt::format("ridge angle = {}° is outside (0, 90)", p.ridge_angle_deg));
            }
            const double height = p.ridge_pitch_um * std::tan(p.ridge_angle_deg * kPi / 180);
            if (height * p.depth > layer_um * (1 + 1e-12)) {
                throw InvalidArgument(fmt::format(
                    "ridges of {}° at {} µm pitch are {:.4g} µm high (× depth {}): more than the "
                    "{} µm layer; use a smaller angle or pitch",
                    p.ridge_angle_deg, p.ridge_pitch_um, height, p.depth, layer_um));
            }
            break;
        }
    }
}

double PatternValue(const Pattern& p, double x, double y, double z, double layer_um) {
    const double a = p.angle_deg * kPi / 180;
    const double u = std::cos(a) * x + std::sin(a) * y;
    const double v = -std::sin(a) * x + std::cos(a) * y;
    switch (p.kind) {
        case PatternKind::kNone:
            return 1.0;
        case PatternKind::kSinusoid:  // C4 Eq 3
            return 0.5 * std::sin(2 * kPi * u / p.wavelength_u_um) *
                       std::sin(2 * kPi * v / p.wavelength_v_um) +
                   0.5;
        case PatternKind::kNoise: {  // C4 App. A, mapped as C4 does
            // One noise per seed; constructing it is cheap (a seed mix).
            const microgeom::SparseConvolutionNoise noise(p.seed);
            const double n =
                noise(p.frequency * x / 1000, p.frequency * y / 1000, p.frequency * z / 1000);
            return std::clamp(p.amplitude / 2 * n + 0.5, 0.0, 1.0);
        }
        case PatternKind::kRidges: {
            const double s = u - p.ridge_pitch_um * std::floor(u / p.ridge_pitch_um);
            return std::min(1.0, s * std::tan(p.ridge_angle_deg * kPi / 180) / layer_um);
        }
    }
    return 1.0;
}

void ApplyPattern(const Pattern& p, const PrinterProfile& printer, int index, LayerRegion& layer,
                  const LayerRegion& below, const LayerRegion& above) {
    if (p.kind == PatternKind::kNone || layer.empty()) return;
    const double pitch = printer.pixel_pitch_um, tau = printer.layer_um;
    const double z = (index + 0.5) * tau;
    for (int j = 0; j < layer.height; ++j) {
        const int y_image = layer.y0 + j;
        for (int i = 0; i < layer.width; ++i) {
            float& c = layer.gray[static_cast<std::size_t>(j) * layer.width + i];
            if (!(c > 0)) continue;
            const int x_image = layer.x0 + i;
            if (At(above, x_image, y_image) >= kFull) continue;  // not on the surface
            if (At(below, x_image, y_image) < kFull) continue;   // nothing cured to grow from
            // The pixel's centre on the build plane (undoing the image's
            // orientation and mirroring, slice.h).
            const int gx = printer.mirror_x ? printer.resolution_x - 1 - x_image : x_image;
            const int gy = printer.mirror_y ? y_image : printer.resolution_y - 1 - y_image;
            const double value = PatternValue(p, (gx + 0.5) * pitch, (gy + 0.5) * pitch, z, tau);
            c = static_cast<float>(c * (1.0 - p.depth * (1.0 - value)));
        }
    }
}

std::string DescribePattern(const Pattern& p) {
    std::string base;
    switch (p.kind) {
        case PatternKind::kNone:
            return "none";
        case PatternKind::kSinusoid:
            base = fmt::format("sinusoid:{},{}", p.wavelength_u_um, p.wavelength_v_um);
            break;
        case PatternKind::kNoise:
            base = fmt::format("noise:A={},B={}", p.amplitude, p.frequency);
            break;
        case PatternKind::kRidges:
            base = fmt::format("ridges:{},{}", p.ridge_angle_deg, p.ridge_pitch_um);
            break;
    }
    if (p.depth != 1.0) base += fmt::format(",depth={}", p.depth);
    if (p.angle_deg != 0.0) base += fmt::format(",angle={}", p.angle_deg);
    return base;
}

}  // namespace microscatter::dlp
