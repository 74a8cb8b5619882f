// Pictures of BSDF slices (pictures.h): the two hemispheres' bins as squares,
// coloured per bin, with the unit circle and, on the log2 scale, a colour bar
// labelled by an embedded 3×5 pixel font.
#include "microscatter/bsdf/pictures.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "microscatter/core/error.h"
#include "microscatter/spectral/colour.h"
#include "microscatter/spectral/spectrum.h"

namespace microscatter::bsdf {

namespace {

constexpr int kMinHemispherePixels = 256;
constexpr int kMaxPictureDimension = 16384;
constexpr std::uint8_t kOutlineGrey = 128;
constexpr std::uint8_t kTextGrey = 220;

// ---------------------------------------------------------------------------
// A 3×5 font (2 rows of descender) for the colour bar's labels and caption.

struct Glyph {
    char c;
    const char* rows[7];  // 3 columns each, '#' inked
};

constexpr Glyph kGlyphs[] = {
    {'0', {"###", "#.#", "#.#", "#.#", "###", "...", "..."}},
    {'1', {".#.", "##.", ".#.", ".#.", "###", "...", "..."}},
    {'2', {"###", "..#", "###", "#..", "###", "...", "..."}},
    {'3', {"###", "..#", "###", "..#", "###", "...", "..."}},
    {'4', {"#.#", "#.#", "###", "..#", "..#", "...", "..."}},
    {'5', {"###", "#..", "###", "..#", "###", "...", "..."}},
    {'6', {"###", "#..", "###", "#.#", "###", "...", "..."}},
    {'7', {"###", "..#", "..#", ".#.", ".#.", "...", "..."}},
    {'8', {"###", "#.#", "###", "#.#", "###", "...", "..."}},
    {'9', {"###", "#.#", "###", "..#", "###", "...", "..."}},
    {'-', {"...", "...", "###", "...", "...", "...", "..."}},
    {'l', {"##.", ".#.", ".#.", ".#.", "###", "...", "..."}},
    {'o', {"...", "###", "#.#", "#.#", "###", "...", "..."}},
    {'g', {"...", "###", "#.#", "#.#", "###", "..#", "###"}},
    {'f', {".##", ".#.", "###", ".#.", ".#.", "...", "..."}},
    {'s', {"...", "###", "##.", "..#", "###", "...", "..."}},
    {'r', {"...", "#.#", "##.", "#..", "#..", "...", "..."}},
    {'(', {"..#", ".#.", ".#.", ".#.", "..#", "...", "..."}},
    {')', {"#..", ".#.", ".#.", ".#.", "#..", "...", "..."}},
    {'/', {"..#", "..#", ".#.", "#..", "#..", "...", "..."}},
    {' ', {"...", "...", "...", "...", "...", "...", "..."}},
};

int GlyphAdvance(int scale) { return 4 * scale; }
int TextWidth(std::string_view text, int scale) {
    return text.empty() ? 0 : static_cast<int>(text.size()) * GlyphAdvance(scale) - scale;
}

void SetPixel(image::ByteImage& picture, int x, int y, std::uint8_t r, std::uint8_t g,
              std::uint8_t b) {
    if (x < 0 || y < 0 || x >= picture.width() || y >= picture.height()) return;
    picture.at(x, y, 0) = r;
    picture.at(x, y, 1) = g;
    picture.at(x, y, 2) = b;
}

// Draws `text` with its top-left corner (of the capitals) at (x, y).
void DrawText(image::ByteImage& picture, int x, int y, std::string_view text, int scale) {
    for (char c : text) {
        const Glyph* glyph = nullptr;
        for (const Glyph& g : kGlyphs) {
            if (g.c == c) glyph = &g;
        }
        if (glyph != nullptr) {
            for (int row = 0; row < 7; ++row) {
                for (int col = 0; col < 3; ++col) {
                    if (glyph->rows[row][col] != '#') continue;
                    for (int dy = 0; dy < scale; ++dy) {
                        for (int dx = 0; dx < scale; ++dx) {
                            SetPixel(picture, x + col * scale + dx, y + row * scale + dy, kTextGrey,
                                     kTextGrey, kTextGrey);
                        }
                    }
                }
            }
        }
        x += GlyphAdvance(scale);
    }
}

// ---------------------------------------------------------------------------

constexpr std::string_view kCaption = "log2 f (1/sr)";

int FontScale(const OutgoingGrid& grid, int pixels_per_bin) {
    return std::min(grid.width, grid.height) * pixels_per_bin >= kMinHemispherePixels ? 2 : 1;
}

// Ticks of the colour bar: multiples of the smallest step in 1, 2, 5 × 10^k
// (k ≥ 0, so labels are integers) giving at most 8 intervals.
std::vector<double> BarTicks(double lo, double hi) {
    double step = 1.0;
    for (int k = 0; (hi - lo) / step > 8.0 && k < 60; ++k) {
        const double decade = std::pow(10.0, k / 3);
        step = (k % 3 == 0 ? 2.0 : k % 3 == 1 ? 5.0 : 10.0) * decade;
    }
    std::vector<double> ticks;
    for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) {
        ticks.push_back(v);
    }
    return ticks;
}

void CheckOptions(const SlicePictureOptions& options) {
    if (options.pixels_per_bin < 0) {
        throw InvalidArgument(fmt::format("slice picture: pixels_per_bin is {}; must be >= 0",
                                          options.pixels_per_bin));
    }
    if (!std::isfinite(options.exposure) || options.exposure < 0.0) {
        throw InvalidArgument(
            fmt::format("slice picture: exposure is {}; must be finite and >= 0 (0: automatic)",
                        options.exposure));
    }
    if (!std::isfinite(options.log2_min) || !std::isfinite(options.log2_max) ||
        !(options.log2_min < options.log2_max)) {
        throw InvalidArgument(
            fmt::format("slice picture: log2 range [{}, {}] must be finite with min < max",
                        options.log2_min, options.log2_max));
    }
}

}  // namespace

