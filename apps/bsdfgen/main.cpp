// bsdfgen: tabulated BSDFs of explicit microgeometries (thesis C5), by path
// tracing (geometric optics GS/GM). Parses, calls microscatter::bsdf, prints.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>

#include "distributed.h"
#include "export_command.h"
#include "microscatter/bsdf/analyze.h"
#include "microscatter/bsdf/file.h"
#include "microscatter/bsdf/folder.h"
#include "microscatter/bsdf/pictures.h"
#include "microscatter/bsdf/simulate.h"
#include "microscatter/cli/cli.h"
#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "microscatter/core/strings.h"
#include "microscatter/image/image.h"
#include "microscatter/microgeom/io.h"
#include "microscatter/microgeom/metrics.h"
#include "microscatter/microgeom/procedural.h"
#include "microscatter/spectral/spectrum.h"

namespace ms = microscatter;
namespace mg = microscatter::microgeom;
namespace bs = microscatter::bsdf;

namespace {

double Seconds(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

double ParseNumber(const std::string& text, const std::string& field) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end == text.c_str() || *end != '\0' || !std::isfinite(v)) {
        throw ms::InvalidArgument(fmt::format("{}: '{}' is not a number", field, text));
    }
    return v;
}

mg::PatchSize ParseSize(const std::string& text, const std::string& field) {
    const std::size_t x = text.find_first_of("xX");
    if (x == std::string::npos) {
        const double s = ParseNumber(text, field);
        return mg::PatchSize{s, s};
    }
    return mg::PatchSize{ParseNumber(text.substr(0, x), field),
                         ParseNumber(text.substr(x + 1), field)};
}

// "hemispheres:radius=2,spacing=5,size=20x20" → a generated mesh. Keys are the
// microgeom tool's option names without the dashes
// ("grating:profile=binary,period=4,depth=0.125,duty=0.5").
mg::Mesh GenerateFromSpec(const std::string& spec) {
    const std::size_t colon = spec.find(':');
    const std::string kind_name = spec.substr(0, colon);
    mg::ProceduralParams params = mg::DefaultProceduralParams(mg::ParseProceduralKind(kind_name));
    std::map<std::string, std::string> values;
    if (colon != std::string::npos) {
        std::stringstream ss(spec.substr(colon + 1));
        std::string item;
        while (std::getline(ss, item, ',')) {
            const std::size_t eq = item.find('=');
            if (eq == std::string::npos || eq == 0) {
                throw ms::InvalidArgument(fmt::format(
                    "--generate {}: '{}' is not key=value (e.g. hemispheres:radius=2,spacing=5)",
                    spec, item));
            }
            values[item.substr(0, eq)] = item.substr(eq + 1);
        }
    }
    auto take = [&](const char* key, double& field) {
        auto it = values.find(key);
        if (it == values.end()) return;
        field = ParseNumber(it->second, fmt::format("--generate {}: {}", kind_name, key));
        values.erase(it);
    };
    auto take_count = [&](const char* key, int& field) {
        double v = field;
        take(key, v);
        if (v != std::floor(v) || std::abs(v) > 1e9) {
            throw ms::InvalidArgument(
                fmt::format("--generate {}: {} = {} is not a whole number", kind_name, key, v));
        }
        field = static_cast<int>(v);
    };
    auto take_common = [&](auto& p) {
        auto it = values.find("size");
        if (it != values.end()) {
            p.size = ParseSize(it->second, "--generate size");
            values.erase(it);
        }
        take("resolution", p.resolution_um);
    };
    std::visit(
        [&](auto& p) {
            using P = std::decay_t<decltype(p)>;
            take_common(p);
            if constexpr (std::is_same_v<P, mg::RidgedParams>) {
                take("theta-r", p.ridge_angle_deg);
                take("pitch", p.pitch_um);
                take("back-wall", p.back_wall_angle_deg);
            } else if constexpr (std::is_same_v<P, mg::SinusoidParams>) {
                take("amplitude", p.amplitude_um);
                take("wavelength-u", p.wavelength_u_um);
                take("wavelength-v", p.wavelength_v_um);
            } else if constexpr (std::is_same_v<P, mg::HemispheresParams>) {
                take("radius", p.radius_um);
                take("spacing", p.spacing_um);
            } else if constexpr (std::is_same_v<P, mg::OverhangParams>) {
                take("radius", p.radius_um);
                take("center-height", p.center_height_um);
                take("spacing", p.spacing_um);
            } else if constexpr (std::is_same_v<P, mg::GratingParams>) {
                if (auto it = values.find("profile"); it != values.end()) {
                    p.profile = mg::ParseGratingProfile(it->second);
                    values.erase(it);
                }
                if (values.count("depth") && values.count("blaze")) {
                    throw ms::InvalidArgument(fmt::format(
                        "--generate {}: give depth or blaze, not both (a blazed grating's depth "
                        "is period * tan(blaze))",
                        spec));
                }
                take("period", p.period_um);
                take("depth", p.depth_um);
                take("duty", p.duty);
                take("blaze", p.blaze_deg);
                take_count("chords", p.chords_per_period);
                take_count("rows", p.rows);
            } else if constexpr (std::is_same_v<P, mg::AxiconParams>) {
                take("radius-x", p.radius_x_um);
                take("radius-y", p.radius_y_um);
                take("height", p.height_um);
                take("spacing-x", p.spacing_x_um);
                take("spacing-y", p.spacing_y_um);
            }
        },
        params);
    if (!values.empty()) {
        throw ms::InvalidArgument(fmt::format(
            "--generate {}: unknown parameter '{}' for {} (see 'microgeom generate {} --help')",
            spec, values.begin()->first, kind_name, kind_name));
    }
    return mg::Generate(params);
}

std::string Fraction(double v) { return fmt::format("{:.4f}", v); }

