#include "microscatter/spectral/ior.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <utility>

#include "embedded/microscatter_spectral.h"
#include "microscatter/core/error.h"
#include "microscatter/core/strings.h"
#include "microscatter/core/text_table.h"

namespace microscatter::spectral {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

std::string FormatDomain(double min_nm, double max_nm) {
    return std::isinf(max_nm) ? fmt::format("[{}, inf) nm", min_nm)
                              : fmt::format("[{}, {}] nm", min_nm, max_nm);
}

void CheckFinite(std::string_view model, std::string_view field, double value) {
    if (!std::isfinite(value)) {
        throw InvalidArgument(
            fmt::format("{}: {} = {} is not a finite number", model, field, value));
    }
}

}  // namespace

// ---------------------------------------------------------------------------
// IorModel

IorModel::IorModel(std::string name, double min_nm, double max_nm, bool wavelength_independent,
                   bool real_valued)
    : name_(std::move(name)),
      min_nm_(min_nm),
      max_nm_(max_nm),
      wavelength_independent_(wavelength_independent),
      real_valued_(real_valued) {
    if (!std::isfinite(min_nm) || min_nm <= 0.0 || std::isnan(max_nm) || max_nm < min_nm) {
        throw InvalidArgument(fmt::format(
            "ior model '{}': wavelength domain [{}, {}] nm is invalid (need 0 < min_nm <= max_nm)",
            name_, min_nm, max_nm));
    }
}

std::complex<double> IorModel::Evaluate(double wavelength_nm) const {
    if (!std::isfinite(wavelength_nm) || wavelength_nm <= 0.0) {
        throw InvalidArgument(
            fmt::format("ior model '{}': wavelength_nm = {} is not a positive finite wavelength",
                        name_, wavelength_nm));
    }
    if (!extrapolation_allowed_ && !InDomain(wavelength_nm)) {
        throw InvalidArgument(fmt::format(
            "ior model '{}': wavelength {} nm is outside its domain {} (allow extrapolation to "
            "evaluate it there)",
            name_, wavelength_nm, FormatDomain(min_nm_, max_nm_)));
    }
    return EvaluateUnchecked(wavelength_nm);
}

// ---------------------------------------------------------------------------
// ConstantIor

namespace {
std::string ConstantName(double n, double k) {
    return k == 0.0 ? fmt::format("constant({})", n) : fmt::format("constant({},{})", n, k);
}
}  // namespace

ConstantIor::ConstantIor(double n, double k, std::string name)
    : IorModel(name.empty() ? ConstantName(n, k) : std::move(name),
               std::numeric_limits<double>::min(), kInfinity, true, k == 0.0),
      value_(n, k) {
    CheckFinite(this->name(), "n", n);
    CheckFinite(this->name(), "k", k);
    if (n <= 0.0 || k < 0.0) {
        throw InvalidArgument(fmt::format(
            "ior model '{}': n = {}, k = {} is not a passive index (need n > 0 and k >= 0)",
            this->name(), n, k));
    }
}

// ---------------------------------------------------------------------------
// CauchyIor

CauchyIor::CauchyIor(double a, double b_um2, double c_um4, double min_nm, double max_nm,
                     std::string name)
    : IorModel(name.empty() ? fmt::format("cauchy({},{},{})", a, b_um2, c_um4) : std::move(name),
               min_nm, max_nm, b_um2 == 0.0 && c_um4 == 0.0, true),
      a_(a),
      b_um2_(b_um2),
      c_um4_(c_um4) {
    CheckFinite(this->name(), "A", a);
    CheckFinite(this->name(), "B", b_um2);
    CheckFinite(this->name(), "C", c_um4);
    for (double wl : {min_nm, max_nm}) {
        if (std::isfinite(wl) && EvaluateUnchecked(wl).real() <= 0.0) {
            throw InvalidArgument(fmt::format(
                "ior model '{}': n({} nm) = {} is not positive; check A, B (um^2), C (um^4)",
                this->name(), wl, EvaluateUnchecked(wl).real()));
        }
    }
}