SlicePictureLayout LayoutSlicePicture(const OutgoingGrid& grid,
                                      const SlicePictureOptions& options) {
    CheckOptions(options);
    if (grid.width < 1 || grid.height < 1) {
        throw InvalidArgument(fmt::format("slice picture: grid is {} x {}; must be at least 1 x 1",
                                          grid.width, grid.height));
    }
    SlicePictureLayout layout;
    int s = options.pixels_per_bin;
    if (s == 0) {
        s = std::max((kMinHemispherePixels + grid.width - 1) / grid.width,
                     (kMinHemispherePixels + grid.height - 1) / grid.height);
    }
    layout.pixels_per_bin = s;
    const long long hemisphere_w = static_cast<long long>(grid.width) * s;
    const long long hemisphere_h = static_cast<long long>(grid.height) * s;
    if (2 * hemisphere_w > kMaxPictureDimension || hemisphere_h > kMaxPictureDimension) {
        throw InvalidArgument(fmt::format(
            "slice picture: {} x {} bins at {} pixels a bin make a picture over {} pixels",
            grid.width, grid.height, s, kMaxPictureDimension));
    }
    const int hw = static_cast<int>(hemisphere_w);
    const int hh = static_cast<int>(hemisphere_h);
    if (!options.annotate) {
        layout.width = 2 * hw;
        layout.height = hh;
        layout.upper_left = 0;
        layout.lower_left = hw;
        return layout;
    }
    const int margin = 8;
    const int gap = 8;
    const bool bar = options.scale == SlicePictureOptions::Scale::kLog2;
    const int fs = FontScale(grid, s);
    layout.top = margin + (bar ? 7 * fs + 10 : 0);
    layout.upper_left = margin;
    layout.lower_left = margin + hw + gap;
    int right = layout.lower_left + hw;
    if (bar) {
        layout.bar_left = right + 12;
        layout.bar_top = layout.top;
        layout.bar_width = 4 * fs + 8;
        layout.bar_height = hh;
        int label_width = 0;
        for (double v : BarTicks(options.log2_min, options.log2_max)) {
            label_width = std::max(label_width, TextWidth(fmt::format("{}", std::lround(v)), fs));
        }
        right = std::max(layout.bar_left + layout.bar_width + 5 + label_width,
                         layout.bar_left + TextWidth(kCaption, fs));
    }
    layout.width = right + margin;
    layout.height = layout.top + hh + margin;
    return layout;
}