// total: the table's slices when `table` holds only the first of them.
void PrintSliceTable(const bs::BsdfTable& table, std::size_t total = 0) {
    if (total == 0) total = table.slices.size();
    // The wave-optics modes add their coherent part and C5 Eq 20's f_lost.
    const bool wave = table.metadata.mode == bs::Mode::kWS || table.metadata.mode == bs::Mode::kWM;
    std::cout << fmt::format(
        "{:>7} {:>7} {:>5} {:>7} {:>9} {:>9} {:>9} {:>9} {:>9} {:>10} {:>8} {:>7}{}\n", "theta_i",
        "phi_i", "side", "lambda", "reflected", "transm.", "absorbed", "lost", "rel.err", "samples",
        "Mrays", "seconds", wave ? fmt::format(" {:>9} {:>9}", "coherent", "f_lost") : "");
    // A thesis-sized table has 180 000 slices: the first rows, then a pointer.
    constexpr std::size_t kMaxRows = 1000;
    std::size_t rows = 0;
    for (const bs::Slice& s : table.slices) {
        if (++rows > kMaxRows) {
            std::cout << fmt::format(
                "... {} more slices (bsdfgen info --json FILE lists every one)\n",
                total - kMaxRows);
            break;
        }
        const auto& e = s.energy;
        std::cout << fmt::format(
            "{:>7.2f} {:>7.2f} {:>5} {:>7.1f} {:>9} {:>9} {:>9} {:>9} {:>9.2e} {:>10} {:>8.2f} "
            "{:>7.2f}{}\n",
            s.incident.theta_deg, s.incident.phi_deg, s.incident.from_below ? "below" : "above",
            s.wavelength_nm, Fraction(e.reflected()), Fraction(e.transmitted()),
            Fraction(e.absorbed), Fraction(e.lost() + e.not_traced),
            std::max(s.relative_error_dssf, s.relative_error_peak), s.samples, double(s.rays) / 1e6,
            s.seconds,
            wave ? fmt::format(" {:>9} {:>9.3f}",
                               Fraction(s.wave.coherent_reflected + s.wave.coherent_transmitted),
                               s.wave.lost())
                 : "");
    }
}

nlohmann::json EnergyJson(const bs::EnergyTerms& e) {
    nlohmann::json out = nlohmann::json::object();
    for (const bs::EnergyTermField& term : bs::kEnergyTermFields) out[term.name] = e.*term.member;
    out["dssf"] = e.dssf();
    return out;
}

nlohmann::json TableJson(const bs::BsdfTable& table) {
    const auto& m = table.metadata;
    nlohmann::json slices = nlohmann::json::array();
    for (const bs::Slice& s : table.slices) {
        slices.push_back({{"theta_i_deg", s.incident.theta_deg},
                          {"phi_i_deg", s.incident.phi_deg},
                          {"from_below", s.incident.from_below},
                          {"wavelength_nm", s.wavelength_nm},
                          {"energy", EnergyJson(s.energy)},
                          {"energy_standard_error", EnergyJson(s.energy_standard_error)},
                          {"relative_error_dssf", s.relative_error_dssf},
                          {"relative_error_peak", s.relative_error_peak},
                          {"samples", s.samples},
                          {"rays", s.rays},
                          {"seconds", s.seconds},
                          {"normalisation_factor", s.normalisation_factor},
                          {"wave",
                           {{"coherent_reflected", s.wave.coherent_reflected},
                            {"coherent_transmitted", s.wave.coherent_transmitted},
                            {"masked_wave", s.wave.masked_wave},
                            {"masked_geometric", s.wave.masked_geometric},
                            {"lost", s.wave.lost()}}}});
    }
    return {{"generator", m.generator},
            {"created", m.created},
            {"geometry", m.geometry_source},
            {"geometry_hash", m.geometry_hash},
            {"triangles", m.triangle_count},
            {"tile_um", {m.tile_width_um, m.tile_height_um}},
            {"material", m.material},
            {"material_description", m.material_description},
            {"mode", bs::ModeName(m.mode)},
            {"boundary", bs::BoundaryName(m.boundary)},
            {"backend", m.backend},
            {"seed", m.seed},
            {"resolution", {table.grid.width, table.grid.height}},
            {"wavelengths_nm", table.wavelengths_nm},
            {"achromatic", m.achromatic},
            {"normalisation", bs::NormalisationName(m.normalisation)},
            {"notes", m.notes},
            {"slices", slices}};
}

// Incident directions from the θ and φ lists (their product) or a grid.
std::vector<bs::IncidentDirection> Incident(const std::string& theta_list,
                                            const std::string& phi_list, const std::string& grid,
                                            const std::string& basis, const std::string& side) {
    std::vector<bool> sides;
    if (side == "above")
        sides = {false};
    else if (side == "below")
        sides = {true};
    else if (side == "both")
        sides = {false, true};
    else
        throw ms::InvalidArgument(fmt::format("--side '{}': allowed above, below, both", side));
    std::vector<bs::IncidentDirection> out;
    if (!grid.empty() && !basis.empty()) {
        throw ms::InvalidArgument("give either --incident-grid or --incident-basis, not both");
    }
    for (bool below : sides) {
        if (!basis.empty()) {
            auto b = bs::KlemsBasis(basis, below);
            out.insert(out.end(), b.begin(), b.end());
            continue;
        }
        if (!grid.empty()) {
            const std::size_t x = grid.find_first_of("xX");
            if (x == std::string::npos) {
                throw ms::InvalidArgument(
                    fmt::format("--incident-grid '{}': expected NTHETAxNPHI, e.g. 75x300", grid));
            }
            const double nt = ParseNumber(grid.substr(0, x), "--incident-grid");
            const double np = ParseNumber(grid.substr(x + 1), "--incident-grid");
            auto g = bs::IncidentGrid(static_cast<int>(nt), static_cast<int>(np), below);
            out.insert(out.end(), g.begin(), g.end());
            continue;
        }
        for (double t : bs::ParseAngleList(theta_list, "--theta-i")) {
            for (double p : bs::ParseAngleList(phi_list, "--phi-i")) {
                out.push_back(bs::IncidentDirection{t, p, below});
            }
        }
    }
    for (const auto& d : out) d.Validate();
    return out;
}

std::string SliceStem(const bs::IncidentDirection& d) {
    return fmt::format("theta{:05.2f}_phi{:06.2f}{}", d.theta_deg, d.phi_deg,
                       d.from_below ? "_below" : "");
}

void WritePictures(const bs::BsdfTable& table, const std::string& dir, const std::string& stem) {
    std::filesystem::create_directories(dir);
    for (std::size_t i = 0; i < table.incident.size(); ++i) {
        for (bool log : {false, true}) {
            bs::SlicePictureOptions opt;
            opt.scale = log ? bs::SlicePictureOptions::Scale::kLog2
                            : bs::SlicePictureOptions::Scale::kLinearRgb;
            const std::string path = fmt::format(
                "{}/{}_{}_{}.png", dir, stem, SliceStem(table.incident[i]), log ? "log2" : "rgb");
            ms::image::WriteImage(path, bs::RenderSlicePicture(table, i, opt));
        }
    }
}