// Cauchy's dispersion formula n = A + B/λ² + C/λ⁴, λ in µm.
std::complex<double> CauchyIor::EvaluateUnchecked(double wavelength_nm) const {
    const double l2 = (wavelength_nm * 1e-3) * (wavelength_nm * 1e-3);
    return a_ + b_um2_ / l2 + c_um4_ / (l2 * l2);
}

// ---------------------------------------------------------------------------
// SellmeierIor

SellmeierIor::SellmeierIor(std::array<double, 3> b, std::array<double, 3> c_um2, double min_nm,
                           double max_nm, std::string name)
    : IorModel(name.empty() ? fmt::format("sellmeier({},{},{},{},{},{})", b[0], b[1], b[2],
                                          c_um2[0], c_um2[1], c_um2[2])
                            : std::move(name),
               min_nm, max_nm, false, true),
      b_(b),
      c_um2_(c_um2) {
    for (int i = 0; i < 3; ++i) {
        CheckFinite(this->name(), fmt::format("B{}", i + 1), b_[i]);
        CheckFinite(this->name(), fmt::format("C{}", i + 1), c_um2_[i]);
        if (c_um2_[i] > 0.0 && b_[i] != 0.0) {
            const double pole_nm = 1e3 * std::sqrt(c_um2_[i]);
            if (pole_nm >= min_nm && pole_nm <= max_nm) {
                throw InvalidArgument(fmt::format(
                    "ior model '{}': C{} = {} um^2 puts a pole at {} nm inside the domain {}",
                    this->name(), i + 1, c_um2_[i], pole_nm, FormatDomain(min_nm, max_nm)));
            }
        }
    }
}

// Schott TIE-29 / data-sheet coefficients for N-BK7 (the Zemax catalogue of
// 2017-01-20 as mirrored by refractiveindex.info, "formula 2", 0.3–2.5 µm).
SellmeierIor SellmeierIor::NBk7() {
    return SellmeierIor({1.03961212, 0.231792344, 1.01046945},
                        {0.00600069867, 0.0200179144, 103.560653}, 300.0, 2500.0,
                        "N-BK7 (Schott Sellmeier)");
}

// Schott's Sellmeier form n² = 1 + Σ B_i λ²/(λ² − C_i), λ in µm.
std::complex<double> SellmeierIor::EvaluateUnchecked(double wavelength_nm) const {
    const double l2 = (wavelength_nm * 1e-3) * (wavelength_nm * 1e-3);
    double n2 = 1.0;
    for (int i = 0; i < 3; ++i) n2 += b_[i] * l2 / (l2 - c_um2_[i]);
    if (!(n2 > 0.0) || !std::isfinite(n2)) {
        throw InvalidArgument(
            fmt::format("ior model '{}': n^2 = {} at {} nm (at or beyond a pole of the formula)",
                        name(), n2, wavelength_nm));
    }
    return std::sqrt(n2);
}

// ---------------------------------------------------------------------------
// TabulatedIor

// The validated samples, so that the base class gets a valid domain.
struct TabulatedIor::Checked {
    std::vector<double> wavelengths_nm, n, k;
    std::string name;
};