image::ByteImage RenderSlicePicture(const BsdfTable& table, std::size_t incident_index,
                                    const SlicePictureOptions& options) {
    try {
        table.Validate();
    } catch (const DataError& e) {
        throw InvalidArgument(fmt::format("slice picture: {}", e.what()));
    }
    if (incident_index >= table.incident.size()) {
        throw InvalidArgument(fmt::format(
            "slice picture: incident index {} is outside the table's {} incident directions",
            incident_index, table.incident.size()));
    }
    const SlicePictureLayout layout = LayoutSlicePicture(table.grid, options);
    const OutgoingGrid& grid = table.grid;
    const std::size_t bins = grid.bin_count();
    const std::size_t n_wavelengths = table.wavelengths_nm.size();
    const bool grey = table.metadata.achromatic || n_wavelengths == 1;
    const bool log2 = options.scale == SlicePictureOptions::Scale::kLog2;

    // Per bin: the value at each wavelength of the chosen term.
    std::vector<double> values(bins * n_wavelengths);
    for (std::size_t w = 0; w < n_wavelengths; ++w) {
        const Slice& slice = table.At(incident_index, w);
        const double factor = options.apply_normalisation ? slice.normalisation_factor : 1.0;
        for (std::size_t b = 0; b < bins; ++b) {
            values[b * n_wavelengths + w] = TermValue(slice, b, options.term) * factor;
        }
    }

    // Per bin: its display colour.
    std::vector<std::array<std::uint8_t, 3>> colours(bins, {0, 0, 0});
    if (log2) {
        std::vector<double> luminance_weights(1, 1.0);
        if (!grey) {
            const spectral::SpectralColourMatrix xyz =
                spectral::SpectralToXyzMatrix(spectral::SpectralSampling::FromWavelengths(
                    table.wavelengths_nm,
                    std::min(spectral::kVisibleMinNm, table.wavelengths_nm.front()),
                    std::max(spectral::kVisibleMaxNm, table.wavelengths_nm.back())));
            luminance_weights.assign(n_wavelengths, 0.0);
            for (std::size_t w = 0; w < n_wavelengths; ++w) luminance_weights[w] = xyz(1, w);
        }
        for (std::size_t b = 0; b < bins; ++b) {
            double f = 0.0;
            for (std::size_t w = 0; w < luminance_weights.size(); ++w) {
                f += luminance_weights[w] * values[b * n_wavelengths + w];
            }
            if (!(f > 0.0)) continue;  // black
            const double t =
                (std::log2(f) - options.log2_min) / (options.log2_max - options.log2_min);
            const std::array<float, 3> c = image::MapColor(image::ColorMap::kSequential, t);
            for (int k = 0; k < 3; ++k) {
                colours[b][k] =
                    static_cast<std::uint8_t>(std::lround(std::clamp(c[k], 0.0f, 1.0f) * 255.0f));
            }
        }
    } else {
        std::vector<std::array<double, 3>> rgb(bins, {0.0, 0.0, 0.0});
        if (grey) {
            for (std::size_t b = 0; b < bins; ++b) {
                const double v = values[b * n_wavelengths];
                rgb[b] = {v, v, v};
            }
        } else {
            const spectral::SpectralColourMatrix m =
                spectral::SpectralToLinearSrgbMatrix(spectral::SpectralSampling::FromWavelengths(
                    table.wavelengths_nm,
                    std::min(spectral::kVisibleMinNm, table.wavelengths_nm.front()),
                    std::max(spectral::kVisibleMaxNm, table.wavelengths_nm.back())));
            for (std::size_t b = 0; b < bins; ++b) {
                rgb[b] = m.Apply(&values[b * n_wavelengths], n_wavelengths);
            }
        }
        double scale = options.exposure;
        if (scale == 0.0) {
            // The 99.5th percentile of the bins that hold anything, so that a
            // few hot bins do not leave the rest of the picture black.
            std::vector<double> peaks;
            for (std::size_t b = 0; b < bins; ++b) {
                bool nonzero = false;
                for (std::size_t w = 0; w < n_wavelengths; ++w) {
                    nonzero = nonzero || values[b * n_wavelengths + w] != 0.0;
                }
                if (nonzero) peaks.push_back(std::max({rgb[b][0], rgb[b][1], rgb[b][2]}));
            }
            scale = 1.0;
            if (!peaks.empty()) {
                const std::size_t k = std::min(
                    peaks.size() - 1,
                    static_cast<std::size_t>(std::ceil(0.995 * static_cast<double>(peaks.size()))) -
                        1);
                std::nth_element(peaks.begin(), peaks.begin() + static_cast<std::ptrdiff_t>(k),
                                 peaks.end());
                if (peaks[k] > 0.0) scale = 1.0 / peaks[k];
            }
        }
        for (std::size_t b = 0; b < bins; ++b) {
            const spectral::Srgb8 c = spectral::LinearSrgbToSrgb8(
                {rgb[b][0] * scale, rgb[b][1] * scale, rgb[b][2] * scale});
            colours[b] = {c.r, c.g, c.b};
        }
    }

    image::ByteImage picture(layout.width, layout.height, 3, 0);
    const int s = layout.pixels_per_bin;
    const int hw = grid.width * s;
    const int hh = grid.height * s;
    const double pixel = 2.0 / std::min(hw, hh);  // in direction cosines
    // The outline may reach 2 pixels beyond each hemisphere's square, where
    // the circle touches its sides.
    const int reach = options.annotate ? 2 : 0;
    for (int hemisphere = 0; hemisphere < 2; ++hemisphere) {
        const int left = hemisphere == 0 ? layout.upper_left : layout.lower_left;
        const std::size_t offset = hemisphere == 0 ? 0 : grid.bins_per_hemisphere();
        for (int py = -reach; py < hh + reach; ++py) {
            const double y = 1.0 - 2.0 * (py + 0.5) / hh;
            for (int px = -reach; px < hw + reach; ++px) {
                const double x = -1.0 + 2.0 * (px + 0.5) / hw;
                const double r = std::sqrt(x * x + y * y);
                const bool in_square = px >= 0 && py >= 0 && px < hw && py < hh;
                if (r <= 1.0 && in_square) {
                    const std::size_t bin = offset + static_cast<std::size_t>(py / s) * grid.width +
                                            static_cast<std::size_t>(px / s);
                    const auto& c = colours[bin];
                    SetPixel(picture, left + px, layout.top + py, c[0], c[1], c[2]);
                } else if (options.annotate && r > 1.0 && r <= 1.0 + 1.5 * pixel) {
                    SetPixel(picture, left + px, layout.top + py, kOutlineGrey, kOutlineGrey,
                             kOutlineGrey);
                }
            }
        }
    }

    if (options.annotate && log2) {
        const int fs = FontScale(grid, s);
        for (int row = 0; row < layout.bar_height; ++row) {
            const double t = 1.0 - (row + 0.5) / layout.bar_height;
            const std::array<float, 3> c = image::MapColor(image::ColorMap::kSequential, t);
            for (int col = 0; col < layout.bar_width; ++col) {
                SetPixel(picture, layout.bar_left + col, layout.bar_top + row,
                         static_cast<std::uint8_t>(std::lround(c[0] * 255.0f)),
                         static_cast<std::uint8_t>(std::lround(c[1] * 255.0f)),
                         static_cast<std::uint8_t>(std::lround(c[2] * 255.0f)));
            }
        }
        const double span = options.log2_max - options.log2_min;
        for (double v : BarTicks(options.log2_min, options.log2_max)) {
            const int row =
                std::clamp(layout.bar_top + static_cast<int>(std::lround((options.log2_max - v) /
                                                                         span * layout.bar_height)),
                           layout.bar_top, layout.bar_top + layout.bar_height - 1);
            const int tick_left = layout.bar_left + layout.bar_width;
            for (int dx = 0; dx < 3; ++dx) {
                for (int dy = 0; dy < fs; ++dy) {
                    SetPixel(picture, tick_left + dx, row + dy, kTextGrey, kTextGrey, kTextGrey);
                }
            }
            DrawText(picture, tick_left + 5, row - (5 * fs) / 2, fmt::format("{}", std::lround(v)),
                     fs);
        }
        DrawText(picture, layout.bar_left, layout.bar_top - 7 * fs - 4, kCaption, fs);
    }
    return picture;
}