struct RunArgs {
    std::string geometry, generate = {}, material = "dielectric:1.5";
    std::string theta_i = "0", phi_i = "0", incident_grid, incident_basis, side = "above";
    std::string res = "128", mode = "auto", boundary, backend = "auto", device, normalise = "none";
    std::string wavelengths, coherence = "sun", integrator = "auto";
    double coherence_sigma = -1.0;
    int subsamples = 0;
    bool share_visibility = false;
    int bands = 0;
    double samples = 5e6, target_error = 0.0, time_budget = 0.0;
    std::uint64_t seed = 1;
    int max_depth = 100, threads = 0;
    double crease = 30.0;
    std::string output, pictures;
    std::vector<std::string> exports;
    bool json = false, quiet = false;
    // Large and distributed runs (docs/tools/bsdfgen.md, "Large runs").
    std::string layout = "auto", shard;
    bool resume = false;
};

void AddRunOptions(CLI::App* cmd, RunArgs& a) {
    cmd->add_option("--geometry", a.geometry, "microgeometry mesh (.ply, .obj, .stl, .off)");
    cmd->add_option("--generate", a.generate,
                    "procedural microgeometry instead: KIND[:key=value,...], e.g. "
                    "hemispheres:radius=2,spacing=5,size=20x20 (keys as in 'microgeom generate')");
    cmd->add_option("--material", a.material,
                    "dielectric:N (1.5, bk7, water, ...), conductor:N+Ki (1.2+7.1i, gold, ...), "
                    "mirror:R; @N sets the outside medium")
        ->capture_default_str();
    cmd->add_option("--theta-i", a.theta_i, "incident polar angles (deg, comma-separated), [0, 90)")
        ->capture_default_str();
    cmd->add_option("--phi-i", a.phi_i, "incident azimuths (deg, comma-separated)")
        ->capture_default_str();
    cmd->add_option("--incident-grid", a.incident_grid,
                    "NTHETAxNPHI grid of incident bins instead of the lists (the thesis: 75x300)");
    cmd->add_option("--incident-basis", a.incident_basis,
                    "the patch centres of an angle basis instead: klems-full (145), klems-half "
                    "(73), klems-quarter (41)");
    cmd->add_option("--side", a.side, "light from above, below (inside the material) or both")
        ->capture_default_str();
    cmd->add_option("--res", a.res, "outgoing bins per hemisphere: N or WxH (C5 Eq 11)")
        ->capture_default_str();
    cmd->add_option("--mode", a.mode,
                    "auto: the cheapest adequate mode, chosen as 'bsdfgen analyze' explains; GS "
                    "or GM: geometric optics, first interaction only or all; WS: the first "
                    "bounce by scalar diffraction (Kirchhoff, with ray-traced shadowing and "
                    "masking); WM: WS plus GM's multiple scattering (the thesis' model)")
        ->capture_default_str();
    cmd->add_option("--coherence", a.coherence,
                    "WS/WM: the Gaussian coherence window on the patch: sun (sigma = 50/6 um), "
                    "none (the whole patch is coherent) or a sigma such as 8.3um")
        ->capture_default_str();
    cmd->add_option("--coherence-sigma-um", a.coherence_sigma,
                    "WS/WM: the window's sigma in um, instead of --coherence (-1: unset)");
    cmd->add_option("--integrator", a.integrator,
                    "WS/WM: facet (closed-form phase integral per triangle), orders (each "
                    "lattice order of a periodic tile once, splatted into the bins), mc (the "
                    "thesis' Monte Carlo) or auto (the cheapest predicted to reach the target "
                    "error within the time budget; none: refuses before working)")
        ->capture_default_str();
    cmd->add_flag("--share-visibility", a.share_visibility,
                  "WS/WM: trace visibility for every other bin along each axis and take the "
                  "bins between from their neighbours where those agree (about 3x fewer rays, "
                  "an error of a few 1e-3 at silhouettes)");
    cmd->add_option("--subsamples", a.subsamples,
                    "WS/WM: directions per bin axis (0: from the window's angular scale, at "
                    "most 8 for the facet integral and 32 for orders)")
        ->capture_default_str();
    cmd->add_option("--samples", a.samples, "paths per slice (at most; e.g. 5e6)")
        ->capture_default_str();
    cmd->add_option("--target-error", a.target_error,
                    "stop a slice once the relative standard error of its DSSF and of its peak "
                    "bins is below this (0: off); WS/WM: the relative L2 error the first "
                    "bounce's integrator must be predicted to meet (0: 0.01)")
        ->capture_default_str();
    cmd->add_option("--time-budget", a.time_budget,
                    "seconds per slice at most (0: off; WS/WM: 600, and a first bounce "
                    "predicted to take longer is refused before the work)")
        ->capture_default_str();
    cmd->add_option("--seed", a.seed, "random seed")->capture_default_str();
    cmd->add_option("--max-depth", a.max_depth, "interactions before a path counts as lost")
        ->capture_default_str();
    cmd->add_option("--crease", a.crease,
                    "shading normals: smooth across edges whose faces meet within this angle "
                    "(deg), sharp elsewhere; 0: flat facets")
        ->capture_default_str();
    cmd->add_option("--boundary", a.boundary,
                    "periodic or open; default: periodic when the patch tiles");
    cmd->add_option("--normalise", a.normalise,
                    "none (raw) or dssf (scale each slice so reflected + transmitted = 1, as the "
                    "thesis does; the raw values stay in the file)")
        ->capture_default_str();
    cmd->add_option("--wavelengths", a.wavelengths,
                    "wavelengths: a list in nm (450,550,650), FROM:TO:N (N bands' centres), or "
                    "N alone (N bands over 380-780 nm)");
    cmd->add_option("--bands", a.bands, "N equal bands over 380-780 nm instead of --wavelengths");
    cmd->add_option("--backend", a.backend, "auto, embree or opencl")->capture_default_str();
    cmd->add_option("--device", a.device,
                    "OpenCL device: P:D or part of its name (see 'bsdfgen devices')");
    cmd->add_option("--threads", a.threads, "Embree threads (0: all)")->capture_default_str();
    cmd->add_option("-o,--output", a.output, "BSDF file to write (.bsdf, an OpenEXR file)");
    cmd->add_option("--pictures", a.pictures, "folder for PNG pictures of every slice");
    cmd->add_option(
        "--export", a.exports,
        "also write FORMAT:PATH beside the result (repeatable; formats as in "
        "'bsdfgen export': radiance-klems, radiance-ttree, rgl, merl), checked before the "
        "work");
    cmd->add_flag("--json", a.json, "print the result's summary as JSON");
    cmd->add_flag("--quiet", a.quiet, "no progress bar");
    cmd->add_option("--layout", a.layout,
                    "the result as one OpenEXR file, or a folder of one file per incident "
                    "direction (tables too large for memory); auto: a file up to 1 GiB of bins")
        ->capture_default_str();
    cmd->add_flag("--resume", a.resume,
                  "finish the interrupted run of this same command (its OUTPUT.partial folder), "
                  "computing only the incident directions not on disk");
    cmd->add_option("--shard", a.shard,
                    "K/N: compute every N-th incident direction from the K-th into the folder "
                    "-o names; join the N shards with 'bsdfgen merge'");
}

