#include "microscatter/spectral/colour.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "embedded/microscatter_spectral.h"
#include "microscatter/core/error.h"
#include "microscatter/core/strings.h"
#include "microscatter/core/text_table.h"

namespace microscatter::spectral {

namespace {

using Matrix3 = std::array<std::array<double, 3>, 3>;

// IEC 61966-2-1:1999 linear sRGB → XYZ, as published (4 decimals).
constexpr Matrix3 kSrgbToXyz = {{
    {0.4124, 0.3576, 0.1805},
    {0.2126, 0.7152, 0.0722},
    {0.0193, 0.1192, 0.9505},
}};

constexpr Matrix3 Invert(const Matrix3& m) {
    const double a = m[0][0], b = m[0][1], c = m[0][2];
    const double d = m[1][0], e = m[1][1], f = m[1][2];
    const double g = m[2][0], h = m[2][1], i = m[2][2];
    const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    return {{
        {(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det},
        {(f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det},
        {(d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det},
    }};
}

constexpr Matrix3 kXyzToSrgb = Invert(kSrgbToXyz);

std::array<double, 3> Multiply(const Matrix3& m, const std::array<double, 3>& v) {
    return {m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2]};
}

constexpr std::size_t kObserverCount = 2;
constexpr std::size_t kIlluminantCount = 2;
constexpr std::size_t kObserverSamples = 471;  // 360..830 nm at 1 nm

std::size_t Index(Observer observer) { return observer == Observer::kCie1931_2deg ? 0 : 1; }
std::size_t Index(Illuminant illuminant) { return illuminant == Illuminant::kD65 ? 0 : 1; }

// The weighting functions S(λ)·c̄(λ) of one illuminant and observer, sampled
// at the observer's 1 nm wavelengths, and their normaliser 1 / ∫ S ȳ dλ.
struct Weights {
    std::array<SampledSpectrum, 3> w;
    double inverse_y_integral;
    Xyz white;
};

struct ColourData {
    std::array<ColourMatchingFunctions, kObserverCount> cmfs;
    std::array<SampledSpectrum, kIlluminantCount> illuminants;
    // weights[observer][illuminant]
    std::array<std::array<Weights, kIlluminantCount>, kObserverCount> weights;
    // Per-observer gains g with g ⊙ (A · white_D65) = (1, 1, 1).
    std::array<std::array<double, 3>, kObserverCount> d65_balance;
};

// A whole 1 nm table from 360 to 830 nm; DataError naming the embedded file
// otherwise (only a broken data file or build can trigger it).
void CheckObserverGrid(const TextTable& table) {
    if (table.rows.size() != kObserverSamples) {
        throw DataError(fmt::format("{}: {} rows, expected {} (360-830 nm at 1 nm)", table.source,
                                    table.rows.size(), kObserverSamples));
    }
    for (std::size_t r = 0; r < table.rows.size(); ++r) {
        if (table.rows[r][0] != kObserverMinNm + static_cast<double>(r)) {
            throw DataError(fmt::format("{}: wavelength {} nm, expected {} nm", table.Where(r),
                                        table.rows[r][0], kObserverMinNm + static_cast<double>(r)));
        }
    }
}

ColourMatchingFunctions LoadCmfs(std::string_view text, const std::string& source) {
    TextTableOptions options;
    options.min_columns = 4;
    options.max_columns = 4;
    const TextTable table = ParseTextTable(text, source, options);
    CheckObserverGrid(table);
    return {SampledSpectrum::FromTable(table, 0, 1), SampledSpectrum::FromTable(table, 0, 2),
            SampledSpectrum::FromTable(table, 0, 3)};
}

SampledSpectrum LoadIlluminant(std::string_view text, const std::string& source) {
    TextTableOptions options;
    options.min_columns = 2;
    options.max_columns = 2;
    return SampledSpectrum::FromTable(ParseTextTable(text, source, options), 0, 1);
}

Weights MakeWeights(const ColourMatchingFunctions& cmfs, const SampledSpectrum& illuminant) {
    const std::vector<double>& nm = cmfs.y_bar.wavelengths_nm();
    auto weight = [&](const SampledSpectrum& bar) {
        std::vector<double> values(nm.size());
        for (std::size_t k = 0; k < nm.size(); ++k) {
            values[k] = illuminant.Evaluate(nm[k]) * bar.values()[k];
        }
        return SampledSpectrum(nm, std::move(values));
    };
    Weights weights{{weight(cmfs.x_bar), weight(cmfs.y_bar), weight(cmfs.z_bar)}, 0.0, {}};
    const double y_integral = weights.w[1].Integrate();
    if (!(y_integral > 0.0)) {
        throw DataError("illuminant table: integral of S(λ)·ȳ(λ) is not positive");
    }
    weights.inverse_y_integral = 1.0 / y_integral;
    weights.white = {weights.w[0].Integrate() * weights.inverse_y_integral, 1.0,
                     weights.w[2].Integrate() * weights.inverse_y_integral};
    return weights;
}

ColourData LoadColourData() {
    std::array<ColourMatchingFunctions, kObserverCount> cmfs = {
        LoadCmfs(embedded::cie1931_2deg_xyz_1nm_csv(), "cie1931_2deg_xyz_1nm.csv (embedded)"),
        LoadCmfs(embedded::cie1964_10deg_xyz_1nm_csv(), "cie1964_10deg_xyz_1nm.csv (embedded)"),
    };
    std::array<SampledSpectrum, kIlluminantCount> illuminants = {
        LoadIlluminant(embedded::cie_illuminant_d65_1nm_csv(),
                       "cie_illuminant_d65_1nm.csv (embedded)"),
        LoadIlluminant(embedded::cie_illuminant_e_1nm_csv(), "cie_illuminant_e_1nm.csv (embedded)"),
    };
    auto weights_for = [&](std::size_t o) {
        return std::array<Weights, kIlluminantCount>{MakeWeights(cmfs[o], illuminants[0]),
                                                     MakeWeights(cmfs[o], illuminants[1])};
    };
    std::array<std::array<Weights, kIlluminantCount>, kObserverCount> weights = {weights_for(0),
                                                                                 weights_for(1)};
    std::array<std::array<double, 3>, kObserverCount> balance{};
    for (std::size_t o = 0; o < kObserverCount; ++o) {
        const Xyz& white = weights[o][Index(Illuminant::kD65)].white;
        const std::array<double, 3> rgb = Multiply(kXyzToSrgb, {white.x, white.y, white.z});
        balance[o] = {1.0 / rgb[0], 1.0 / rgb[1], 1.0 / rgb[2]};
    }
    return {std::move(cmfs), std::move(illuminants), std::move(weights), balance};
}

// Parsed on first use; C++11 guarantees the initialisation runs once even when
// several threads get here at the same time.
const ColourData& Data() {
    static const ColourData data = LoadColourData();
    return data;
}

// `spectrum` extended by its end values to cover the observers' range.
SampledSpectrum ClampedToObserverRange(const SampledSpectrum& spectrum) {
    if (spectrum.min_nm() <= kObserverMinNm && spectrum.max_nm() >= kObserverMaxNm) {
        return spectrum;
    }
    std::vector<double> nm;
    std::vector<double> values;
    nm.reserve(spectrum.size() + 2);
    values.reserve(spectrum.size() + 2);
    if (spectrum.min_nm() > kObserverMinNm) {
        nm.push_back(kObserverMinNm);
        values.push_back(spectrum.values().front());
    }
    nm.insert(nm.end(), spectrum.wavelengths_nm().begin(), spectrum.wavelengths_nm().end());
    values.insert(values.end(), spectrum.values().begin(), spectrum.values().end());
    if (spectrum.max_nm() < kObserverMaxNm) {
        nm.push_back(kObserverMaxNm);
        values.push_back(spectrum.values().back());
    }
    return SampledSpectrum(std::move(nm), std::move(values));
}

double Encode(double linear) {
    if (linear < 0.0) return -Encode(-linear);
    return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

double Decode(double encoded) {
    if (encoded < 0.0) return -Decode(-encoded);
    return encoded <= 0.04045 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
}

}  // namespace

Observer ParseObserver(std::string_view name) {
    const std::string lower = ToLower(name);
    if (lower == "cie1931" || lower == "2deg") return Observer::kCie1931_2deg;
    if (lower == "cie1964" || lower == "10deg") return Observer::kCie1964_10deg;
    throw InvalidArgument(fmt::format(
        "observer '{}' unknown: allowed names are cie1931 (or 2deg), cie1964 (or 10deg)", name));
}

std::string_view ObserverName(Observer observer) {
    return observer == Observer::kCie1931_2deg ? "cie1931" : "cie1964";
}

Illuminant ParseIlluminant(std::string_view name) {
    const std::string lower = ToLower(name);
    if (lower == "d65") return Illuminant::kD65;
    if (lower == "e") return Illuminant::kE;
    throw InvalidArgument(fmt::format("illuminant '{}' unknown: allowed names are D65, E", name));
}

std::string_view IlluminantName(Illuminant illuminant) {
    return illuminant == Illuminant::kD65 ? "D65" : "E";
}

const ColourMatchingFunctions& ObserverCmfs(Observer observer) {
    return Data().cmfs[Index(observer)];
}

const SampledSpectrum& IlluminantSpd(Illuminant illuminant) {
    return Data().illuminants[Index(illuminant)];
}

Xyz WhitePoint(Illuminant illuminant, Observer observer) {
    return Data().weights[Index(observer)][Index(illuminant)].white;
}

Xyz SpectrumToXyz(const SampledSpectrum& reflectance, Illuminant illuminant, Observer observer) {
    const Weights& weights = Data().weights[Index(observer)][Index(illuminant)];
    const SampledSpectrum clamped = ClampedToObserverRange(reflectance);
    return {IntegrateProduct(clamped, weights.w[0]) * weights.inverse_y_integral,
            IntegrateProduct(clamped, weights.w[1]) * weights.inverse_y_integral,
            IntegrateProduct(clamped, weights.w[2]) * weights.inverse_y_integral};
}

Xyz EmissionToXyz(const SampledSpectrum& emission, EmissionScale scale, Observer observer) {
    if (scale == EmissionScale::kPhotometric && observer != Observer::kCie1931_2deg) {
        throw InvalidArgument(fmt::format(
            "EmissionToXyz: photometric scale (Km = {} lm/W) needs observer cie1931, whose "
            "y_bar is V(lambda); got observer {}: use EmissionScale::kRaw with it",
            kKmLumensPerWatt, ObserverName(observer)));
    }
    const ColourMatchingFunctions& cmfs = ObserverCmfs(observer);
    const double k = scale == EmissionScale::kPhotometric ? kKmLumensPerWatt : 1.0;
    return {k * IntegrateProduct(emission, cmfs.x_bar), k * IntegrateProduct(emission, cmfs.y_bar),
            k * IntegrateProduct(emission, cmfs.z_bar)};
}

Chromaticity XyzToChromaticity(const Xyz& xyz) {
    const double sum = xyz.x + xyz.y + xyz.z;
    if (!std::isfinite(sum) || !(sum > 0.0)) {
        throw InvalidArgument(fmt::format(
            "XyzToChromaticity: X + Y + Z = {} (X = {}, Y = {}, Z = {}): must be finite and > 0",
            sum, xyz.x, xyz.y, xyz.z));
    }
    return {xyz.x / sum, xyz.y / sum};
}

Xyz LinearSrgbToXyz(const Rgb& rgb) {
    const std::array<double, 3> xyz = Multiply(kSrgbToXyz, {rgb.r, rgb.g, rgb.b});
    return {xyz[0], xyz[1], xyz[2]};
}

Rgb XyzToLinearSrgb(const Xyz& xyz) {
    const std::array<double, 3> rgb = Multiply(kXyzToSrgb, {xyz.x, xyz.y, xyz.z});
    return {rgb[0], rgb[1], rgb[2]};
}

double SrgbEncode(double linear) { return Encode(linear); }

double SrgbDecode(double encoded) { return Decode(encoded); }

std::uint8_t SrgbEncode8(double linear) {
    if (std::isnan(linear)) {
        throw InvalidArgument(
            "SrgbEncode8: linear value is NaN: must be a number (clamped to [0, 1])");
    }
    const double encoded = Encode(std::clamp(linear, 0.0, 1.0));
    return static_cast<std::uint8_t>(std::lround(encoded * 255.0));
}

double SrgbDecode8(std::uint8_t code) { return Decode(static_cast<double>(code) / 255.0); }

Srgb8 LinearSrgbToSrgb8(const Rgb& rgb) {
    return {SrgbEncode8(rgb.r), SrgbEncode8(rgb.g), SrgbEncode8(rgb.b)};
}

Rgb Srgb8ToLinearSrgb(const Srgb8& srgb) {
    return {SrgbDecode8(srgb.r), SrgbDecode8(srgb.g), SrgbDecode8(srgb.b)};
}

Rgb SpectrumToLinearSrgb(const SampledSpectrum& reflectance, Illuminant illuminant,
                         Observer observer) {
    const Xyz xyz = SpectrumToXyz(reflectance, illuminant, observer);
    const std::array<double, 3>& g = Data().d65_balance[Index(observer)];
    const std::array<double, 3> rgb = Multiply(kXyzToSrgb, {xyz.x, xyz.y, xyz.z});
    return {g[0] * rgb[0], g[1] * rgb[1], g[2] * rgb[2]};
}

SpectralColourMatrix::SpectralColourMatrix(std::size_t columns, std::vector<double> row_major)
    : columns_(columns), row_major_(std::move(row_major)) {
    if (columns_ == 0) {
        throw InvalidArgument("SpectralColourMatrix: 0 columns: needs at least 1");
    }
    if (row_major_.size() != 3 * columns_) {
        throw InvalidArgument(
            fmt::format("SpectralColourMatrix: {} entries for 3 x {} matrix: needs exactly {}",
                        row_major_.size(), columns_, 3 * columns_));
    }
}

std::array<double, 3> SpectralColourMatrix::Apply(const std::vector<double>& values) const {
    return Apply(values.data(), values.size());
}

std::array<double, 3> SpectralColourMatrix::Apply(const double* values, std::size_t count) const {
    if (count != columns_) {
        throw InvalidArgument(fmt::format(
            "SpectralColourMatrix::Apply: {} values for {} spectral samples: needs exactly {}",
            count, columns_, columns_));
    }
    std::array<double, 3> out = {0.0, 0.0, 0.0};
    for (std::size_t row = 0; row < 3; ++row) {
        const double* m = row_major_.data() + row * columns_;
        double sum = 0.0;
        for (std::size_t i = 0; i < columns_; ++i) sum += m[i] * values[i];
        out[row] = sum;
    }
    return out;
}

SpectralColourMatrix SpectralToXyzMatrix(const SpectralSampling& sampling, Illuminant illuminant,
                                         Observer observer) {
    const std::size_t n = sampling.size();
    if (n == 0) {
        throw InvalidArgument("SpectralToXyzMatrix: spectral sampling has 0 bands: needs >= 1");
    }
    const Weights& weights = Data().weights[Index(observer)][Index(illuminant)];
    // Band edges, with the outer bands reaching to the ends of the observer's range.
    std::vector<double> edges = sampling.edges_nm();
    edges.front() = std::min(edges.front(), kObserverMinNm);
    edges.back() = std::max(edges.back(), kObserverMaxNm);
    std::vector<double> m(3 * n);
    for (std::size_t row = 0; row < 3; ++row) {
        for (std::size_t i = 0; i < n; ++i) {
            m[row * n + i] =
                weights.w[row].Integrate(edges[i], edges[i + 1]) * weights.inverse_y_integral;
        }
    }
    return SpectralColourMatrix(n, std::move(m));
}

SpectralColourMatrix SpectralToLinearSrgbMatrix(const SpectralSampling& sampling,
                                                Illuminant illuminant, Observer observer) {
    const SpectralColourMatrix xyz = SpectralToXyzMatrix(sampling, illuminant, observer);
    const std::array<double, 3>& g = Data().d65_balance[Index(observer)];
    const std::size_t n = xyz.columns();
    std::vector<double> m(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::array<double, 3> rgb = Multiply(kXyzToSrgb, {xyz(0, i), xyz(1, i), xyz(2, i)});
        for (std::size_t row = 0; row < 3; ++row) m[row * n + i] = g[row] * rgb[row];
    }
    return SpectralColourMatrix(n, std::move(m));
}

}  // namespace microscatter::spectral