namespace {

constexpr double kPi = 3.14159265358979323846;

void CheckIndices(const BsdfTable& table, std::size_t incident_index,
                  std::size_t wavelength_index) {
    table.Validate();
    if (incident_index >= table.incident.size()) {
        throw InvalidArgument(fmt::format("incident direction {} is outside the table's {}",
                                          incident_index, table.incident.size()));
    }
    if (wavelength_index >= table.wavelengths_nm.size()) {
        throw InvalidArgument(fmt::format("wavelength {} is outside the table's {}",
                                          wavelength_index, table.wavelengths_nm.size()));
    }
}

}  // namespace

SlicePictureOptions::Term ParseSliceTerm(std::string_view name) {
    using Term = SlicePictureOptions::Term;
    if (name == "total") return Term::kTotal;
    if (name == "direct") return Term::kDirect;
    if (name == "indirect") return Term::kIndirect;
    if (name == "coherent") return Term::kCoherent;
    if (name == "incoherent") return Term::kIncoherent;
    throw InvalidArgument(fmt::format(
        "--term '{}': allowed total, direct, indirect, coherent, incoherent", std::string(name)));
}

double TermValue(const Slice& slice, std::size_t bin, SlicePictureOptions::Term term) {
    using Term = SlicePictureOptions::Term;
    if ((term == Term::kCoherent || term == Term::kIncoherent) && slice.coherent.empty()) {
        throw InvalidArgument(
            "the coherent and incoherent terms exist for the wave-optics modes (WS, WM) only; "
            "this slice was made by geometric optics");
    }
    switch (term) {
        case Term::kTotal:
            return slice.Value(bin);
        case Term::kDirect:
            return slice.direct[bin];
        case Term::kIndirect:
            return slice.indirect[bin];
        case Term::kCoherent:
            return slice.coherent[bin];
        case Term::kIncoherent:
            return std::max(0.0, slice.Value(bin) - double(slice.coherent[bin]));
    }
    return 0.0;
}

