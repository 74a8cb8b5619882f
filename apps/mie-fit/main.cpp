// mie-fit: Lorenz–Mie efficiencies of a sphere, the µ′s spectrum of a size
// distribution, and the inverse fit of size distributions to a measured µ′s
// spectrum (C2). Parses, calls microscatter::mie, prints.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>

#include "microscatter/cli/cli.h"
#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "microscatter/mie/distribution.h"
#include "microscatter/mie/fit.h"
#include "microscatter/mie/presets.h"
#include "microscatter/mie/sphere.h"
#include "microscatter/plot/chart.h"
#include "microscatter/spectral/ior.h"

namespace ms = microscatter;
namespace mie = microscatter::mie;
namespace sp = microscatter::spectral;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kExitNotConverged = 6;

// "1.5", "1.5+0.1i", "1.5-0.1i" (either sign of the imaginary part means
// absorption; see sphere.h).
std::complex<double> ParseComplex(const std::string& text, const char* option) {
    std::size_t pos = 0;
    double re = 0.0, im = 0.0;
    auto fail = [&] {
        return ms::InvalidArgument(fmt::format(
            "{} '{}': expected a complex number like 1.5, 1.5-0.1i or 1.5+0.1i", option, text));
    };
    try {
        re = std::stod(text, &pos);
    } catch (const std::exception&) {
        throw fail();
    }
    if (pos < text.size()) {
        if (text.back() != 'i' || (text[pos] != '+' && text[pos] != '-')) throw fail();
        const std::string imag = text.substr(pos, text.size() - pos - 1);
        std::size_t used = 0;
        try {
            im = std::stod(imag, &used);
        } catch (const std::exception&) {
            throw fail();
        }
        if (used != imag.size()) throw fail();
    }
    return {re, im};
}

std::vector<double> ParseNumbers(const std::string& text, std::size_t count,
                                 const std::string& what) {
    std::vector<double> out;
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t comma = text.find(',', start);
        const std::string field =
            text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        std::size_t used = 0;
        double v = 0.0;
        try {
            v = std::stod(field, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != field.size() || !std::isfinite(v)) {
            throw ms::InvalidArgument(
                fmt::format("{}: field {} '{}' is not a number", what, out.size() + 1, field));
        }
        out.push_back(v);
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    if (out.size() != count) {
        throw ms::InvalidArgument(
            fmt::format("{}: {} numbers given, {} expected", what, out.size(), count));
    }
    return out;
}

struct ModeSpec {
    std::string name;
    double a = 0.0, b = 0.0, c = 0.0;
};

// NAME:v,mean_um,std_um
ModeSpec ParseModeSpec(const std::string& text) {
    const std::size_t colon = text.find(':');
    if (colon == std::string::npos || colon == 0) {
        throw ms::InvalidArgument(fmt::format(
            "--mode '{}': expected NAME:v,mean_um,std_um (e.g. casein:0.04,0.1,0.03)", text));
    }
    ModeSpec m;
    m.name = text.substr(0, colon);
    const auto v = ParseNumbers(text.substr(colon + 1), 3, fmt::format("--mode '{}'", text));
    m.a = v[0];
    m.b = v[1];
    m.c = v[2];
    return m;
}

// --index NAME=SPEC entries.
std::map<std::string, std::shared_ptr<const sp::IorModel>> ParseIndices(
    const std::vector<std::string>& entries, bool extrapolate) {
    std::map<std::string, std::shared_ptr<const sp::IorModel>> out;
    sp::IorParseOptions options;
    options.allow_extrapolation = extrapolate;
    for (const auto& e : entries) {
        const std::size_t eq = e.find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 == e.size()) {
            throw ms::InvalidArgument(fmt::format(
                "--index '{}': expected NAME=SPEC (e.g. fat=1.46 or oil=table:oil.csv)", e));
        }
        out[e.substr(0, eq)] = sp::ParseIorSpec(e.substr(eq + 1), options);
    }
    return out;
}

std::shared_ptr<const sp::IorModel> IndexForMode(
    const std::string& name,
    const std::map<std::string, std::shared_ptr<const sp::IorModel>>& indices, bool extrapolate) {
    const auto it = indices.find(name);
    if (it != indices.end()) return it->second;
    // The named defaults are constants (valid at every wavelength).
    (void)extrapolate;
    return mie::DefaultIndexForMode(name);
}

// The host: "water" by default, extrapolated beyond Quan & Fry's 400–700 nm
// as C2 does (noted in the output); a named --host is strict unless
// --extrapolate.
struct Host {
    std::shared_ptr<sp::IorModel> model;
    std::string note;
};