// --wavelengths: "450,550,650" (nm), "400:700:8" (the centres of 8 equal bands
// over 400-700 nm) or "8" (8 bands over 380-780 nm, as --bands); a lone whole
// number up to 64 is a count, anything larger a wavelength.
std::vector<double> ParseWavelengths(const std::string& text) {
    const std::size_t colon = text.find(':');
    if (colon != std::string::npos) {
        const std::size_t second = text.find(':', colon + 1);
        if (second == std::string::npos) {
            throw ms::InvalidArgument(
                fmt::format("--wavelengths {}: expected FROM:TO:N, e.g. 400:700:8", text));
        }
        const double from = ParseNumber(text.substr(0, colon), "--wavelengths FROM");
        const double to =
            ParseNumber(text.substr(colon + 1, second - colon - 1), "--wavelengths TO");
        const double n = ParseNumber(text.substr(second + 1), "--wavelengths N");
        if (!(from > 0.0) || !(to > from) || n < 1 || n > 1000 || n != std::floor(n)) {
            throw ms::InvalidArgument(fmt::format(
                "--wavelengths {}: need 0 < FROM < TO (nm) and a whole N in 1..1000", text));
        }
        std::vector<double> out;
        for (int k = 0; k < int(n); ++k) out.push_back(from + (to - from) * (k + 0.5) / n);
        return out;
    }
    if (text.find(',') == std::string::npos) {
        const double v = ParseNumber(text, "--wavelengths");
        if (v >= 1 && v <= 64 && v == std::floor(v)) {
            return ms::spectral::SpectralSampling::Uniform(std::size_t(v)).wavelengths_nm();
        }
    }
    return bs::ParseAngleList(text, "--wavelengths");
}

bs::SimulationOptions MakeOptions(const RunArgs& a, const std::string& command_line) {
    bs::SimulationOptions o;
    o.mode = bs::ParseMode(a.mode);
    o.incident = Incident(a.theta_i, a.phi_i, a.incident_grid, a.incident_basis, a.side);
    const std::size_t x = a.res.find_first_of("xX");
    const double w = ParseNumber(a.res.substr(0, x), "--res");
    const double h = x == std::string::npos ? w : ParseNumber(a.res.substr(x + 1), "--res");
    if (w < 1 || h < 1 || w != std::floor(w) || h != std::floor(h) || w > 8192 || h > 8192) {
        throw ms::InvalidArgument(
            fmt::format("--res {}: bins per side must be whole, 1..8192", a.res));
    }
    o.grid = bs::OutgoingGrid{static_cast<int>(w), static_cast<int>(h)};
    if (!(a.samples >= 1.0) || a.samples > 1e13 || !std::isfinite(a.samples)) {
        throw ms::InvalidArgument(fmt::format("--samples {}: allowed 1..1e13", a.samples));
    }
    o.samples = static_cast<std::uint64_t>(std::llround(a.samples));
    o.target_error = a.target_error;
    o.time_budget_s = a.time_budget;
    o.seed = a.seed;
    o.max_depth = a.max_depth;
    o.crease_deg = a.crease;
    if (!a.boundary.empty()) o.boundary = bs::ParseBoundary(a.boundary);
    o.normalisation = bs::ParseNormalisation(a.normalise);
    o.backend = bs::ParseBackend(a.backend);
    o.opencl_device = a.device;
    o.threads = a.threads;
    if (!a.wavelengths.empty() && a.bands > 0) {
        throw ms::InvalidArgument("give either --wavelengths or --bands, not both");
    }
    if (!a.wavelengths.empty()) o.wavelengths_nm = ParseWavelengths(a.wavelengths);
    o.wave.coherence_sigma_um =
        a.coherence_sigma >= 0.0 ? a.coherence_sigma : bs::ParseCoherence(a.coherence);
    o.wave.integrator = bs::ParseWaveIntegrator(a.integrator);
    o.wave.direction_subsamples = a.subsamples;
    o.wave.share_visibility = a.share_visibility;
    if (a.target_error > 0.0) o.wave.target_error = a.target_error;
    if (a.time_budget > 0.0) o.wave.time_budget_s = a.time_budget;
    if (a.bands < 0 || a.bands > 1000) {
        throw ms::InvalidArgument(fmt::format("--bands {}: allowed 1..1000", a.bands));
    }
    if (a.bands > 0)
        o.wavelengths_nm =
            ms::spectral::SpectralSampling::Uniform(std::size_t(a.bands)).wavelengths_nm();
    o.command_line = command_line;
    bs::ValidateOptions(o);
    return o;
}

// bsdfgen analyze: which mode the surface needs, with the figures and reasons.
void RunAnalysis(const RunArgs& a, const std::string& command_line) {
    if (a.geometry.empty() == a.generate.empty()) {
        throw ms::InvalidArgument("give the microgeometry with --geometry FILE or --generate KIND");
    }
    const bs::Material material = bs::Material::Parse(a.material);
    const bs::SimulationOptions options = MakeOptions(a, command_line);
    const mg::Mesh mesh =
        a.geometry.empty() ? GenerateFromSpec(a.generate) : mg::ReadMesh(a.geometry);
    const bs::ModelAnalysis r = bs::AnalyzeModel(mesh, material, options, true);
    if (a.json) {
        ms::cli::PrintJson(nlohmann::json{
            {"geometry", mesh.source},
            {"material", material.Describe()},
            {"recommended_mode", bs::ModeName(r.recommended)},
            {"reasons", r.reasons},
            {"warnings", r.warnings},
            {"wavelength_min_nm", r.wavelength_min_nm},
            {"wavelength_max_nm", r.wavelength_max_nm},
            {"sq_um", r.sq_um},
            {"feature_um", std::isfinite(r.feature_um) ? nlohmann::json(r.feature_um) : nullptr},
            {"feature_wavelengths", std::isfinite(r.feature_wavelengths)
                                        ? nlohmann::json(r.feature_wavelengths)
                                        : nullptr},
            {"rayleigh_g", r.rayleigh_g},
            {"kirchhoff_criterion",
             std::isfinite(r.kirchhoff) ? nlohmann::json(r.kirchhoff) : nullptr},
            {"single_scattering", r.single_scattering},
            {"multiple_scattering_weight", r.multiple_weight},
            {"coherence_length_um", r.coherence_length_um},
            {"patch_um", r.patch_um},
            {"periodic", r.periodic},
            {"order_spacing", r.order_spacing},
            {"grating",
             {{"period_um", r.grating_period_um},
              {"amplitude_um", r.grating_amplitude_um},
              {"line_fraction", r.grating_line_fraction},
              {"order_spacing", r.grating_order_spacing}}}});
        return;
    }
    std::cout << fmt::format("{}: {}\nrecommended mode: {}\n", mesh.source, material.Describe(),
                             bs::ModeName(r.recommended));
    for (const std::string& line : r.reasons) std::cout << "  because " << line << "\n";
    for (const std::string& line : r.warnings) std::cout << "  warning: " << line << "\n";
    std::cout << fmt::format(
        "figures: wavelengths {:.0f}-{:.0f} nm, Sq {:.3g} um, feature {:.3g} um ({:.3g} "
        "wavelengths), Rayleigh g {:.3g}, Kirchhoff 4 pi r cos/lambda {:.3g}, multiple "
        "scattering {:.3g}, coherence length {:.3g} um, patch {:.3g} um{}\n",
        r.wavelength_min_nm, r.wavelength_max_nm, r.sq_um, r.feature_um, r.feature_wavelengths,
        r.rayleigh_g, r.kirchhoff, r.multiple_weight, r.coherence_length_um, r.patch_um,
        r.periodic ? " (periodic)" : " (open)");
    if (r.grating_period_um > 0.0) {
        std::cout << fmt::format(
            "grating: period {:.4g} um, amplitude {:.3g} um, {:.0f} % of the height variance in "
            "its line and harmonics, orders {:.3g} apart in direction cosine\n",
            r.grating_period_um, r.grating_amplitude_um, 100.0 * r.grating_line_fraction,
            r.grating_order_spacing);
    }
}