namespace {

// Validation of TabulatedIor's samples (InvalidArgument naming the index).
template <typename Checked>
Checked CheckTable(std::vector<double> wavelengths_nm, std::vector<double> n, std::vector<double> k,
                   std::string name) {
    if (name.empty()) name = "table";
    const std::size_t size = wavelengths_nm.size();
    if (size == 0) {
        throw InvalidArgument(fmt::format("ior model '{}': the table has no samples", name));
    }
    if (n.size() != size || (!k.empty() && k.size() != size)) {
        throw InvalidArgument(fmt::format("ior model '{}': {} wavelengths but {} n and {} k values",
                                          name, size, n.size(), k.size()));
    }
    if (k.empty()) k.assign(size, 0.0);
    for (std::size_t i = 0; i < size; ++i) {
        const double wl = wavelengths_nm[i];
        if (!std::isfinite(wl) || wl <= 0.0) {
            throw InvalidArgument(
                fmt::format("ior model '{}': wavelength[{}] = {} is not positive", name, i, wl));
        }
        if (i > 0 && !(wl > wavelengths_nm[i - 1])) {
            throw InvalidArgument(fmt::format(
                "ior model '{}': wavelength[{}] = {} nm is not greater than wavelength[{}] = {} nm "
                "(need strictly increasing wavelengths)",
                name, i, wl, i - 1, wavelengths_nm[i - 1]));
        }
        if (!std::isfinite(n[i]) || n[i] <= 0.0) {
            throw InvalidArgument(
                fmt::format("ior model '{}': n[{}] = {} is not > 0", name, i, n[i]));
        }
        if (!std::isfinite(k[i]) || k[i] < 0.0) {
            throw InvalidArgument(
                fmt::format("ior model '{}': k[{}] = {} is not >= 0", name, i, k[i]));
        }
    }
    return Checked{std::move(wavelengths_nm), std::move(n), std::move(k), std::move(name)};
}

}  // namespace

TabulatedIor::TabulatedIor(std::vector<double> wavelengths_nm, std::vector<double> n,
                           std::vector<double> k, std::string name)
    : TabulatedIor(CheckTable<Checked>(std::move(wavelengths_nm), std::move(n), std::move(k),
                                       std::move(name))) {}

TabulatedIor::TabulatedIor(Checked&& checked)
    : IorModel(checked.name, checked.wavelengths_nm.front(), checked.wavelengths_nm.back(),
               checked.wavelengths_nm.size() == 1,
               std::all_of(checked.k.begin(), checked.k.end(), [](double v) { return v == 0.0; })),
      wavelengths_nm_(std::move(checked.wavelengths_nm)),
      n_(std::move(checked.n)),
      k_(std::move(checked.k)) {}

TabulatedIor TabulatedIor::FromTable(const TextTable& table, std::string name) {
    if (table.rows.empty()) {
        throw DataError(
            fmt::format("{}: no data rows (expected wavelength_nm,n[,k])", table.source));
    }
    const std::size_t columns = table.Columns();
    if (columns < 2 || columns > 3) {
        throw DataError(fmt::format("{}: {} columns; expected 2 or 3 (wavelength_nm, n[, k])",
                                    table.Where(0), columns));
    }
    std::vector<double> wl, n, k;
    for (std::size_t r = 0; r < table.rows.size(); ++r) {
        const std::vector<double>& row = table.rows[r];
        if (row[0] <= 0.0) {
            throw DataError(
                fmt::format("{}: wavelength_nm = {} is not positive", table.Where(r), row[0]));
        }
        if (r > 0 && row[0] == wl.back()) {
            throw DataError(fmt::format(
                "{}: duplicate wavelength_nm = {} (also on line {})", table.Where(r), row[0],
                r - 1 < table.line_numbers.size() ? table.line_numbers[r - 1] : 0));
        }
        if (r > 0 && row[0] < wl.back()) {
            throw DataError(fmt::format(
                "{}: wavelength_nm = {} is below the previous row's {} (wavelengths must increase)",
                table.Where(r), row[0], wl.back()));
        }
        if (row[1] <= 0.0) {
            throw DataError(fmt::format("{}: n = {} is not > 0", table.Where(r), row[1]));
        }
        if (columns == 3 && row[2] < 0.0) {
            throw DataError(
                fmt::format("{}: k = {} is negative (k >= 0 absorbs; convention n + i*k)",
                            table.Where(r), row[2]));
        }
        wl.push_back(row[0]);
        n.push_back(row[1]);
        k.push_back(columns == 3 ? row[2] : 0.0);
    }
    return TabulatedIor(std::move(wl), std::move(n), std::move(k),
                        name.empty() ? fmt::format("table {}", table.source) : std::move(name));
}

