// The cure curve and quantisation (cure.h).
#include "microscatter/dlp/cure.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "microscatter/core/error.h"
#include "text.h"

namespace microscatter::dlp {

namespace {

// Coverage this close to 1 is a full voxel up to round-off: its intensity
// differs from 1's by less than 2e-6 (the inverse curve's slope is about
// τ/β ≈ 1.8), far below half a level at 8 bits (1/510).
constexpr float kFullCoverage = 1.0f - 1e-6f;

}  // namespace

void CheckCureCurve(const CureCurve& c) {
    if (!(std::isfinite(c.alpha_um) && std::isfinite(c.gamma) && std::isfinite(c.beta_um) &&
          c.beta_um > 0)) {
        throw InvalidArgument(fmt::format(
            "cure curve alpha = {} µm, beta = {} µm, gamma = {}: all must be finite and beta > 0",
            c.alpha_um, c.beta_um, c.gamma));
    }
}

// C4 Eq 1.
double CuredFraction(const CureCurve& c, double intensity, double layer_um) {
    if (!(intensity - c.gamma > 0)) return 0.0;
    const double height_um = c.alpha_um + c.beta_um * std::log(intensity - c.gamma);
    return std::clamp(height_um / layer_um, 0.0, 1.0);
}

// C4 Eq 2.
double CureIntensity(const CureCurve& c, double fraction, double layer_um) {
    if (!(fraction > 0)) return 0.0;
    const double i = std::exp((layer_um * fraction - c.alpha_um) / c.beta_um) + c.gamma;
    return std::clamp(i, 0.0, 1.0);
}

std::optional<CureCurve> ParseCureCurve(std::string_view text) {
    if (text == "c4") return CureCurve{};
    if (text == "none") return std::nullopt;
    const auto parts = detail::Split(text, ',');
    if (parts.size() == 3) {
        const auto a = detail::ParseDouble(parts[0]), b = detail::ParseDouble(parts[1]),
                   g = detail::ParseDouble(parts[2]);
        if (a && b && g) {
            CureCurve c{*a, *b, *g};
            CheckCureCurve(c);
            return c;
        }
    }
    throw InvalidArgument(fmt::format(
        "--cure '{}': expected c4, none or alpha,beta,gamma (µm, µm, 1), e.g. 17.71,10.24,-0.01",
        text));
}

void CheckGrayOptions(const GrayOptions& o) {
    if (o.bits < 1 || o.bits > 8) {
        throw InvalidArgument(fmt::format("--bits {} is outside [1, 8]", o.bits));
    }
    if (o.cure) CheckCureCurve(*o.cure);
    if (!(o.empty_below >= 0 && o.empty_below < 1)) {
        throw InvalidArgument(fmt::format("empty_below = {} is outside [0, 1)", o.empty_below));
    }
}

std::vector<std::uint8_t> QuantizeLayer(const std::vector<float>& coverage, int width, int height,
                                        const GrayOptions& o, double layer_um) {
    const int top = (1 << o.bits) - 1;
    std::vector<std::uint8_t> out(coverage.size(), 0);
    auto intensity = [&](float c) {
        if (!(c > o.empty_below)) return 0.0;
        // Round-off leaves exact coverage a hair above 1 in full voxels.
        const double h = std::min(double{c}, 1.0);
        return o.cure ? CureIntensity(*o.cure, h, layer_um) : h;
    };
    auto byte = [&](int level) { return static_cast<std::uint8_t>((level * 255 + top / 2) / top); };
    auto level = [&](double i) { return static_cast<int>(i * top + 0.5); };  // i ≥ 0
    if (!o.dither) {
        // Most pixels are empty or full (within round-off of 1, which gives the
        // same byte), and runs repeat a value: each new value is mapped once.
        const std::uint8_t full = byte(level(intensity(1.0f)));
        float last = -1.0f;
        std::uint8_t last_byte = 0;
        for (std::size_t p = 0; p < coverage.size(); ++p) {
            const float c = coverage[p];
            if (!(c > o.empty_below)) continue;
            if (c >= kFullCoverage) {
                out[p] = full;
            } else {
                if (c != last) {
                    last = c;
                    last_byte = byte(level(intensity(c)));
                }
                out[p] = last_byte;
            }
        }
        return out;
    }
    // Floyd–Steinberg in intensity levels, serpentine rows; empty pixels stay
    // dark (no error is diffused into them: light there would cure resin
    // where there is no part).
    std::vector<double> error(static_cast<std::size_t>(width + 2) * 2, 0.0);
    for (int j = 0; j < height; ++j) {
        double* here = error.data() + (j % 2) * (width + 2) + 1;
        double* next = error.data() + ((j + 1) % 2) * (width + 2) + 1;
        std::fill(next - 1, next + width + 1, 0.0);
        const bool reverse = j % 2 == 1;
        for (int step = 0; step < width; ++step) {
            const int i = reverse ? width - 1 - step : step;
            const int dir = reverse ? -1 : 1;
            const std::size_t p = static_cast<std::size_t>(j) * width + i;
            const double wanted = intensity(coverage[p]);
            if (wanted == 0.0) continue;
            const double value = wanted * top + here[i];
            const int q = std::clamp(static_cast<int>(std::lround(value)), 0, top);
            out[p] = byte(q);
            const double e = value - q;
            here[i + dir] += e * 7.0 / 16;
            next[i - dir] += e * 3.0 / 16;
            next[i] += e * 5.0 / 16;
            next[i + dir] += e * 1.0 / 16;
        }
    }
    return out;
}

double PrintedFraction(const GrayOptions& o, std::uint8_t gray, double layer_um) {
    const double i = gray / 255.0;
    return o.cure ? CuredFraction(*o.cure, i, layer_um) : i;
}

}  // namespace microscatter::dlp