// Prints a table's summary and writes its exports and pictures.
void ReportTable(const RunArgs& a, const bs::BsdfTable& table,
                 const std::vector<bsdfgen::PlannedExport>& exports,
                 const bs::ExportOptions& export_options) {
    bsdfgen::WriteExports(exports, table, export_options);
    if (!a.pictures.empty()) {
        const std::string stem =
            a.output.empty() ? "slice" : std::filesystem::path(a.output).stem().string();
        WritePictures(table, a.pictures, stem);
        std::cerr << fmt::format("bsdfgen: pictures in {}/\n", a.pictures);
    }
    if (a.json) {
        ms::cli::PrintJson(TableJson(table));
    } else {
        PrintSliceTable(table);
    }
}

std::string Duration(double seconds) {
    if (seconds < 90.0) return fmt::format("{:.0f} s", seconds);
    if (seconds < 5400.0) return fmt::format("{:.0f} min", seconds / 60.0);
    return fmt::format("{:.1f} h", seconds / 3600.0);
}

void RunSimulation(const RunArgs& a, const std::string& command_line,
                   const bsdfgen::Ranks& ranks = {}) {
    const auto start = std::chrono::steady_clock::now();
    if (a.geometry.empty() == a.generate.empty()) {
        throw ms::InvalidArgument("give the microgeometry with --geometry FILE or --generate KIND");
    }
    const bs::Layout layout_asked = bs::ParseLayout(a.layout);
    const bool sharded = !a.shard.empty();
    const bs::Shard shard = sharded ? bs::ParseShard(a.shard) : bs::Shard{};
    if (a.output.empty() && (sharded || a.resume || ranks.size > 1)) {
        throw ms::InvalidArgument(
            fmt::format("{} writes its result as it goes: give the output with -o",
                        sharded    ? "--shard"
                        : a.resume ? "--resume"
                                   : "a run across MPI ranks"));
    }
    if (sharded && layout_asked == bs::Layout::kFile) {
        throw ms::InvalidArgument(
            "--shard writes a folder (--layout folder) that 'bsdfgen merge' joins with the "
            "other shards; --layout file is for the merged result");
    }
    if (sharded && (!a.exports.empty() || !a.pictures.empty())) {
        throw ms::InvalidArgument(
            "--shard: a shard holds part of the table; export and draw the merged one "
            "('bsdfgen merge ... -o FILE', then 'bsdfgen export' or 'bsdfgen slice')");
    }
    const std::string partial = a.output + ".partial";
    if (!a.output.empty()) {
        if (!std::filesystem::is_directory(a.output)) ms::CheckOutputPath(a.output);
        std::error_code ec;
        if (std::filesystem::exists(partial, ec) && !a.resume) {
            throw ms::InvalidArgument(fmt::format(
                "{} holds an interrupted run of {}: add --resume to finish it (the same command "
                "line), or remove that folder to start again",
                partial, a.output));
        }
    }
    const bs::Material material = bs::Material::Parse(a.material);
    const bs::SimulationOptions base = MakeOptions(a, command_line);
    const mg::Mesh mesh =
        a.geometry.empty() ? GenerateFromSpec(a.generate) : mg::ReadMesh(a.geometry);
    // SimulationRun validates the mesh before any work (ValidateGeometry).
    bs::SimulationOptions options = base;
    // Exports are checked against the incident directions before any work.
    bs::ExportOptions export_options;
    const auto exports =
        bsdfgen::PlanExports(a.exports, options.incident, a.incident_basis, &export_options);
    if (ranks.root()) {
        std::cerr << fmt::format(
            "bsdfgen: {} ({} triangles, {:.3g} x {:.3g} um), {}, mode {}, {} "
            "slice direction{}, {} samples each at most{}\n",
            mesh.source, mesh.triangle_count(), mesh.tiling.tile.width(), mesh.tiling.tile.height(),
            material.Describe(), a.mode, options.incident.size(),
            options.incident.size() == 1 ? "" : "s", options.samples,
            ranks.size > 1 ? fmt::format(", across {} MPI ranks", ranks.size) : std::string());
    }
    std::unique_ptr<ms::cli::ProgressBar> bar;
    // The run's choices and warnings as they are made, above the bar; rank 0's.
    if (ranks.root()) {
        options.note = [&bar](const std::string& line) {
            if (bar) {
                bar->Message("bsdfgen: " + line);
            } else {
                std::cerr << "bsdfgen: " << line << "\n";
            }
        };
    }
    // Progress: directions done of those to do, and the one in progress.
    std::size_t todo_count = options.incident.size(), done_count = 0;
    if (!a.quiet && ranks.root()) {
        bar = std::make_unique<ms::cli::ProgressBar>("bsdfgen", 1.0);
        if (ranks.size == 1) {
            options.progress = [&](const bs::Progress& p) {
                const double within = double(p.samples) / double(p.samples_max);
                const double done = (double(done_count) + within) / double(todo_count);
                bar->Update(std::min(done, 1.0),
                            p.wave ? fmt::format("slice {}/{}, wave optics", p.slice + 1, p.slices)
                                   : fmt::format("slice {}/{}, {:.2e} samples, rel. err {:.1e}",
                                                 p.slice + 1, p.slices, double(p.samples),
                                                 p.relative_error));
            };
        }
    }
    bs::SimulationRun run(mesh, material, options);
    if (a.output.empty()) {
        bs::BsdfTable table = run.ComputeAll();
        if (bar) bar->Finish();
        ReportTable(a, table, exports, export_options);
        return;
    }

    // Every direction is written as it finishes into OUTPUT.partial, which
    // becomes the result when the last one is in.
    const bs::BsdfTable& header = run.header();
    std::unique_ptr<bs::BsdfFolderWriter> writer;
    std::vector<std::size_t> todo;
    if (ranks.root()) {
        const bool resuming = a.resume && std::filesystem::exists(partial);
        if (a.resume && !resuming) {
            options.note(
                fmt::format("resume: no interrupted run at {}; computing everything", partial));
        }
        writer = std::make_unique<bs::BsdfFolderWriter>(partial, header, bs::RunSettings(options),
                                                        shard, resuming);
        todo = writer->Missing();
        const std::size_t held = shard.Size(header.incident.size());
        if (resuming) {
            options.note(fmt::format(
                "resume: {} of {} incident directions already in {}; computing the other {}",
                held - todo.size(), held, partial, todo.size()));
        }
        if (sharded) {
            options.note(fmt::format("shard {}/{}: {} of the run's {} incident directions",
                                     shard.index + 1, shard.count, held, header.incident.size()));
        }
    }
    todo_count = std::max<std::size_t>(1, todo.size());
    double busy_seconds = 0.0;
    const auto compute_start = std::chrono::steady_clock::now();
    bsdfgen::ComputeDirections(
        ranks, run, todo,
        [&](std::size_t i, std::vector<bs::Slice>& slices, int rank, double seconds) {
            writer->Write(i, slices);
            ++done_count;
            busy_seconds += seconds;
            // Throughput over the whole run so far, all ranks together.
            const double elapsed = Seconds(compute_start);
            const double left = elapsed / double(done_count) * double(todo.size() - done_count);
            const auto& d = header.incident[i];
            const std::string line = fmt::format(
                "direction {}/{} (theta {} phi {}{}) {:.1f} s{}; {:.2f} directions/min, {} left",
                done_count, todo.size(), d.theta_deg, d.phi_deg, d.from_below ? " below" : "",
                seconds, ranks.size > 1 ? fmt::format(" on rank {}", rank) : std::string(),
                60.0 * double(done_count) / elapsed, Duration(left));
            if (bar) {
                bar->Update(double(done_count) / double(todo_count), line);
            } else if (!a.quiet) {
                std::cerr << "bsdfgen: " << line << "\n";
            }
        });
    if (!ranks.root()) return;
    if (bar) bar->Finish();

    // The closing notes from every direction's record, then the result.
    bs::BsdfTable summary = header;
    summary.slices = bs::ReadBsdfFolderTerms(partial);
    run.Finish(summary);
    writer->Complete(summary);
    const bs::Layout layout =
        sharded ? bs::Layout::kFolder : bs::ResolveLayout(layout_asked, header);
    if (layout_asked == bs::Layout::kAuto && layout == bs::Layout::kFolder && !sharded) {
        options.note(fmt::format(
            "layout: a folder (the bins take {:.3g} GiB, more than a file is written from memory)",
            double(header.incident.size() * header.wavelengths_nm.size()) *
                double(header.grid.bin_count()) * 16.0 / double(1u << 30)));
    }
    bs::PublishBsdfFolder(partial, a.output, layout);
    std::cerr << fmt::format(
        "bsdfgen: wrote {} ({} {} slices, {:.1f} s{})\n", a.output,
        sharded ? fmt::format("shard {}/{},", shard.index + 1, shard.count)
                : std::string(bs::LayoutName(layout)) + ",",
        summary.slices.size(), Seconds(start),
        ranks.size > 1 ? fmt::format(", {:.1f} s of work over {} ranks", busy_seconds, ranks.size)
                       : std::string());
    if (sharded || (layout == bs::Layout::kFolder && exports.empty() && a.pictures.empty())) {
        if (a.json) {
            ms::cli::PrintJson(TableJson(summary));
        } else {
            PrintSliceTable(summary);
        }
        return;
    }
    ReportTable(a, bs::ReadBsdfFile(a.output), exports, export_options);
}