TabulatedIor TabulatedIor::ReadCsv(const std::string& path, std::string name) {
    TextTableOptions options;
    options.min_columns = 2;
    options.max_columns = 3;
    return FromTable(ReadTextTable(path, options), std::move(name));
}

// Linear interpolation in n and k; outside the table (extrapolation allowed)
// the end values are held, since a straight-line extrapolation of measured
// optical constants can turn k negative.
std::complex<double> TabulatedIor::EvaluateUnchecked(double wavelength_nm) const {
    if (wavelength_nm <= wavelengths_nm_.front()) return {n_.front(), k_.front()};
    if (wavelength_nm >= wavelengths_nm_.back()) return {n_.back(), k_.back()};
    const auto it = std::upper_bound(wavelengths_nm_.begin(), wavelengths_nm_.end(), wavelength_nm);
    const std::size_t hi = static_cast<std::size_t>(it - wavelengths_nm_.begin());
    const std::size_t lo = hi - 1;
    const double t =
        (wavelength_nm - wavelengths_nm_[lo]) / (wavelengths_nm_[hi] - wavelengths_nm_[lo]);
    return {n_[lo] + t * (n_[hi] - n_[lo]), k_[lo] + t * (k_[hi] - k_[lo])};
}

// ---------------------------------------------------------------------------
// WaterIor

namespace {
constexpr double kWaterMinTemperatureC = 0.0;
constexpr double kWaterMaxTemperatureC = 30.0;
constexpr double kWaterMaxSalinity = 35.0;
}  // namespace

WaterIor::WaterIor(double temperature_c, double salinity_permille)
    : IorModel(fmt::format("water (Quan & Fry 1995, T = {} C, S = {} permille)", temperature_c,
                           salinity_permille),
               400.0, 700.0, false, true),
      temperature_c_(temperature_c),
      salinity_permille_(salinity_permille) {
    if (!(temperature_c >= kWaterMinTemperatureC && temperature_c <= kWaterMaxTemperatureC)) {
        throw InvalidArgument(fmt::format(
            "water (Quan & Fry 1995): temperature_c = {} is outside the fit's range [{}, {}] C",
            temperature_c, kWaterMinTemperatureC, kWaterMaxTemperatureC));
    }
    if (!(salinity_permille >= 0.0 && salinity_permille <= kWaterMaxSalinity)) {
        throw InvalidArgument(fmt::format(
            "water (Quan & Fry 1995): salinity_permille = {} is outside the fit's range [0, {}]",
            salinity_permille, kWaterMaxSalinity));
    }
}

// Quan & Fry 1995, Eq 3 (coefficients as in shared/REFERENCES.md):
// n = n0 + (n1 + n2 T + n3 T²) S + n4 T² + (n5 + n6 S + n7 T)/λ + n8/λ² + n9/λ³, λ in nm.
std::complex<double> WaterIor::EvaluateUnchecked(double wavelength_nm) const {
    constexpr double n0 = 1.31405, n1 = 1.779e-4, n2 = -1.05e-6, n3 = 1.6e-8, n4 = -2.02e-6,
                     n5 = 15.868, n6 = 0.01155, n7 = -0.00423, n8 = -4382.0, n9 = 1.1455e6;
    const double t = temperature_c_;
    const double s = salinity_permille_;
    const double l = wavelength_nm;
    return n0 + (n1 + n2 * t + n3 * t * t) * s + n4 * t * t + (n5 + n6 * s + n7 * t) / l +
           n8 / (l * l) + n9 / (l * l * l);
}

// ---------------------------------------------------------------------------
// Metals