Host MakeHost(const std::string& spec, bool given, bool extrapolate,
              const std::vector<double>& wavelengths_nm) {
    sp::IorParseOptions options;
    options.allow_extrapolation = extrapolate;
    Host h;
    h.model = sp::ParseIorSpec(spec, options);
    if (!given && !extrapolate) {
        bool outside = false;
        for (double w : wavelengths_nm) outside = outside || !h.model->InDomain(w);
        if (outside) {
            h.model->set_extrapolation_allowed(true);
            h.note = fmt::format(
                "host {} is extrapolated outside its fitted range {}–{} nm (as in C2); give "
                "--host to choose another model",
                h.model->name(), h.model->min_nm(), h.model->max_nm());
        }
    }
    return h;
}

std::vector<double> WavelengthGrid(double from, double to, double step) {
    if (!(from > 0.0) || !(to >= from) || !(step > 0.0) || !std::isfinite(to)) {
        throw ms::InvalidArgument(fmt::format(
            "--from {} --to {} --step {}: need 0 < from <= to and step > 0", from, to, step));
    }
    std::vector<double> wl;
    const auto count = static_cast<long>(std::floor((to - from) / step + 1e-9));
    if (count > 100000) throw ms::InvalidArgument("--step: more than 100000 wavelengths");
    for (long i = 0; i <= count; ++i) wl.push_back(from + step * static_cast<double>(i));
    return wl;
}

json ModeJson(const mie::LognormalMode& m) {
    const auto number = mie::NumberMeanStd(m);
    return {{"name", m.name},
            {"index", m.index->name()},
            {"v", m.volume_fraction},
            {"mean_um", m.mean_um},
            {"std_um", m.std_um},
            {"number_density_per_um3", mie::TotalNumberDensity(m)},
            {"number_mean_um", number.mean_um},
            {"number_std_um", number.std_um}};
}