// bsdfgen merge: the shards of one run into its whole result.
void RunMerge(const std::vector<std::string>& parts, const std::string& output,
              const std::string& layout_name) {
    const bs::Layout layout_asked = bs::ParseLayout(layout_name);
    if (!std::filesystem::is_directory(output)) ms::CheckOutputPath(output);
    const std::string partial = output + ".partial";
    std::error_code ec;
    if (std::filesystem::exists(partial, ec)) {
        throw ms::InvalidArgument(
            fmt::format("{} exists (an interrupted run or merge): remove it first", partial));
    }
    bs::BsdfTable summary;
    try {
        summary = bs::MergeBsdfShards(parts, partial);
    } catch (...) {
        if (bs::IsBsdfFolder(partial)) std::filesystem::remove_all(partial, ec);
        throw;
    }
    const bs::Layout layout = bs::ResolveLayout(layout_asked, summary);
    bs::PublishBsdfFolder(partial, output, layout);
    std::cerr << fmt::format("bsdfgen: wrote {} ({}, {} slices from {} shards)\n", output,
                             bs::LayoutName(layout), summary.slices.size(), parts.size());
}

std::size_t NearestIncident(const bs::BsdfTable& table, double theta, double phi, bool below) {
    const bs::Direction want = bs::IncidentDirection{theta, phi, below}.ToDirection();
    std::size_t best = 0;
    double best_dot = -2.0;
    for (std::size_t i = 0; i < table.incident.size(); ++i) {
        const bs::Direction d = table.incident[i].ToDirection();
        const double dot = d.x * want.x + d.y * want.y + d.z * want.z;
        if (dot > best_dot) {
            best_dot = dot;
            best = i;
        }
    }
    return best;
}

}  // namespace

namespace {
int RunTool(int argc, char** argv, const bsdfgen::Ranks& ranks);
}  // namespace

int main(int argc, char** argv) {
    // Under mpirun every rank runs this program with the same arguments.
    const bsdfgen::Ranks ranks = bsdfgen::InitRanks(argc, argv);
    const int status = RunTool(argc, argv, ranks);
    bsdfgen::FinalizeRanks();
    return status;
}