TabulatedIor MetalIor(Metal metal) {
    std::string_view text;
    std::string source;
    std::string name;
    switch (metal) {
        case Metal::kGold:
            text = embedded::metal_au_johnson_christy_1972_csv();
            source = "metal_au_johnson_christy_1972.csv";
            name = "gold (Johnson & Christy 1972)";
            break;
        case Metal::kSilver:
            text = embedded::metal_ag_johnson_christy_1972_csv();
            source = "metal_ag_johnson_christy_1972.csv";
            name = "silver (Johnson & Christy 1972)";
            break;
        case Metal::kCopper:
            text = embedded::metal_cu_johnson_christy_1972_csv();
            source = "metal_cu_johnson_christy_1972.csv";
            name = "copper (Johnson & Christy 1972)";
            break;
        case Metal::kAluminium:
            text = embedded::metal_al_rakic_1995_csv();
            source = "metal_al_rakic_1995.csv";
            name = "aluminium (Rakic 1995)";
            break;
    }
    return TabulatedIor::FromTable(ParseTextTable(text, source), name);
}

// ---------------------------------------------------------------------------
// Spec parser

namespace {

std::string_view Trim(std::string_view s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
    return s;
}

bool ParseDouble(std::string_view text, double& value) {
    text = Trim(text);
    if (text.empty()) return false;
    const std::string s(text);
    errno = 0;
    char* end = nullptr;
    value = std::strtod(s.c_str(), &end);
    return end == s.c_str() + s.size() && errno != ERANGE && std::isfinite(value);
}

// Comma-separated numbers of `args`; InvalidArgument naming the spec, the
// expected fields and the one that does not parse.
std::vector<double> ParseNumbers(std::string_view spec, std::string_view args,
                                 std::string_view fields, std::size_t min_count,
                                 std::size_t max_count) {
    std::vector<double> values;
    if (!Trim(args).empty()) {
        std::size_t pos = 0;
        while (true) {
            const std::size_t comma = args.find(',', pos);
            const std::string_view field = args.substr(
                pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos);
            double v = 0.0;
            if (!ParseDouble(field, v)) {
                throw InvalidArgument(fmt::format(
                    "ior spec '{}': field {} ('{}') is not a finite number; expected {}", spec,
                    values.size() + 1, Trim(field), fields));
            }
            values.push_back(v);
            if (comma == std::string_view::npos) break;
            pos = comma + 1;
        }
    }
    if (values.size() < min_count || values.size() > max_count) {
        const std::string count = min_count == max_count
                                      ? fmt::format("{}", min_count)
                                      : fmt::format("{} to {}", min_count, max_count);
        throw InvalidArgument(fmt::format("ior spec '{}': expected {} number(s) {}, got {}", spec,
                                          count, fields, values.size()));
    }
    return values;
}

std::unique_ptr<IorModel> ParseUnconfigured(std::string_view spec) {
    const std::string_view trimmed = Trim(spec);
    if (trimmed.empty()) {
        throw InvalidArgument(
            fmt::format("ior spec is empty; valid names: {}", fmt::join(IorSpecNames(), ", ")));
    }
    double value = 0.0;
    if (ParseDouble(trimmed, value)) return std::make_unique<ConstantIor>(value);

    const std::size_t colon = trimmed.find(':');
    const std::string kind = ToLower(Trim(trimmed.substr(0, colon)));
    const bool has_args = colon != std::string_view::npos;
    const std::string_view args = has_args ? trimmed.substr(colon + 1) : std::string_view{};
    auto no_args = [&](std::unique_ptr<IorModel> model) {
        if (has_args) {
            throw InvalidArgument(
                fmt::format("ior spec '{}': preset '{}' takes no parameters", spec, kind));
        }
        return model;
    };

    if (kind == "constant") {
        const std::vector<double> v = ParseNumbers(spec, args, "n[,k]", 1, 2);
        return std::make_unique<ConstantIor>(v[0], v.size() > 1 ? v[1] : 0.0);
    }
    if (kind == "cauchy") {
        const std::vector<double> v =
            ParseNumbers(spec, args, "A,B[,C] (B in um^2, C in um^4)", 2, 3);
        return std::make_unique<CauchyIor>(v[0], v[1], v.size() > 2 ? v[2] : 0.0);
    }
    if (kind == "sellmeier") {
        const std::vector<double> v =
            ParseNumbers(spec, args, "B1,B2,B3,C1,C2,C3 (C in um^2)", 6, 6);
        return std::make_unique<SellmeierIor>(std::array<double, 3>{v[0], v[1], v[2]},
                                              std::array<double, 3>{v[3], v[4], v[5]});
    }
    if (kind == "table") {
        const std::string path(Trim(args));
        if (path.empty()) {
            throw InvalidArgument(fmt::format("ior spec '{}': expected table:FILE", spec));
        }
        return std::make_unique<TabulatedIor>(TabulatedIor::ReadCsv(path));
    }
    if (kind == "water") {
        const std::vector<double> v = ParseNumbers(
            spec, args, "T[,S] (temperature in C, salinity in permille)", has_args ? 1 : 0, 2);
        return std::make_unique<WaterIor>(v.empty() ? 20.0 : v[0], v.size() > 1 ? v[1] : 0.0);
    }
    if (kind == "bk7" || kind == "n-bk7")
        return no_args(std::make_unique<SellmeierIor>(SellmeierIor::NBk7()));
    if (kind == "vacuum") return no_args(std::make_unique<ConstantIor>(1.0, 0.0, "vacuum"));
    // Air's n - 1 ≈ 2.8e-4 in the visible is below what any tool here resolves;
    // the thesis takes air as 1.
    if (kind == "air") return no_args(std::make_unique<ConstantIor>(1.0, 0.0, "air"));
    // Thesis C2: oil droplets 1.50, milk fat 1.462, casein 1.503 (constants).
    if (kind == "oil") return no_args(std::make_unique<ConstantIor>(1.50, 0.0, "oil"));
    if (kind == "milk-fat") return no_args(std::make_unique<ConstantIor>(1.462, 0.0, "milk-fat"));
    if (kind == "casein") return no_args(std::make_unique<ConstantIor>(1.503, 0.0, "casein"));
    if (kind == "gold" || kind == "au")
        return no_args(std::make_unique<TabulatedIor>(MetalIor(Metal::kGold)));
    if (kind == "silver" || kind == "ag")
        return no_args(std::make_unique<TabulatedIor>(MetalIor(Metal::kSilver)));
    if (kind == "copper" || kind == "cu")
        return no_args(std::make_unique<TabulatedIor>(MetalIor(Metal::kCopper)));
    if (kind == "aluminium" || kind == "aluminum" || kind == "al") {
        return no_args(std::make_unique<TabulatedIor>(MetalIor(Metal::kAluminium)));
    }
    throw InvalidArgument(
        fmt::format("ior spec '{}': unknown name '{}'; valid names: {} (or a number)", spec, kind,
                    fmt::join(IorSpecNames(), ", ")));
}

}  // namespace

std::vector<std::string> IorSpecNames() {
    return {"constant", "cauchy", "sellmeier", "table",    "water",     "bk7",      "n-bk7",
            "vacuum",   "air",    "oil",       "milk-fat", "casein",    "gold",     "au",
            "silver",   "ag",     "copper",    "cu",       "aluminium", "aluminum", "al"};
}

std::unique_ptr<IorModel> ParseIorSpec(std::string_view spec, const IorParseOptions& options) {
    std::unique_ptr<IorModel> model = ParseUnconfigured(spec);
    model->set_extrapolation_allowed(options.allow_extrapolation);
    return model;
}

}  // namespace microscatter::spectral