json Finite(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// ---------------------------------------------------------------- sphere
struct SphereArgs {
    std::string m;
    double x = 0.0;
    int angles = 0;
    bool json = false;
};

void RunSphere(const SphereArgs& a) {
    const std::complex<double> m = ParseComplex(a.m, "--m");
    if (a.angles < 0 || a.angles > 100000) {
        throw ms::InvalidArgument(fmt::format("--angles {}: must be in [0, 100000]", a.angles));
    }
    const mie::MieCoefficients c = mie::ComputeMieCoefficients(m, a.x);
    const mie::MieEfficiencies q = mie::EfficienciesFromCoefficients(c, a.x);
    std::vector<double> mu, theta;
    for (int i = 0; i <= a.angles && a.angles > 0; ++i) {
        theta.push_back(180.0 * i / a.angles);
        mu.push_back(std::cos(theta.back() * kPi / 180.0));
    }
    const auto s =
        mu.empty() ? std::vector<mie::ScatteringAmplitudes>{} : mie::SphereAmplitudes(m, a.x, mu);
    const auto p = mu.empty() ? std::vector<double>{} : mie::PhaseFunction(m, a.x, mu);
    if (a.json) {
        json angles = json::array();
        for (std::size_t i = 0; i < mu.size(); ++i) {
            angles.push_back({{"theta_deg", theta[i]},
                              {"S1", {s[i].s1.real(), s[i].s1.imag()}},
                              {"S2", {s[i].s2.real(), s[i].s2.imag()}},
                              {"phase_per_sr", p[i]}});
        }
        ms::cli::PrintJson({{"m", {m.real(), std::abs(m.imag())}},
                            {"x", a.x},
                            {"terms", q.terms},
                            {"small_particle_series", c.small_particle_series},
                            {"Qext", q.qext},
                            {"Qsca", q.qsca},
                            {"Qabs", q.qabs},
                            {"Qback", q.qback},
                            {"g", q.g},
                            {"angles", angles}});
        return;
    }
    fmt::print("m = {}{:+}i (absorbing k = {}), x = {}: {} terms{}\n", m.real(), m.imag(),
               std::abs(m.imag()), a.x, q.terms,
               c.small_particle_series ? " (small-particle series)" : "");
    fmt::print("Qext   {:.8g}\nQsca   {:.8g}\nQabs   {:.8g}\nQback  {:.8g}\ng      {:.8g}\n",
               q.qext, q.qsca, q.qabs, q.qback, q.g);
    if (!mu.empty()) {
        fmt::print("\n{:>9} {:>14} {:>14} {:>14} {:>14} {:>14}\n", "theta_deg", "Re S1", "Im S1",
                   "Re S2", "Im S2", "p (1/sr)");
        for (std::size_t i = 0; i < mu.size(); ++i) {
            fmt::print("{:>9.3f} {:>14.7g} {:>14.7g} {:>14.7g} {:>14.7g} {:>14.7g}\n", theta[i],
                       s[i].s1.real(), s[i].s1.imag(), s[i].s2.real(), s[i].s2.imag(), p[i]);
        }
        fmt::print("(S in the exp(-iωt) convention; MIEV0 prints their complex conjugates)\n");
    }
}

// ---------------------------------------------------------------- forward
struct ForwardArgs {
    std::vector<std::string> modes;
    std::vector<std::string> indices;
    std::string modes_json;
    bool number = false;
    double from_nm = 465.0, to_nm = 945.0, step_nm = 5.0;
    std::string host = "water";
    bool host_given = false;
    bool extrapolate = false;
    double tolerance = 1e-5;
    std::string output;
    std::string plot;
    bool json = false;
};

std::vector<mie::LognormalMode> BuildModes(const std::vector<std::string>& specs,
                                           const std::vector<std::string>& index_specs, bool number,
                                           bool extrapolate) {
    const auto indices = ParseIndices(index_specs, extrapolate);
    std::vector<mie::LognormalMode> modes;
    for (const auto& text : specs) {
        const ModeSpec s = ParseModeSpec(text);
        auto index = IndexForMode(s.name, indices, extrapolate);
        if (number) {
            modes.push_back(mie::ModeFromNumberDistribution(s.name, index, s.a, s.b, s.c));
        } else {
            mie::LognormalMode m;
            m.name = s.name;
            m.index = index;
            m.volume_fraction = s.a;
            m.mean_um = s.b;
            m.std_um = s.c;
            mie::ValidateMode(m);
            modes.push_back(m);
        }
    }
    return modes;
}

// --modes-json FILE: [{"name": "casein", "v": 0.04, "mean_um": 0.1, "std_um":
// 0.03, "index": "1.503"}, ...] ("index" optional, as --index).
std::vector<mie::LognormalMode> ModesFromJson(const std::string& path, bool extrapolate) {
    const std::string text = ms::ReadFileToString(path);
    json doc;
    try {
        doc = json::parse(text);
    } catch (const json::exception& e) {
        throw ms::DataError(fmt::format("{}: not valid JSON: {}", path, e.what()));
    }
    if (!doc.is_array() || doc.empty()) {
        throw ms::DataError(fmt::format("{}: expected a non-empty array of modes", path));
    }
    std::vector<mie::LognormalMode> modes;
    sp::IorParseOptions options;
    options.allow_extrapolation = extrapolate;
    for (std::size_t i = 0; i < doc.size(); ++i) {
        const json& j = doc[i];
        auto field = [&](const char* key) {
            if (!j.is_object() || !j.contains(key) || !j[key].is_number()) {
                throw ms::DataError(
                    fmt::format("{}: mode {}: '{}' is missing or not a number", path, i + 1, key));
            }
            return j[key].get<double>();
        };
        if (!j.is_object() || !j.contains("name") || !j["name"].is_string()) {
            throw ms::DataError(fmt::format("{}: mode {}: 'name' is missing", path, i + 1));
        }
        mie::LognormalMode m;
        m.name = j["name"].get<std::string>();
        m.volume_fraction = field("v");
        m.mean_um = field("mean_um");
        m.std_um = field("std_um");
        if (j.contains("index")) {
            if (!j["index"].is_string()) {
                throw ms::DataError(
                    fmt::format("{}: mode {}: 'index' must be a spec string", path, i + 1));
            }
            m.index = sp::ParseIorSpec(j["index"].get<std::string>(), options);
        } else {
            m.index = mie::DefaultIndexForMode(m.name);
        }
        mie::ValidateMode(m);
        modes.push_back(m);
    }
    return modes;
}

void RunForward(const ForwardArgs& a) {
    const auto wl = WavelengthGrid(a.from_nm, a.to_nm, a.step_nm);
    auto modes = BuildModes(a.modes, a.indices, a.number, a.extrapolate);
    if (!a.modes_json.empty()) {
        for (auto& m : ModesFromJson(a.modes_json, a.extrapolate)) modes.push_back(m);
    }
    if (modes.empty())
        throw ms::InvalidArgument("forward: give at least one --mode or --modes-json");
    const Host host = MakeHost(a.host, a.host_given, a.extrapolate, wl);
    if (!a.output.empty()) ms::CheckOutputPath(a.output);
    if (!a.plot.empty()) ms::CheckOutputPath(a.plot);
    mie::BulkOptions options;
    options.relative_tolerance = a.tolerance;
    const mie::BulkResult r = mie::ComputeBulkProperties(modes, *host.model, wl, options);
    if (!host.note.empty()) std::cerr << "mie-fit: note: " << host.note << "\n";
    if (!r.converged) {
        std::cerr << fmt::format(
            "mie-fit: warning: the radius quadrature did not reach {} everywhere\n", a.tolerance);
    }
    std::string csv = "wavelength_nm,mus_prime_per_cm,mus_per_cm,mua_per_cm,g";
    for (const auto& m : modes) csv += ",mus_prime_" + m.name + "_per_cm";
    csv += "\n";
    for (const auto& b : r.spectrum) {
        csv += fmt::format("{:g},{:.8g},{:.8g},{:.8g},{:.8g}", b.wavelength_nm, b.mus_prime_per_cm,
                           b.mus_per_cm, b.mua_per_cm, b.g);
        for (double v : b.mode_mus_prime_per_cm) csv += fmt::format(",{:.8g}", v);
        csv += "\n";
    }
    if (!a.output.empty()) ms::WriteFileAtomically(a.output, csv);
    if (!a.plot.empty()) {
        ms::plot::Chart chart;
        chart.SetTitle("Reduced scattering coefficient (C2 Eq. 1)")
            .SetXLabel("wavelength λ (nm)")
            .SetYLabel("µ'_{s} (cm^{-1})");
        std::vector<double> x, y;
        for (const auto& b : r.spectrum) {
            x.push_back(b.wavelength_nm);
            y.push_back(b.mus_prime_per_cm);
        }
        chart.AddSeries("total", x, y);
        for (std::size_t k = 0; k < modes.size() && modes.size() > 1; ++k) {
            std::vector<double> yk;
            for (const auto& b : r.spectrum) yk.push_back(b.mode_mus_prime_per_cm[k]);
            ms::plot::SeriesStyle dashed;
            dashed.dashed = true;
            chart.AddSeries(modes[k].name, x, yk, dashed);
        }
        chart.WritePng(a.plot, 900, 600);
    }
    if (a.json) {
        json spectrum = json::array();
        for (const auto& b : r.spectrum) {
            spectrum.push_back({{"wavelength_nm", b.wavelength_nm},
                                {"mus_prime_per_cm", b.mus_prime_per_cm},
                                {"mus_per_cm", b.mus_per_cm},
                                {"mua_per_cm", b.mua_per_cm},
                                {"g", b.g},
                                {"modes_mus_prime_per_cm", b.mode_mus_prime_per_cm},
                                {"quadrature_error", b.quadrature_error}});
        }
        json jm = json::array();
        for (const auto& m : modes) jm.push_back(ModeJson(m));
        ms::cli::PrintJson({{"host", host.model->name()},
                            {"notes", host.note.empty() ? json::array() : json::array({host.note})},
                            {"modes", jm},
                            {"radius_points", r.radius_points},
                            {"converged", r.converged},
                            {"truncated_volume_fraction", r.truncated_volume_fraction},
                            {"spectrum", spectrum}});
    } else if (a.output.empty()) {
        std::cout << csv;
    } else {
        fmt::print("{} wavelengths, {}–{} nm, written to {}\n", wl.size(), wl.front(), wl.back(),
                   a.output);
    }
}

// ---------------------------------------------------------------- fit
struct FitArgs {
    std::string spectrum;
    std::string preset;
    std::vector<std::string> modes;
    std::vector<std::string> indices;
    std::string modes_json;
    std::string method = "ceres";
    int starts = 32;
    std::uint64_t seed = 1;
    double min_cv = 0.1;
    double max_cv = 2.0;
    double mean_range = 10.0;
    bool fix_v = false;
    std::string loss = "none";
    bool per_mm = false;
    std::string host = "water";
    bool host_given = false;
    bool extrapolate = false;
    double quadrature_tolerance = 1e-3;
    int max_iterations = 200;
    std::string output_dir;
    bool json = false;
};

mie::RobustLoss ParseLoss(const std::string& text, double& scale) {
    const std::size_t colon = text.find(':');
    const std::string name = text.substr(0, colon);
    scale = 1.0;
    if (colon != std::string::npos) {
        scale = ParseNumbers(text.substr(colon + 1), 1, "--loss '" + text + "'")[0];
    }
    if (name == "none") return mie::RobustLoss::kNone;
    if (name == "huber") return mie::RobustLoss::kHuber;
    if (name == "cauchy") return mie::RobustLoss::kCauchy;
    if (name == "soft-l1") return mie::RobustLoss::kSoftL1;
    throw ms::InvalidArgument(fmt::format(
        "--loss '{}': expected none, huber, cauchy or soft-l1, optionally ':SCALE'", text));
}

int RunFit(const FitArgs& a) {
    // Everything is validated before any work.
    mie::FitOptions options;
    if (a.method == "ceres") {
        options.method = mie::FitMethod::kCeres;
    } else if (a.method == "nelder-mead") {
        options.method = mie::FitMethod::kNelderMead;
    } else {
        throw ms::InvalidArgument(
            fmt::format("--method '{}': expected ceres or nelder-mead", a.method));
    }
    options.starts = a.starts;
    options.seed = a.seed;
    options.min_cv = a.min_cv;
    options.max_cv = a.max_cv;
    options.mean_range = a.mean_range;
    options.fix_volume_fractions = a.fix_v;
    options.loss = ParseLoss(a.loss, options.loss_scale);
    options.quadrature_tolerance = a.quadrature_tolerance;
    options.max_iterations = a.max_iterations;

    std::vector<mie::LognormalMode> guess;
    std::string description;
    if (!a.preset.empty()) {
        const mie::MaterialPreset preset = mie::FindPreset(a.preset);
        guess = preset.modes;
        description = preset.description;
    }
    // --modes-json, then --mode, replace the preset's mode of that name, or add one.
    auto extra = a.modes_json.empty() ? std::vector<mie::LognormalMode>{}
                                      : ModesFromJson(a.modes_json, a.extrapolate);
    for (auto& m : BuildModes(a.modes, a.indices, false, a.extrapolate)) extra.push_back(m);
    for (const auto& m : extra) {
        bool replaced = false;
        for (auto& g : guess) {
            if (g.name == m.name) {
                if (!a.modes_json.empty()) g.index = m.index;
                g.volume_fraction = m.volume_fraction;
                g.mean_um = m.mean_um;
                g.std_um = m.std_um;
                replaced = true;
            }
        }
        if (!replaced) guess.push_back(m);
    }
    if (guess.empty()) throw ms::InvalidArgument("fit: give --preset or at least one --mode");

    const mie::MeasuredSpectrum spectrum = mie::MeasuredSpectrum::ReadCsv(a.spectrum, a.per_mm);
    const Host host = MakeHost(a.host, a.host_given, a.extrapolate, spectrum.wavelength_nm);
    std::string json_path, csv_path, fit_png, volume_png, number_png;
    if (!a.output_dir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(a.output_dir, ec);
        if (ec) {
            throw ms::IoError(
                fmt::format("-o '{}': cannot create the folder: {}", a.output_dir, ec.message()));
        }
        const std::filesystem::path dir(a.output_dir);
        json_path = (dir / "fit.json").string();
        csv_path = (dir / "fitted_spectrum.csv").string();
        fit_png = (dir / "fit.png").string();
        volume_png = (dir / "size_by_volume.png").string();
        number_png = (dir / "size_by_number.png").string();
        for (const auto& p : {json_path, csv_path, fit_png, volume_png, number_png}) {
            ms::CheckOutputPath(p);
        }
    }
    if (!host.note.empty()) std::cerr << "mie-fit: note: " << host.note << "\n";

    const mie::FitResult r = mie::FitSpectrum(spectrum, guess, *host.model, options);
    const std::size_t n = spectrum.size(), p = r.parameter_names.size();

    json modes = json::array();
    std::vector<mie::LognormalMode> fitted;
    for (std::size_t k = 0; k < r.modes.size(); ++k) {
        mie::LognormalMode m = guess[k];
        m.volume_fraction = r.modes[k].v;
        m.mean_um = r.modes[k].mean_um;
        m.std_um = r.modes[k].std_um;
        fitted.push_back(m);
        json j = ModeJson(m);
        j["v_se"] = Finite(r.modes[k].v_se);
        j["mean_se_um"] = Finite(r.modes[k].mean_se);
        j["std_se_um"] = Finite(r.modes[k].std_se);
        j["initial"] = {guess[k].volume_fraction, guess[k].mean_um, guess[k].std_um};
        modes.push_back(j);
    }
    json minima = json::array();
    for (const auto& m : r.minima) {
        json mm = json::array();
        for (const auto& f : m.modes) {
            mm.push_back(
                {{"name", f.name}, {"v", f.v}, {"mean_um", f.mean_um}, {"std_um", f.std_um}});
        }
        minima.push_back(
            {{"cost", m.cost}, {"starts", m.starts}, {"converged", m.converged}, {"modes", mm}});
    }
    json correlation = json::array();
    for (std::size_t i = 0; i < p && r.covariance_available; ++i) {
        correlation.push_back(
            std::vector<double>(r.correlation.begin() + static_cast<long>(i * p),
                                r.correlation.begin() + static_cast<long>((i + 1) * p)));
    }
    json notes = json::array();
    if (!host.note.empty()) notes.push_back(host.note);
    const json out = {
        {"spectrum", a.spectrum},
        {"points", n},
        {"preset", a.preset.empty() ? json(nullptr) : json(a.preset)},
        {"description", description},
        {"host", host.model->name()},
        {"method", a.method},
        {"starts", a.starts},
        {"seed", a.seed},
        {"bounds",
         {{"min_cv", a.min_cv},
          {"max_cv", a.max_cv},
          {"mean_range", a.mean_range},
          {"fix_v", a.fix_v}}},
        {"weights", spectrum.sigma_per_cm.empty() ? "relative (no sigma column)" : "1/sigma"},
        {"modes", modes},
        {"cost", r.cost},
        {"rms_relative", r.rms_relative},
        {"reduced_chi2", r.reduced_chi2},
        {"converged", r.converged},
        {"solver_message", r.solver_message},
        {"minima", minima},
        {"chosen_minimum", 0},
        {"covariance_available", r.covariance_available},
        {"parameter_names", r.parameter_names},
        {"correlation", correlation},
        {"condition_number", Finite(r.condition_number)},
        {"ill_conditioned", r.ill_conditioned},
        {"warnings", r.warnings},
        {"notes", notes},
        {"quadrature_error", r.quadrature_error},
        {"kernel_points", r.kernel_points},
        {"iterations", r.iterations},
        {"seconds", r.seconds},
        {"kernel_seconds", r.kernel_seconds},
    };

    if (!a.output_dir.empty()) {
        ms::WriteFileAtomically(json_path, out.dump(2) + "\n");
        std::string csv = "wavelength_nm,measured_per_cm,sigma_per_cm,fitted_per_cm";
        for (const auto& m : guess) csv += "," + m.name + "_per_cm";
        csv += "\n";
        for (std::size_t i = 0; i < n; ++i) {
            csv += fmt::format(
                "{:g},{:.8g},{},{:.8g}", spectrum.wavelength_nm[i], spectrum.mus_prime_per_cm[i],
                spectrum.sigma_per_cm.empty() ? std::string()
                                              : fmt::format("{:.8g}", spectrum.sigma_per_cm[i]),
                r.fitted_per_cm[i]);
            for (const auto& part : r.mode_fitted_per_cm) csv += fmt::format(",{:.8g}", part[i]);
            csv += "\n";
        }
        ms::WriteFileAtomically(csv_path, csv);

        // Measured against fitted µ′s with each mode's part (C2 Figs. 4–5).
        ms::plot::Chart chart;
        chart.SetTitle(fmt::format("µ'_{{s}} fit{}", a.preset.empty() ? "" : ": " + a.preset))
            .SetXLabel("wavelength λ (nm)")
            .SetYLabel("µ'_{s} (cm^{-1})");
        ms::plot::SeriesStyle markers;
        markers.line = false;
        markers.marker = ms::plot::Marker::kCircle;
        chart.AddSeries("measured", spectrum.wavelength_nm, spectrum.mus_prime_per_cm, markers);
        chart.AddSeries("fit", spectrum.wavelength_nm, r.fitted_per_cm);
        for (std::size_t k = 0; k < guess.size() && guess.size() > 1; ++k) {
            ms::plot::SeriesStyle dashed;
            dashed.dashed = true;
            chart.AddSeries(guess[k].name, spectrum.wavelength_nm, r.mode_fitted_per_cm[k], dashed);
        }
        chart.WritePng(fit_png, 900, 600);

        // Fitted size distributions by volume and by number (C2 Figs. 6–8).
        double lo = 1e30, hi = 0.0;
        for (const auto& m : fitted) {
            const auto s = mie::ShapeFromMeanStd(m.mean_um, m.std_um);
            const double number_alpha = s.alpha - 3.0 * s.beta * s.beta;
            lo = std::min(lo, std::exp(number_alpha - 3.5 * s.beta));
            hi = std::max(hi, std::exp(s.alpha + 3.5 * s.beta));
        }
        std::vector<double> radii;
        for (int i = 0; i <= 400; ++i) radii.push_back(lo * std::pow(hi / lo, i / 400.0));
        ms::plot::Chart volume, number;
        volume.SetTitle("Fitted size distribution by volume")
            .SetXLabel("radius r (µm)")
            .SetYLabel("volume fraction per ln r, dv/dln r")
            .SetXScale(ms::plot::AxisScale::kLog10);
        number.SetTitle("Fitted size distribution by number")
            .SetXLabel("radius r (µm)")
            .SetYLabel("number density per ln r (µm^{-3})")
            .SetXScale(ms::plot::AxisScale::kLog10)
            .SetYScale(ms::plot::AxisScale::kLog10);
        for (const auto& m : fitted) {
            std::vector<double> dv, dn;
            for (double rr : radii) {
                dv.push_back(mie::VolumeFrequency(m, rr) * rr);
                const double nd = mie::NumberDensity(m, rr) * rr;
                dn.push_back(nd > 1e-12 * mie::TotalNumberDensity(m) ? nd : std::nan(""));
            }
            volume.AddSeries(m.name, radii, dv);
            number.AddSeries(m.name, radii, dn);
        }
        volume.WritePng(volume_png, 900, 600);
        number.WritePng(number_png, 900, 600);
    }

    for (const auto& w : r.warnings) std::cerr << "mie-fit: warning: " << w << "\n";
    if (!r.converged) {
        std::cerr << "mie-fit: error: the fit did not converge (" << r.solver_message
                  << "); the results so far are reported\n";
    }
    if (a.json) {
        ms::cli::PrintJson(out);
    } else {
        fmt::print("{}: {} points, {} mode(s), {} from {} start(s): {}\n", a.spectrum, n,
                   guess.size(), a.method, a.starts, r.converged ? "converged" : "NOT converged");
        fmt::print("{:<10} {:>22} {:>22} {:>22}\n", "mode", "v", "mean µ (µm)", "std σ (µm)");
        for (const auto& m : r.modes) {
            auto cell = [](double v, double se) {
                return std::isfinite(se) ? fmt::format("{:.4g} ± {:.2g}", v, se)
                                         : fmt::format("{:.4g} ± ?", v);
            };
            fmt::print("{:<10} {:>22} {:>22} {:>22}\n", m.name, cell(m.v, m.v_se),
                       cell(m.mean_um, m.mean_se), cell(m.std_um, m.std_se));
        }
        fmt::print("rms relative residual {:.3g}, reduced χ² {:.3g}, condition number {:.3g}\n",
                   r.rms_relative, r.reduced_chi2, r.condition_number);
        fmt::print("{} distinct minima (cost, starts):", r.minima.size());
        for (std::size_t i = 0; i < r.minima.size() && i < 8; ++i) {
            fmt::print(" {:.5g}×{}{}", r.minima[i].cost, r.minima[i].starts,
                       i == 0 ? " (chosen)" : "");
        }
        fmt::print("{}\n", r.minima.size() > 8 ? " ..." : "");
        fmt::print("time {:.3f} s ({:.3f} s kernel)\n", r.seconds, r.kernel_seconds);
        if (!a.output_dir.empty()) fmt::print("results in {}\n", a.output_dir);
    }
    return r.converged ? ms::cli::kExitOk : kExitNotConverged;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{
        "Lorenz–Mie scattering and particle sizing from reduced-scattering spectra (thesis C2).\n"
        "Wavelengths in nm (vacuum), radii in µm, coefficients in cm⁻¹. Refractive indices are\n"
        "n+ik with k >= 0 absorbing; n-ik is read as the same sphere.",
        "mie-fit"};
    ms::cli::ConfigureApp(app);
    app.footer(ms::cli::ExitCodesHelp() +
               "  6  fit: the solver did not converge (what it has is still written)\n");
    app.require_subcommand(1);

    SphereArgs sphere;
    auto* sphere_cmd =
        app.add_subcommand("sphere", "Qext, Qsca, Qabs, Qback, g (and S1, S2, phase) of a sphere");
    sphere_cmd->add_option("--m", sphere.m, "relative index, e.g. 1.5, 1.5-0.1i")->required();
    sphere_cmd->add_option("--x", sphere.x, "size parameter 2π r n_host / λ")->required();
    sphere_cmd->add_option("--angles", sphere.angles,
                           "also tabulate S1, S2 and the phase function at N+1 angles 0..180°");
    sphere_cmd->add_flag("--json", sphere.json, "machine-readable output");

    std::string iors;
    for (const auto& n : sp::IorSpecNames()) iors += (iors.empty() ? "" : ", ") + n;
    std::string presets;
    for (const auto& n : mie::PresetNames()) presets += (presets.empty() ? "" : ", ") + n;

    ForwardArgs forward;
    auto* forward_cmd = app.add_subcommand(
        "forward", "The µ′s, µs, µa, g spectrum of lognormal size distributions (CSV)");
    forward_cmd->add_option(
        "--mode", forward.modes,
        "NAME:v,mean_um,std_um (volume frequency, C2 Eq. 3-4); repeatable. NAME "
        "casein, fat, oil[N] get C2's indices; others need --index");
    forward_cmd->add_option("--modes-json", forward.modes_json,
                            "modes from a JSON array of {name, v, mean_um, std_um[, index]}");
    forward_cmd->add_option(
        "--index", forward.indices,
        "NAME=SPEC refractive index of a mode (spec as in 'spectral ior': " + iors + ")");
    forward_cmd->add_flag("--number", forward.number,
                          "--mode values are number density (µm⁻³), number mean and std (µm)");
    forward_cmd->add_option("--from", forward.from_nm, "first wavelength (nm)");
    forward_cmd->add_option("--to", forward.to_nm, "last wavelength (nm)");
    forward_cmd->add_option("--step", forward.step_nm, "wavelength step (nm)");
    auto* fhost = forward_cmd->add_option("--host", forward.host,
                                          "host index (default water, Quan & Fry 1995, 20 °C)");
    forward_cmd->add_flag("--extrapolate", forward.extrapolate,
                          "evaluate index models outside their domains");
    forward_cmd->add_option("--tolerance", forward.tolerance,
                            "relative error of the radius quadrature");
    forward_cmd->add_option("-o,--output", forward.output, "write the CSV here (else stdout)");
    forward_cmd->add_option("--plot", forward.plot, "draw µ′s and each mode's part (.png)");
    forward_cmd->add_flag("--json", forward.json, "machine-readable output");

    FitArgs fit;
    auto* fit_cmd = app.add_subcommand("fit",
                                       "Fit lognormal size distributions to a µ′s spectrum (CSV "
                                       "wavelength_nm,mus_prime_per_cm[,sigma])");
    fit_cmd->add_option("spectrum", fit.spectrum, "measured spectrum CSV")->required();
    fit_cmd->add_option("--preset", fit.preset,
                        "C2 material: initial guesses (Table 2) and indices. Names: " + presets);
    fit_cmd->add_option("--mode", fit.modes,
                        "NAME:v,mean_um,std_um initial guess; replaces the preset's mode NAME or "
                        "adds one; repeatable");
    fit_cmd->add_option("--index", fit.indices, "NAME=SPEC refractive index of a mode");
    fit_cmd->add_option("--modes-json", fit.modes_json,
                        "initial guesses from a JSON array of {name, v, mean_um, std_um[, index]}");
    fit_cmd->add_option("--method", fit.method, "ceres (trust region) or nelder-mead (C2's)");
    fit_cmd->add_option("--starts", fit.starts, "starts: the guess and a seeded spread around it");
    fit_cmd->add_option("--seed", fit.seed, "seed of the spread of starts");
    fit_cmd->add_option("--min-cv", fit.min_cv, "lower bound of σ/µ (C2 §4 suggests 0.3)");
    fit_cmd->add_option("--max-cv", fit.max_cv, "upper bound of σ/µ");
    fit_cmd->add_option("--mean-range", fit.mean_range, "µ may move this factor from its guess");
    fit_cmd->add_flag("--fix-v", fit.fix_v, "hold the volume fractions at their initial values");
    fit_cmd->add_option("--loss", fit.loss, "robust loss: none, huber, cauchy, soft-l1[:SCALE]");
    fit_cmd->add_flag("--per-mm", fit.per_mm, "the spectrum's µ′s (and sigma) are in mm⁻¹");
    auto* host_opt = fit_cmd->add_option("--host", fit.host,
                                         "host index (default water, Quan & Fry 1995, 20 °C)");
    fit_cmd->add_flag("--extrapolate", fit.extrapolate,
                      "evaluate index models outside their domains");
    fit_cmd->add_option("--quadrature-tolerance", fit.quadrature_tolerance,
                        "relative error allowed from the radius quadrature");
    fit_cmd->add_option("--max-iterations", fit.max_iterations,
                        "per start (Nelder-Mead: × parameters)");
    fit_cmd->add_option("-o,--output", fit.output_dir,
                        "folder for fit.json, fitted_spectrum.csv, fit.png, size_by_volume.png, "
                        "size_by_number.png");
    fit_cmd->add_flag("--json", fit.json, "machine-readable output on stdout");

    int status = ms::cli::kExitOk;
    const int rc = ms::cli::Run(app, argc, argv, [&] {
        if (sphere_cmd->parsed()) RunSphere(sphere);
        if (forward_cmd->parsed()) {
            forward.host_given = fhost->count() > 0;
            RunForward(forward);
        }
        if (fit_cmd->parsed()) {
            fit.host_given = host_opt->count() > 0;
            status = RunFit(fit);
        }
    });
    return rc != ms::cli::kExitOk ? rc : status;
}