namespace {

int RunTool(int argc, char** argv, const bsdfgen::Ranks& ranks) {
    // Rank 0 speaks for the job: the others' messages would repeat it.
    if (!ranks.root()) std::cerr.rdbuf(nullptr);
    CLI::App app{
        "bsdfgen: tabulated BSDF of an explicit microgeometry (thesis C5): the first bounce by "
        "scalar diffraction (WS/WM) or geometric optics (GS/GM), multiple scattering by path "
        "tracing, the mode chosen for the surface (auto). Results are OpenEXR files "
        "(docs/formats/bsdf.md) with every slice, both hemispheres, per-bin errors and energy "
        "terms.",
        "bsdfgen"};
    ms::cli::ConfigureApp(app);
    app.require_subcommand(1);
    std::string command_line;
    for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);

    RunArgs run_args;
    auto* run =
        app.add_subcommand("run", "Compute a BSDF: every incident direction and wavelength");
    AddRunOptions(run, run_args);
    run->get_option("--output")->required();

    std::string slice_path, slice_out, slice_term = "total";
    double slice_theta = 0.0, slice_phi = 0.0;
    bool slice_log = false, slice_below = false, slice_raw = false;
    double slice_exposure = 0.0;
    auto* slice = app.add_subcommand("slice", "Picture of one slice (nearest incident direction)");
    slice->add_option("file", slice_path, "BSDF file")->required();
    slice->add_option("--theta-i", slice_theta, "incident polar angle (deg)")
        ->capture_default_str();
    slice->add_option("--phi-i", slice_phi, "incident azimuth (deg)")->capture_default_str();
    slice->add_flag("--below", slice_below, "the slice for light from below");
    slice->add_flag("--log", slice_log, "log2 false colour over 2^-10..2^10 (C5 Fig. 5)");
    slice
        ->add_option("--term", slice_term,
                     "total, direct (one interaction), indirect, or (modes WS, WM) coherent "
                     "(the specular far field of the mean surface) or incoherent (the rest)")
        ->capture_default_str();
    slice
        ->add_option("--exposure", slice_exposure,
                     "linear scale: f·exposure = 1 is white (0: auto)")
        ->capture_default_str();
    slice->add_flag("--raw", slice_raw, "ignore the file's normalisation");
    double slice_wavelength = 0.0;
    slice->add_option("--wavelength", slice_wavelength,
                      "one wavelength (nm; the nearest in the file) instead of RGB over all");
    slice
        ->add_option("-o,--output", slice_out,
                     "file to write: .png (picture), .exr (raw f of one wavelength, W x 2H, "
                     "upper hemisphere on top) or .csv (raw values and bin directions, every "
                     "wavelength)")
        ->required();

    std::string info_path;
    bool info_json = false;
    auto* info = app.add_subcommand(
        "info",
        "Per slice: incidence, energy terms, errors, cost; for an exported file (Radiance XML, "
        "RGL, MERL), what its loader sees");
    info->add_option("file", info_path, "BSDF file, or a file bsdfgen export wrote")->required();
    info->add_flag("--json", info_json, "machine-readable output");
    bool info_digest = false;
    info->add_flag("--digest", info_digest,
                   "also read every bin and print the result's digest (the same digest: the same "
                   "result bit for bit, e.g. a distributed or resumed run against one process)");

    std::vector<std::string> merge_parts;
    std::string merge_output, merge_layout = "auto";
    auto* merge = app.add_subcommand(
        "merge", "Join the shards of one run (bsdfgen run --shard K/N) into its whole table");
    merge->add_option("parts", merge_parts, "the shards' folders")->required();
    merge->add_option("-o,--output", merge_output, "the whole table")->required();
    merge->add_option("--layout", merge_layout, "file, folder or auto (as for run)")
        ->capture_default_str();

    std::string demo_dir = "out/demo/bsdfgen";
    double demo_samples = 1e6;
    auto* demo = app.add_subcommand(
        "demo", "End to end on an embedded default: a HEMISPHERES patch (glass, n = 1.5)");
    demo->add_option("-o,--output", demo_dir, "folder for the BSDF file and pictures")
        ->capture_default_str();
    demo->add_option("--samples", demo_samples, "paths per slice")->capture_default_str();

    RunArgs analyze_args;
    auto* analyze = app.add_subcommand(
        "analyze",
        "Which mode (GS, GM, WS, WM) a surface needs, and why: its scales against the "
        "wavelengths and the coherence area, and the weight of multiple scattering");
    AddRunOptions(analyze, analyze_args);

    bsdfgen::ExportArgs export_args;
    auto* exporter = app.add_subcommand(
        "export",
        "Write a BSDF file in a renderer's format: Radiance / WINDOW XML, RGL (Mitsuba 3, "
        "pbrt-v4), MERL");
    bsdfgen::AddExportOptions(exporter, export_args);

    auto* devices = app.add_subcommand("devices", "List the OpenCL devices --device can name");