std::string SliceCsv(const BsdfTable& table, std::size_t incident_index, bool apply_normalisation) {
    CheckIndices(table, incident_index, 0);
    const IncidentDirection& d = table.incident[incident_index];
    std::string out = fmt::format(
        "# {} ({}), mode {}, theta_i {} deg, phi_i {} deg{}, {}x{} bins a hemisphere, f in "
        "1/sr{}\nhemisphere,i,j,x,y,z,theta_o_deg,phi_o_deg,inside",
        table.metadata.geometry_source, table.metadata.material_description,
        ModeName(table.metadata.mode), d.theta_deg, d.phi_deg, d.from_below ? " (from below)" : "",
        table.grid.width, table.grid.height,
        apply_normalisation ? " (normalised as the file says)" : " (raw)");
    const bool coherent = !table.At(incident_index, 0).coherent.empty();
    for (double nm : table.wavelengths_nm) {
        out += fmt::format(",f_{0:g}nm,direct_{0:g}nm,indirect_{0:g}nm,stderr_{0:g}nm", nm);
        if (coherent) out += fmt::format(",coherent_{0:g}nm", nm);
    }
    out += '\n';
    const std::size_t per = table.grid.bins_per_hemisphere();
    for (std::size_t b = 0; b < table.grid.bin_count(); ++b) {
        const Direction c = table.grid.Centre(b);
        const std::size_t local = b % per;
        const double theta = std::acos(std::clamp(std::abs(c.z), 0.0, 1.0)) * 180.0 / kPi;
        double phi = std::atan2(c.y, c.x) * 180.0 / kPi;
        if (phi < 0.0) phi += 360.0;
        out += fmt::format("{},{},{},{:.6g},{:.6g},{:.6g},{:.4f},{:.4f},{}",
                           b < per ? "upper" : "lower", local % std::size_t(table.grid.width),
                           local / std::size_t(table.grid.width), c.x, c.y, c.z, theta, phi,
                           table.grid.CentreInside(b) ? 1 : 0);
        for (std::size_t l = 0; l < table.wavelengths_nm.size(); ++l) {
            const Slice& s = table.At(incident_index, l);
            const double k = apply_normalisation ? s.normalisation_factor : 1.0;
            out +=
                fmt::format(",{:.7g},{:.7g},{:.7g},{:.7g}", k * s.Value(b), k * double(s.direct[b]),
                            k * double(s.indirect[b]), k * double(s.standard_error[b]));
            if (coherent) out += fmt::format(",{:.7g}", k * double(s.coherent[b]));
        }
        out += '\n';
    }
    return out;
}

image::FloatImage SliceValues(const BsdfTable& table, std::size_t incident_index,
                              std::size_t wavelength_index, SlicePictureOptions::Term term,
                              bool apply_normalisation) {
    CheckIndices(table, incident_index, wavelength_index);
    const Slice& s = table.At(incident_index, wavelength_index);
    const double k = apply_normalisation ? s.normalisation_factor : 1.0;
    const int w = table.grid.width, h = table.grid.height;
    image::FloatImage img(w, 2 * h, 1, 0.0f);
    for (std::size_t b = 0; b < table.grid.bin_count(); ++b) {
        const double v = TermValue(s, b, term);
        const int x = int(b % std::size_t(w));
        const int y = int(b / std::size_t(w));  // upper rows 0..h-1, then the lower hemisphere
        img.at(x, y, 0) = static_cast<float>(k * v);
    }
    return img;
}

}  // namespace microscatter::bsdf