    return ms::cli::Run(app, argc, argv, [&] {
        if (run->parsed()) {
            RunSimulation(run_args, command_line, ranks);
        } else if (ranks.size > 1) {
            throw ms::InvalidArgument(
                "under mpirun only 'bsdfgen run' runs; start the other commands as one process");
        } else if (merge->parsed()) {
            RunMerge(merge_parts, merge_output, merge_layout);
        } else if (slice->parsed()) {
            ms::CheckOutputPath(slice_out);
            // A folder's manifest lists the directions: no other file is read.
            const bs::BsdfTable summary = bs::IsBsdfFolder(slice_path)
                                              ? bs::ReadBsdfFolderManifest(slice_path).header
                                              : bs::ReadBsdfSummary(slice_path);
            const std::size_t i = NearestIncident(summary, slice_theta, slice_phi, slice_below);
            // A table of this incident direction alone, read part by part.
            bs::BsdfTable table;
            table.metadata = summary.metadata;
            table.grid = summary.grid;
            table.wavelengths_nm = summary.wavelengths_nm;
            table.incident = {summary.incident[i]};
            for (std::size_t l = 0; l < table.wavelengths_nm.size(); ++l) {
                table.slices.push_back(bs::ReadBsdfSlice(slice_path, i, l));
            }
            bs::SlicePictureOptions opt;
            opt.scale = slice_log ? bs::SlicePictureOptions::Scale::kLog2
                                  : bs::SlicePictureOptions::Scale::kLinearRgb;
            opt.exposure = slice_exposure;
            opt.apply_normalisation = !slice_raw;
            opt.term = bs::ParseSliceTerm(slice_term);
            if ((opt.term == bs::SlicePictureOptions::Term::kCoherent ||
                 opt.term == bs::SlicePictureOptions::Term::kIncoherent) &&
                table.slices.front().coherent.empty()) {
                throw ms::InvalidArgument(fmt::format(
                    "--term {}: {} was made in mode {}; the coherent and incoherent parts exist "
                    "for the wave-optics modes WS and WM",
                    slice_term, slice_path, bs::ModeName(table.metadata.mode)));
            }
            const std::string ext = ms::LowerExtension(slice_out);
            if (ext != ".png" && ext != ".exr" && ext != ".csv") {
                throw ms::InvalidArgument(fmt::format(
                    "-o {}: the extension picks the format: .png, .exr or .csv", slice_out));
            }
            std::size_t lambda = 0;
            if (slice_wavelength > 0.0 || ext == ".exr") {
                const double want = slice_wavelength > 0.0 ? slice_wavelength : 550.0;
                for (std::size_t l = 1; l < table.wavelengths_nm.size(); ++l) {
                    if (std::abs(table.wavelengths_nm[l] - want) <
                        std::abs(table.wavelengths_nm[lambda] - want)) {
                        lambda = l;
                    }
                }
                std::cerr << fmt::format("bsdfgen: wavelength {} nm\n",
                                         table.wavelengths_nm[lambda]);
            }
            if (ext == ".csv") {
                ms::WriteFileAtomically(slice_out, bs::SliceCsv(table, 0, !slice_raw));
            } else if (ext == ".exr") {
                ms::image::WriteImage(slice_out,
                                      bs::SliceValues(table, 0, lambda, opt.term, !slice_raw));
            } else {
                if (slice_wavelength > 0.0) {
                    // The picture of that wavelength alone.
                    bs::BsdfTable one = table;
                    one.wavelengths_nm = {table.wavelengths_nm[lambda]};
                    one.slices = {table.slices[lambda]};
                    ms::image::WriteImage(slice_out, bs::RenderSlicePicture(one, 0, opt));
                } else {
                    ms::image::WriteImage(slice_out, bs::RenderSlicePicture(table, 0, opt));
                }
            }
            const auto& d = table.incident[0];
            std::cerr << fmt::format(
                "bsdfgen: wrote {} (slice theta_i = {} deg, phi_i = {} deg{})\n", slice_out,
                d.theta_deg, d.phi_deg, d.from_below ? ", from below" : "");
        } else if (exporter->parsed()) {
            bsdfgen::RunExport(export_args);
        } else if (info->parsed()) {
            const bool folder = bs::IsBsdfFolder(info_path);
            if (!folder && !info_json && bsdfgen::InfoOnExportedFile(info_path)) return;
            if (folder) {
                const bs::BsdfFolderManifest m = bs::ReadBsdfFolderManifest(info_path);
                if (!m.complete || !m.shard.whole()) {
                    const std::size_t held = m.shard.Size(m.header.incident.size());
                    std::cout << fmt::format(
                        "{}: {}{}: {} of its {} incident directions computed ({} in the whole "
                        "run)\n",
                        info_path, m.shard.whole() ? "a run" : "shard ",
                        m.shard.whole() ? std::string()
                                        : fmt::format("{}/{}", m.shard.index + 1, m.shard.count),
                        m.present.size(), held, m.header.incident.size());
                    if (!m.complete) {
                        std::cout << "unfinished: run its command again with --resume\n";
                        return;
                    }
                    std::cout << "complete: join it with the other shards (bsdfgen merge)\n";
                    return;
                }
            }
            // A folder: its manifest, and the slices the table below shows
            // (all of them with --json), not every direction's file.
            bs::BsdfTable table;
            if (folder && !info_json) {
                table = bs::ReadBsdfFolderManifest(info_path).header;
                for (std::size_t k = 0; k < table.incident.size() && table.slices.size() <= 1000;
                     ++k) {
                    for (bs::Slice& s :
                         bs::ReadBsdfSummary(bs::BsdfFolderSliceFile(info_path, k)).slices) {
                        table.slices.push_back(std::move(s));
                    }
                }
            } else {
                table = bs::ReadBsdfSummary(info_path);
            }
            if (info_digest) {
                std::cout << fmt::format("result digest: {}\n",
                                         bs::ResultDigest(bs::ReadBsdfFile(info_path)));
            }
            if (info_json) {
                ms::cli::PrintJson(TableJson(table));
            } else {
                const auto& m = table.metadata;
                std::cout << fmt::format(
                    "geometry: {} ({} triangles, {:.4g} x {:.4g} um, hash {})\nmaterial: {}\n"
                    "mode: {}, boundary {}, {}x{} bins per hemisphere, seed {}\nbackend: {}\n"
                    "normalisation: {}\nwavelengths (nm): {}{}\n",
                    m.geometry_source, m.triangle_count, m.tile_width_um, m.tile_height_um,
                    m.geometry_hash, m.material_description, bs::ModeName(m.mode),
                    bs::BoundaryName(m.boundary), table.grid.width, table.grid.height, m.seed,
                    m.backend, bs::NormalisationName(m.normalisation),
                    fmt::join(table.wavelengths_nm, ", "), m.achromatic ? " (achromatic)" : "");
                // The run's choices and their predicted and measured cost and
                // error (the wave-optics integrator among them).
                if (!m.notes.empty()) {
                    std::cout << "notes:\n";
                    std::size_t begin = 0;
                    while (begin <= m.notes.size()) {
                        std::size_t end = m.notes.find('\n', begin);
                        if (end == std::string::npos) end = m.notes.size();
                        std::cout << "  " << m.notes.substr(begin, end - begin) << "\n";
                        begin = end + 1;
                    }
                }
                PrintSliceTable(table, table.incident.size() * table.wavelengths_nm.size());
            }
        } else if (demo->parsed()) {
            RunArgs a;
            a.generate = "hemispheres";
            a.material = "dielectric:1.5";
            a.theta_i = "0,30,60";
            a.mode = "GM";
            a.samples = demo_samples;
            std::filesystem::create_directories(demo_dir);
            a.output = demo_dir + "/hemispheres.bsdf";
            a.pictures = demo_dir;
            const std::string mesh_path = demo_dir + "/hemispheres.ply";
            mg::WriteMesh(mesh_path, GenerateFromSpec(a.generate));
            std::cerr << fmt::format("bsdfgen: demo: HEMISPHERES patch written to {}\n", mesh_path);
            RunSimulation(a, command_line);
        } else if (analyze->parsed()) {
            RunAnalysis(analyze_args, command_line);
        } else if (devices->parsed()) {
            for (const std::string& line : bs::ListOpenClDevices()) std::cout << line << "\n";
        }
    });
}

}  // namespace
