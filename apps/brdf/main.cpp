// brdf: analytic BRDFs (the ridged model of C3, the sinusoid of C4 App. B,
// Beckmann and GGX) as slices in bsdfgen's layout, C3's contrast study and
// C4's orientation contrast, checkerboard and smiley pictures, and error
// metrics between slices. Parses, calls microscatter::brdf, prints.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "microscatter/brdf/contrast.h"
#include "microscatter/brdf/model.h"
#include "microscatter/brdf/render.h"
#include "microscatter/brdf/slice.h"
#include "microscatter/bsdf/file.h"
#include "microscatter/bsdf/pictures.h"
#include "microscatter/cli/cli.h"
#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "microscatter/core/strings.h"
#include "microscatter/image/image.h"
#include "microscatter/spectral/ior.h"

namespace ms = microscatter;
namespace mb = microscatter::brdf;
namespace bs = microscatter::bsdf;
using nlohmann::json;

namespace {

constexpr const char* kGenerator = "microscatter brdf 0.1.0";

// Model options shared by eval, contrast and render.
struct ModelArgs {
    mb::ModelOptions options;
    std::string ior = "1.5";
    CLI::Option* model = nullptr;
    CLI::Option* theta_r = nullptr;
    CLI::Option* rho_d = nullptr;
    std::vector<CLI::Option*> sinusoid;  // --profile, --amplitude, --lambda-u, --lambda-v
};

void AddModelOptions(CLI::App* cmd, ModelArgs& a, bool with_model) {
    if (with_model) {
        a.model = cmd->add_option("--model", a.options.model,
                                  "ridged (C3), sinusoid (C4 App. B), beckmann or ggx")
                      ->capture_default_str();
        a.theta_r = cmd->add_option("--theta-r", a.options.theta_r_deg,
                                    "ridged: ridge angle (deg), (0, 90)")
                        ->capture_default_str();
        a.sinusoid = {
            cmd->add_option(
                   "--profile", a.options.profile,
                   "sinusoid: product A sin(2pi x/lu) sin(2pi y/lv), or 1d A sin(2pi x/lu)")
                ->capture_default_str(),
            cmd->add_option("--amplitude", a.options.amplitude_um, "sinusoid: A (um), > 0")
                ->capture_default_str(),
            cmd->add_option("--lambda-u", a.options.wavelength_u_um,
                            "sinusoid: wavelength along u (um), > 0")
                ->capture_default_str(),
            cmd->add_option("--lambda-v", a.options.wavelength_v_um,
                            "sinusoid: wavelength along v (um), > 0; product only")
                ->capture_default_str()};
    }
    cmd->add_option("--alpha-u", a.options.alpha_u,
                    "roughness along u (along the ridges; x at phi-s 0), > 0 (sinusoid: >= 0, "
                    "0 for smooth facets)")
        ->capture_default_str();
    cmd->add_option("--alpha-v", a.options.alpha_v, "roughness across them (v), > 0")
        ->capture_default_str();
    cmd->add_option("--ior", a.ior,
                    "refractive index of the material (in air): a number > 0, or a dispersive "
                    "index evaluated at --wavelength (bk7, water, cauchy:A,B, ...; see 'spectral')")
        ->capture_default_str();
    a.rho_d = cmd->add_option("--rho-d", a.options.rho_d,
                              "ridged, sinusoid: diffuse reflectance of the subsurface term (C3 "
                              "Eq 6), [0, 1]")
                  ->capture_default_str();
}

// --ior: a number sets eta, anything else is an index model.
void ResolveIor(ModelArgs& a) {
    char* end = nullptr;
    const double v = std::strtod(a.ior.c_str(), &end);
    if (!a.ior.empty() && end != a.ior.c_str() && *end == '\0') {
        a.options.eta = v;
        a.options.ior = nullptr;
        return;
    }
    try {
        a.options.ior = ms::spectral::ParseIorSpec(a.ior);
    } catch (const ms::InvalidArgument& e) {
        throw ms::InvalidArgument(fmt::format("--ior: {}", e.what()));
    }
}

// Options that belong to other models are refused, not ignored.
void RefuseForeignOptions(const ModelArgs& a) {
    const std::string& m = a.options.model;
    auto refuse = [&](const CLI::Option* o, bool allowed, const char* owners) {
        if (o != nullptr && o->count() > 0 && !allowed) {
            throw ms::InvalidArgument(fmt::format("{} applies to --model {} only, not --model {}",
                                                  o->get_name(), owners, m));
        }
    };
    refuse(a.theta_r, m == "ridged", "ridged");
    refuse(a.rho_d, m == "ridged" || m == "sinusoid", "ridged or sinusoid");
    for (const CLI::Option* o : a.sinusoid) refuse(o, m == "sinusoid", "sinusoid");
}

// The model, with options of other models refused.
std::unique_ptr<mb::Brdf> BuildModel(ModelArgs& a) {
    ResolveIor(a);
    RefuseForeignOptions(a);
    try {
        return mb::MakeModel(a.options);
    } catch (const ms::InvalidArgument& e) {
        throw ms::InvalidArgument(fmt::format("--model {}: {}", a.options.model, e.what()));
    }
}

double ParseNumber(const std::string& text, const std::string& field) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end == text.c_str() || *end != '\0' || !std::isfinite(v)) {
        throw ms::InvalidArgument(fmt::format("{}: '{}' is not a number", field, text));
    }
    return v;
}

// "N" or "WxH", each whole in [1, max].
std::pair<int, int> ParseResolution(const std::string& text, const std::string& field, int max) {
    const std::size_t x = text.find_first_of("xX");
    const double w = ParseNumber(text.substr(0, x), field);
    const double h = x == std::string::npos ? w : ParseNumber(text.substr(x + 1), field);
    if (w < 1 || h < 1 || w != std::floor(w) || h != std::floor(h) || w > max || h > max) {
        throw ms::InvalidArgument(
            fmt::format("{} {}: expected N or WxH, whole numbers in 1..{}", field, text, max));
    }
    return {static_cast<int>(w), static_cast<int>(h)};
}

std::vector<double> ParseList(const std::string& text, const std::string& field) {
    std::vector<double> out;
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t comma = text.find(',', start);
        const std::string item =
            text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        out.push_back(ParseNumber(item, field));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return out;
}

json VecJson(const mb::Vec3& v) { return json::array({v.x, v.y, v.z}); }

// ---------------------------------------------------------------------------
// eval

struct EvalArgs {
    ModelArgs model;
    mb::SliceSpec spec;
    std::string res = "128", method = "quadrature";
    double samples = 1e6;
    std::uint64_t seed = 1;
    std::string picture, csv, exr;
    bool log = false, json = false;
    double exposure = 0.0;
};

// One slice as a bsdfgen table (upper hemisphere = the BRDF, lower empty),
// so bsdfgen's pictures and file format apply unchanged.
bs::BsdfTable SliceTable(const std::vector<double>& values, const std::vector<double>& errors,
                         const mb::SliceGrid& grid, const mb::SliceSpec& spec,
                         const std::string& description, const std::string& command_line,
                         const std::string& method, double energy) {
    bs::BsdfTable table;
    table.grid = bs::OutgoingGrid{grid.width, grid.height};
    table.wavelengths_nm = {spec.wavelength_nm};
    table.incident = {bs::IncidentDirection{spec.theta_i_deg, spec.phi_i_deg, false}};
    bs::Slice s;
    s.incident = table.incident[0];
    s.wavelength_nm = spec.wavelength_nm;
    s.direct.assign(table.grid.bin_count(), 0.0f);
    for (std::size_t k = 0; k < values.size(); ++k) s.direct[k] = static_cast<float>(values[k]);
    s.indirect.assign(table.grid.bin_count(), 0.0f);
    s.standard_error.assign(table.grid.bin_count(), 0.0f);
    for (std::size_t k = 0; k < errors.size(); ++k) {
        s.standard_error[k] = static_cast<float>(errors[k]);
    }
    s.energy.reflected_direct = energy;
    table.slices.push_back(std::move(s));
    auto& m = table.metadata;
    m.generator = kGenerator;
    m.command_line = command_line;
    m.geometry_source = description;
    m.material_description = description;
    m.mode = bs::Mode::kGS;
    m.backend = "analytic";
    m.notes = fmt::format("analytic BRDF, bins by {}; sample rotated by phi_s = {} deg", method,
                          spec.phi_s_deg);
    return table;
}

void RunEval(EvalArgs& a, const std::string& command_line) {
    if (a.picture.empty() && a.csv.empty() && a.exr.empty()) {
        throw ms::InvalidArgument(
            "eval: nothing to write; give -o PICTURE.png, --csv FILE and/or --exr FILE");
    }
    for (const std::string* path : {&a.picture, &a.csv, &a.exr}) {
        if (!path->empty()) ms::CheckOutputPath(*path);
    }
    if (!a.picture.empty() && ms::LowerExtension(a.picture) != ".png") {
        throw ms::InvalidArgument(fmt::format("-o {}: the picture is a .png", a.picture));
    }
    if (!(a.exposure >= 0.0) || !std::isfinite(a.exposure)) {
        throw ms::InvalidArgument(fmt::format("--exposure {}: must be >= 0", a.exposure));
    }
    const auto [w, h] = ParseResolution(a.res, "--res", 8192);
    const mb::SliceGrid grid{w, h};
    mb::ValidateSliceSpec(a.spec);
    if (a.method != "quadrature" && a.method != "sampling") {
        throw ms::InvalidArgument(
            fmt::format("--method '{}': allowed quadrature, sampling", a.method));
    }
    if (!(a.samples >= 1.0 && a.samples <= 1e10) || a.samples != std::floor(a.samples)) {
        throw ms::InvalidArgument(fmt::format("--samples {}: allowed whole 1..1e10", a.samples));
    }
    const auto brdf = BuildModel(a.model);
    std::vector<double> values, errors;
    std::string method;
    if (a.method == "quadrature") {
        values = mb::EvaluateSlice(*brdf, a.spec, grid);
        method = fmt::format("quadrature, {0}x{0} points a bin", a.spec.supersample);
    } else {
        values = mb::SampleSlice(*brdf, a.spec, grid, static_cast<std::uint64_t>(a.samples), a.seed,
                                 &errors);
        method = fmt::format("sampling, {:.3g} samples, seed {}", a.samples, a.seed);
    }
    mb::SliceData data{grid, values, errors, "eval"};
    const mb::SliceComparison self = mb::CompareSlices(data, data);
    const std::string description = brdf->Describe();
    const bs::BsdfTable table =
        SliceTable(values, errors, grid, a.spec, description, command_line, method, self.energy_a);
    if (!a.exr.empty()) {
        bs::WriteBsdfFile(a.exr, table);
        std::cerr << fmt::format("brdf: wrote {} (bsdfgen's BSDF file, one slice)\n", a.exr);
    }
    if (!a.csv.empty()) {
        ms::WriteFileAtomically(
            a.csv, mb::SliceToCsv(values, grid,
                                  fmt::format("{}, theta_i={} deg, phi_i={} deg, phi_s={} deg, "
                                              "{} nm",
                                              description, a.spec.theta_i_deg, a.spec.phi_i_deg,
                                              a.spec.phi_s_deg, a.spec.wavelength_nm)));
        std::cerr << fmt::format("brdf: wrote {}\n", a.csv);
    }
    if (!a.picture.empty()) {
        bs::SlicePictureOptions opt;
        opt.scale = a.log ? bs::SlicePictureOptions::Scale::kLog2
                          : bs::SlicePictureOptions::Scale::kLinearRgb;
        opt.exposure = a.exposure;
        ms::image::WriteImage(a.picture, bs::RenderSlicePicture(table, 0, opt));
        std::cerr << fmt::format("brdf: wrote {}\n", a.picture);
    }
    if (a.json) {
        ms::cli::PrintJson({{"model", description},
                            {"theta_i_deg", a.spec.theta_i_deg},
                            {"phi_i_deg", a.spec.phi_i_deg},
                            {"phi_s_deg", a.spec.phi_s_deg},
                            {"wavelength_nm", a.spec.wavelength_nm},
                            {"resolution", {grid.width, grid.height}},
                            {"method", method},
                            {"albedo", self.energy_a},
                            {"peak_per_sr", self.peak_a},
                            {"peak_direction", VecJson(self.peak_direction_a)}});
    } else {
        std::cout << fmt::format(
            "{}\nalbedo (sum of f cos over the hemisphere): {:.6f}\npeak f: {:.6g} 1/sr at "
            "({:.4f}, {:.4f}, {:.4f})\n",
            description, self.energy_a, self.peak_a, self.peak_direction_a.x,
            self.peak_direction_a.y, self.peak_direction_a.z);
    }
}

// ---------------------------------------------------------------------------
// contrast

struct ContrastArgs {
    ModelArgs model;
    std::string study_name = "auto";
    mb::ContrastStudyOptions study;
    std::string tilt_plane = "across";
    std::string tilts = "-20,-10,0,10,20", rotations = "0,90,180", ridges = "5,10,15,20";
    mb::OrientationContrastOptions orientation;
    std::string azimuths = "0,45,90,135,180,225,270,315";
    std::vector<CLI::Option*> c3_only, orientation_only;
    bool json = false;
};

// C4 §5 (Fig. 14): one pattern in two orientations under a circling light.
void RunOrientation(ContrastArgs& a) {
    a.orientation.light_azimuths_deg = ParseList(a.azimuths, "--light-azimuths");
    mb::ValidateOrientationContrast(a.orientation);
    const auto brdf = BuildModel(a.model);
    const mb::OrientationContrastResult r = mb::RunOrientationContrast(*brdf, a.orientation);
    const auto& o = r.options;
    if (a.json) {
        json rows = json::array();
        for (std::size_t i = 0; i < o.light_azimuths_deg.size(); ++i) {
            rows.push_back({{"light_phi_deg", o.light_azimuths_deg[i]},
                            {"exposure_0", r.exposure_0[i]},
                            {"exposure_90", r.exposure_90[i]},
                            {"contrast", r.contrast[i]}});
        }
        ms::cli::PrintJson({{"study", "orientation"},
                            {"model", r.model},
                            {"camera_theta_deg", o.camera_theta_deg},
                            {"camera_phi_deg", o.camera_phi_deg},
                            {"light_theta_deg", o.light_theta_deg},
                            {"wavelength_nm", o.wavelength_nm},
                            {"azimuths", rows},
                            {"max_exposure_per_sr", r.max_exposure},
                            {"mean_contrast", r.mean_contrast},
                            {"peak_contrast", r.peak_contrast}});
        return;
    }
    std::cout << fmt::format(
        "orientation contrast (C4 Fig. 14): {}\ncamera at theta {} deg, phi {} deg; light at theta "
        "{} deg\ncontrast = |H0 - H90| / max H, H = f cos theta_l at sample rotation 0 and 90 "
        "deg\n\n  light phi   H(0)        H(90)       contrast\n",
        r.model, o.camera_theta_deg, o.camera_phi_deg, o.light_theta_deg);
    for (std::size_t i = 0; i < o.light_azimuths_deg.size(); ++i) {
        std::cout << fmt::format("  {:>7} deg {:<11.5g} {:<11.5g} {:.4f}\n",
                                 o.light_azimuths_deg[i], r.exposure_0[i], r.exposure_90[i],
                                 r.contrast[i]);
    }
    std::cout << fmt::format("\nmax H: {:.5g} 1/sr\nmean contrast: {:.4f}\npeak contrast: {:.4f}\n",
                             r.max_exposure, r.mean_contrast, r.peak_contrast);
}

// Options of the other study are refused, not ignored.
void RefuseStudyOptions(const std::vector<CLI::Option*>& options, const std::string& study) {
    for (const CLI::Option* o : options) {
        if (o->count() > 0) {
            throw ms::InvalidArgument(
                fmt::format("{} does not apply to --study {}", o->get_name(), study));
        }
    }
}

void RunContrast(ContrastArgs& a) {
    std::string study = a.study_name;
    if (study == "auto") study = a.model.options.model == "ridged" ? "c3" : "orientation";
    if (study != "c3" && study != "orientation") {
        throw ms::InvalidArgument(
            fmt::format("--study '{}': allowed auto, c3, orientation", a.study_name));
    }
    if (study == "orientation") {
        RefuseStudyOptions(a.c3_only, study);
        RunOrientation(a);
        return;
    }
    RefuseStudyOptions(a.orientation_only, study);
    if (a.model.options.model != "ridged") {
        throw ms::InvalidArgument(fmt::format(
            "--study c3 varies the ridge angle of the ridged model, not --model {}; use --study "
            "orientation",
            a.model.options.model));
    }
    if (a.model.theta_r->count() > 0) {
        throw ms::InvalidArgument(
            "--theta-r does not apply to --study c3: it varies the ridge angle over "
            "--ridge-angles");
    }
    RefuseForeignOptions(a.model);
    if (a.tilt_plane == "across") {
        a.study.tilt_plane = mb::TiltPlane::kAcross;
    } else if (a.tilt_plane == "along") {
        a.study.tilt_plane = mb::TiltPlane::kAlong;
    } else {
        throw ms::InvalidArgument(
            fmt::format("--tilt-plane '{}': allowed across, along", a.tilt_plane));
    }
    a.study.camera_tilts_deg = ParseList(a.tilts, "--camera-tilts");
    a.study.rotations_deg = ParseList(a.rotations, "--rotations");
    a.study.ridge_angles_deg = ParseList(a.ridges, "--ridge-angles");
    a.study.surface.alpha_u = a.model.options.alpha_u;
    a.study.surface.alpha_v = a.model.options.alpha_v;
    ResolveIor(a.model);
    a.study.surface.eta = a.model.options.eta;
    a.study.surface.ior = a.model.options.ior;
    a.study.surface.rho_d = a.model.options.rho_d;
    const mb::ContrastStudyResult r = mb::RunContrastStudy(a.study);
    const auto& o = r.options;
    if (a.json) {
        json configs = json::array();
        for (std::size_t ir = 0; ir < o.ridge_angles_deg.size(); ++ir) {
            for (std::size_t ic = 0; ic < o.camera_tilts_deg.size(); ++ic) {
                configs.push_back({{"theta_r_deg", o.ridge_angles_deg[ir]},
                                   {"theta_c_deg", o.camera_tilts_deg[ic]},
                                   {"exposure", r.exposure[ir][ic]},
                                   {"contrast", r.contrast[ir][ic]}});
            }
        }
        json by_tilt = json::array(), by_ridge = json::array(), by_pair = json::array();
        for (std::size_t i = 0; i < o.camera_tilts_deg.size(); ++i) {
            by_tilt.push_back(
                {{"theta_c_deg", o.camera_tilts_deg[i]}, {"mean_contrast", r.mean_by_tilt[i]}});
        }
        for (std::size_t i = 0; i < o.ridge_angles_deg.size(); ++i) {
            by_ridge.push_back(
                {{"theta_r_deg", o.ridge_angles_deg[i]}, {"mean_contrast", r.mean_by_ridge[i]}});
        }
        for (std::size_t i = 0; i < r.pair_names.size(); ++i) {
            by_pair.push_back(
                {{"phi_s_deg", r.pair_names[i]}, {"mean_contrast", r.mean_by_pair[i]}});
        }
        ms::cli::PrintJson(
            {{"theta_l_deg", o.theta_l_deg},
             {"tilt_plane", o.tilt_plane == mb::TiltPlane::kAcross ? "across" : "along"},
             {"surface",
              {{"alpha_u", o.surface.alpha_u},
               {"alpha_v", o.surface.alpha_v},
               {"ior", o.surface.ior ? o.surface.ior->name() : fmt::format("{}", o.surface.eta)},
               {"rho_d", o.surface.rho_d}}},
             {"wavelength_nm", o.wavelength_nm},
             {"camera_tilts_deg", o.camera_tilts_deg},
             {"rotations_deg", o.rotations_deg},
             {"ridge_angles_deg", o.ridge_angles_deg},
             {"max_exposure_per_sr", r.max_exposure},
             {"configurations", configs},
             {"mean_contrast_by_theta_c", by_tilt},
             {"mean_contrast_by_theta_r", by_ridge},
             {"mean_contrast_by_phi_s", by_pair},
             {"findings",
              {{"highest_at_theta_c_0", r.highest_at_zero_tilt},
               {"highest_at_smallest_theta_r", r.highest_at_smallest_ridge},
               {"first_pair_stronger", r.first_pair_stronger}}}});
        return;
    }
    std::cout << fmt::format(
        "C3 contrast study: light {} deg from the camera, alpha_u = {}, alpha_v = {}, n = {}, "
        "rho_d = {}\ncontrast = |H(a) - H(b)| / max H (H: radiant exposure up to a scale)\n\n",
        o.theta_l_deg, o.surface.alpha_u, o.surface.alpha_v,
        o.surface.ior ? o.surface.ior->name() : fmt::format("{}", o.surface.eta), o.surface.rho_d);
    std::cout << "mean contrast by camera tilt theta_c:\n";
    for (std::size_t i = 0; i < o.camera_tilts_deg.size(); ++i) {
        std::cout << fmt::format("  {:>6} deg  {:.4f}\n", o.camera_tilts_deg[i], r.mean_by_tilt[i]);
    }
    std::cout << "mean contrast by ridge angle theta_r:\n";
    for (std::size_t i = 0; i < o.ridge_angles_deg.size(); ++i) {
        std::cout << fmt::format("  {:>6} deg  {:.4f}\n", o.ridge_angles_deg[i],
                                 r.mean_by_ridge[i]);
    }
    std::cout << "mean contrast by rotation pair phi_s:\n";
    for (std::size_t i = 0; i < r.pair_names.size(); ++i) {
        std::cout << fmt::format("  {:>10}  {:.4f}\n", r.pair_names[i], r.mean_by_pair[i]);
    }
    auto yes = [](bool b) { return b ? "yes" : "NO"; };
    std::cout << fmt::format(
        "\nC3's findings:\n  highest contrast at theta_c = 0: {}\n  highest contrast at the "
        "smallest theta_r: {}\n  contrast {} stronger than {}: {}\n",
        yes(r.highest_at_zero_tilt), yes(r.highest_at_smallest_ridge),
        r.pair_names.empty() ? "" : r.pair_names[0],
        r.pair_names.size() > 1 ? r.pair_names[1] : "-", yes(r.first_pair_stronger));
}

// ---------------------------------------------------------------------------
// render

struct RenderArgs {
    ModelArgs model;
    mb::CheckerRenderOptions render;
    std::string pattern = "checker", res = "512", output;
    double exposure = 0.0;
};

void RunRender(RenderArgs& a) {
    if (a.pattern != "checker" && a.pattern != "smileys") {
        throw ms::InvalidArgument(
            fmt::format("--pattern '{}': allowed checker, smileys", a.pattern));
    }
    if (a.pattern == "smileys" && a.model.model->count() > 0) {
        throw ms::InvalidArgument(
            "--model does not apply to --pattern smileys: it draws the sinusoid (--amplitude, "
            "--lambda-u, --lambda-v, --profile) on one diagonal and the ridges (--theta-r) on the "
            "other");
    }
    ms::CheckOutputPath(a.output);
    const std::string ext = ms::LowerExtension(a.output);
    if (ext != ".png" && ext != ".exr") {
        throw ms::InvalidArgument(
            fmt::format("-o {}: write a .png picture or an .exr of the linear radiance", a.output));
    }
    if (!(a.exposure >= 0.0) || !std::isfinite(a.exposure)) {
        throw ms::InvalidArgument(fmt::format("--exposure {}: must be >= 0", a.exposure));
    }
    mb::CheckerRenderOptions o = a.render;
    std::tie(o.width, o.height) = ParseResolution(a.res, "--res", 8192);
    mb::ValidateCheckerRender(o);
    std::unique_ptr<mb::Brdf> brdf, ridges;
    mb::RadianceImage radiance;
    if (a.pattern == "smileys") {
        // C4 Fig. 13: the sinusoid pair on one diagonal, the ridged pair on the other.
        ResolveIor(a.model);
        mb::ModelOptions sinusoid = a.model.options, ridged = a.model.options;
        sinusoid.model = "sinusoid";
        ridged.model = "ridged";
        try {
            brdf = mb::MakeModel(sinusoid);
            ridges = mb::MakeModel(ridged);
        } catch (const ms::InvalidArgument& e) {
            throw ms::InvalidArgument(fmt::format("--pattern smileys: {}", e.what()));
        }
        radiance = mb::RenderSmileys(*brdf, *ridges, o);
    } else {
        brdf = BuildModel(a.model);
        radiance = mb::RenderChecker(*brdf, o);
    }
    ms::image::FloatImage linear(radiance.width, radiance.height, 1, radiance.radiance);
    if (ext == ".exr") {
        ms::image::WriteImage(a.output, linear);
    } else {
        // Auto exposure: the 99th percentile of the lit pixels maps to white.
        double scale = a.exposure;
        if (scale == 0.0) {
            std::vector<float> lit;
            for (float v : radiance.radiance) {
                if (v > 0.0f) lit.push_back(v);
            }
            if (!lit.empty()) {
                const std::size_t k = std::min(lit.size() - 1, lit.size() * 99 / 100);
                std::nth_element(lit.begin(), lit.begin() + static_cast<std::ptrdiff_t>(k),
                                 lit.end());
                scale = lit[k] > 0.0f ? 1.0 / lit[k] : 1.0;
            } else {
                scale = 1.0;
            }
        }
        ms::image::TonemapOptions t;
        t.exposure_ev = static_cast<float>(std::log2(scale));
        ms::image::WriteImage(a.output, ms::image::Tonemap(linear, t));
    }
    std::cerr << fmt::format("brdf: wrote {} ({}x{}, {}{})\n", a.output, o.width, o.height,
                             brdf->Describe(), ridges ? " and " + ridges->Describe() : "");
}

// ---------------------------------------------------------------------------
// compare

struct CompareArgs {
    std::string a, b;
    double theta_i = -1.0, phi_i = 0.0, wavelength = 0.0;
    bool raw = false, json = false;
};

// A slice from a brdf CSV, or from a BSDF file (bsdfgen's, or brdf eval
// --exr): the incident direction nearest (theta_i, phi_i) from above (the
// first when theta_i < 0), the wavelength nearest (the first when 0), its
// upper hemisphere.
mb::SliceData ReadSlice(const std::string& path, const CompareArgs& a, std::string* what) {
    if (ms::LowerExtension(path) == ".csv") {
        *what = "csv";
        return mb::ParseSliceCsv(ms::ReadFileToString(path), path);
    }
    const bs::BsdfTable summary = bs::ReadBsdfSummary(path);
    std::size_t best = summary.incident.size();
    double best_dot = -2.0;
    const bs::Direction want =
        bs::IncidentDirection{std::max(a.theta_i, 0.0), a.phi_i, false}.ToDirection();
    for (std::size_t i = 0; i < summary.incident.size(); ++i) {
        if (summary.incident[i].from_below) continue;
        const bs::Direction d = summary.incident[i].ToDirection();
        const double dot = d.x * want.x + d.y * want.y + d.z * want.z;
        if (a.theta_i < 0.0) {
            best = i;
            break;
        }
        if (dot > best_dot) {
            best_dot = dot;
            best = i;
        }
    }
    if (best == summary.incident.size()) {
        throw ms::DataError(fmt::format("{}: no slice for light from above", path));
    }
    std::size_t wl = 0;
    if (a.wavelength > 0.0) {
        for (std::size_t l = 1; l < summary.wavelengths_nm.size(); ++l) {
            if (std::abs(summary.wavelengths_nm[l] - a.wavelength) <
                std::abs(summary.wavelengths_nm[wl] - a.wavelength))
                wl = l;
        }
    }
    const bs::Slice s = bs::ReadBsdfSlice(path, best, wl);
    const double factor = a.raw ? 1.0 : s.normalisation_factor;
    mb::SliceData d;
    d.grid = mb::SliceGrid{summary.grid.width, summary.grid.height};
    d.source = path;
    const std::size_t n = d.grid.bin_count();
    d.values.resize(n);
    d.standard_error.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        d.values[k] = s.Value(k) * factor;
        d.standard_error[k] = double(s.standard_error[k]) * factor;
    }
    *what = fmt::format("theta_i = {} deg, phi_i = {} deg, {} nm", s.incident.theta_deg,
                        s.incident.phi_deg, s.wavelength_nm);
    return d;
}

void RunCompare(const CompareArgs& a) {
    if (!std::isfinite(a.theta_i) || a.theta_i >= 90.0) {
        throw ms::InvalidArgument(fmt::format("--theta-i {}: allowed [0, 90)", a.theta_i));
    }
    if (!std::isfinite(a.wavelength) || a.wavelength < 0.0) {
        throw ms::InvalidArgument(fmt::format("--wavelength {}: allowed > 0", a.wavelength));
    }
    std::string what_a, what_b;
    const mb::SliceData da = ReadSlice(a.a, a, &what_a);
    const mb::SliceData db = ReadSlice(a.b, a, &what_b);
    const mb::SliceComparison c = mb::CompareSlices(da, db);
    if (a.json) {
        ms::cli::PrintJson({{"a", {{"file", a.a}, {"slice", what_a}}},
                            {"b", {{"file", a.b}, {"slice", what_b}}},
                            {"resolution", {da.grid.width, da.grid.height}},
                            {"relative_l1", c.relative_l1},
                            {"rms_per_sr", c.rms},
                            {"relative_rms", c.relative_rms},
                            {"energy_a", c.energy_a},
                            {"energy_b", c.energy_b},
                            {"energy_difference", c.energy_difference},
                            {"relative_energy_difference", c.relative_energy_difference},
                            {"peak_a_per_sr", c.peak_a},
                            {"peak_b_per_sr", c.peak_b},
                            {"peak_direction_a", VecJson(c.peak_direction_a)},
                            {"peak_direction_b", VecJson(c.peak_direction_b)},
                            {"peak_shift_deg", c.peak_shift_deg},
                            {"noise_l1_b", c.noise_l1}});
        return;
    }
    std::cout << fmt::format(
        "A: {} ({})\nB: {} ({}), the reference\n{}x{} bins\n"
        "relative L1        {:.4f}   (B's Monte Carlo noise alone: {:.4f})\n"
        "RMS                {:.4g} 1/sr (relative {:.4f})\n"
        "energy A, B        {:.5f}, {:.5f} (difference {:+.5f}, relative {:+.4f})\n"
        "peak A, B          {:.4g}, {:.4g} 1/sr, shifted by {:.2f} deg\n",
        a.a, what_a, a.b, what_b, da.grid.width, da.grid.height, c.relative_l1, c.noise_l1, c.rms,
        c.relative_rms, c.energy_a, c.energy_b, c.energy_difference, c.relative_energy_difference,
        c.peak_a, c.peak_b, c.peak_shift_deg);
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{
        "brdf: analytic BRDFs - the ridged model of C3, the sinusoid of C4 App. B, anisotropic "
        "Beckmann and GGX - as slices in bsdfgen's layout, C3's rotation-contrast study and C4's "
        "orientation contrast, checkerboard and smiley pictures, and error metrics between slices "
        "or BSDF files. Frame: z = n; the sample's ridges run along "
        "azimuth phi_s (0: along x, pitch normal tilted towards +y).",
        "brdf"};
    ms::cli::ConfigureApp(app);
    app.require_subcommand(1);
    std::string command_line;
    for (int i = 0; i < argc; ++i) command_line += (i ? " " : "") + std::string(argv[i]);

    EvalArgs ev;
    auto* eval = app.add_subcommand(
        "eval", "One slice (incident direction) in bsdfgen's orthographic layout (C5 Eq 11)");
    AddModelOptions(eval, ev.model, true);
    eval->add_option("--theta-i", ev.spec.theta_i_deg, "incident polar angle (deg), [0, 90)")
        ->capture_default_str();
    eval->add_option("--phi-i", ev.spec.phi_i_deg, "incident azimuth (deg)")->capture_default_str();
    eval->add_option("--phi-s", ev.spec.phi_s_deg,
                     "rotation of the sample about n (deg): the ridges' azimuth")
        ->capture_default_str();
    eval->add_option("--wavelength", ev.spec.wavelength_nm, "nm")->capture_default_str();
    eval->add_option("--res", ev.res, "bins per hemisphere: N or WxH")->capture_default_str();
    eval->add_option("--method", ev.method,
                     "bins by quadrature (f averaged over NxN points a bin) or sampling (Monte "
                     "Carlo with the model's sampler, as bsdfgen; for lobes narrower than a bin)")
        ->capture_default_str();
    eval->add_option("--supersample", ev.spec.supersample,
                     "quadrature: NxN points a bin (bsdfgen's bins are averages), [1, 256]")
        ->capture_default_str();
    eval->add_option("--samples", ev.samples, "sampling: directions drawn")->capture_default_str();
    eval->add_option("--seed", ev.seed, "sampling: random seed")->capture_default_str();
    eval->add_option("-o,--output", ev.picture, "picture of the slice (.png), as bsdfgen draws it");
    eval->add_flag("--log", ev.log, "log2 false colour over 2^-10..2^10 (C5 Fig. 5)");
    eval->add_option("--exposure", ev.exposure, "linear picture: f·exposure = 1 is white (0: auto)")
        ->capture_default_str();
    eval->add_option("--csv", ev.csv, "raw values: one row per bin with its direction");
    eval->add_option("--exr", ev.exr,
                     "raw values as bsdfgen's BSDF file (multi-part OpenEXR; bin directions "
                     "from the grid, docs/formats/bsdf.md)");
    eval->add_flag("--json", ev.json, "print the summary as JSON");

    ContrastArgs ct;
    ct.model.options.alpha_u = ct.study.surface.alpha_u;
    ct.model.options.alpha_v = ct.study.surface.alpha_v;
    ct.model.options.eta = ct.study.surface.eta;
    ct.model.options.rho_d = ct.study.surface.rho_d;
    auto* contrast = app.add_subcommand(
        "contrast", "C3's study: mean contrasts after rotation by 90 deg, per parameter (Fig. 8)");
    AddModelOptions(contrast, ct.model, true);
    contrast
        ->add_option("--study", ct.study_name,
                     "c3: C3's ridge-angle study (Fig. 8); orientation: one pattern in two "
                     "orientations under a circling light (C4 Fig. 14); auto: c3 for --model "
                     "ridged, orientation otherwise")
        ->capture_default_str();
    ct.c3_only = {
        contrast->add_option("--theta-l", ct.study.theta_l_deg, "c3: light-camera angle (deg)")
            ->capture_default_str(),
        contrast
            ->add_option("--tilt-plane", ct.tilt_plane,
                         "c3: the camera-light rig tilts across the light's offset, or along it")
            ->capture_default_str(),
        contrast->add_option("--camera-tilts", ct.tilts, "c3: camera tilts theta_c (deg)")
            ->capture_default_str(),
        contrast->add_option("--rotations", ct.rotations, "c3: sample rotations phi_s (deg), >= 2")
            ->capture_default_str(),
        contrast->add_option("--ridge-angles", ct.ridges, "c3: ridge angles theta_r (deg)")
            ->capture_default_str()};
    ct.orientation_only = {
        contrast
            ->add_option("--light-theta", ct.orientation.light_theta_deg,
                         "orientation: light polar angle (deg), [0, 90)")
            ->capture_default_str(),
        contrast->add_option("--light-azimuths", ct.azimuths, "orientation: light azimuths (deg)")
            ->capture_default_str(),
        contrast
            ->add_option("--camera-theta", ct.orientation.camera_theta_deg,
                         "orientation: camera polar angle (deg), [0, 90)")
            ->capture_default_str(),
        contrast
            ->add_option("--camera-phi", ct.orientation.camera_phi_deg,
                         "orientation: camera azimuth (deg)")
            ->capture_default_str()};
    double contrast_wavelength = 550.0;
    contrast->add_option("--wavelength", contrast_wavelength, "nm")->capture_default_str();
    contrast->add_flag("--json", ct.json, "every exposure, contrast and mean as JSON");

    RenderArgs rd;
    auto* render = app.add_subcommand(
        "render",
        "A quad with a checkerboard of orthogonally oriented samples (C3 Fig. 2), or C4 Fig. "
        "13's four smileys (the sinusoid and the ridges, each in two orientations)");
    AddModelOptions(render, rd.model, true);
    render
        ->add_option("--pattern", rd.pattern,
                     "checker (--model), or smileys (the sinusoid options and --theta-r)")
        ->capture_default_str();
    render->add_option("--res", rd.res, "pixels: N or WxH")->capture_default_str();
    render->add_option("--squares", rd.render.checker_squares, "checker squares per side")
        ->capture_default_str();
    render
        ->add_option("--phi-s", rd.render.phi_s_deg,
                     "ridge azimuth of the even squares (deg); odd squares +90")
        ->capture_default_str();
    render
        ->add_option("--quad-rotation", rd.render.quad_rotation_deg,
                     "rotation of the whole quad about n (deg), e.g. 90 for 'after'")
        ->capture_default_str();
    render->add_option("--camera-theta", rd.render.camera_theta_deg, "camera polar angle (deg)")
        ->capture_default_str();
    render->add_option("--camera-phi", rd.render.camera_phi_deg, "camera azimuth (deg)")
        ->capture_default_str();
    render
        ->add_option("--camera-distance", rd.render.camera_distance,
                     "in quad sides, > 1 (pinhole camera aimed at the centre)")
        ->capture_default_str();
    render->add_option("--light-theta", rd.render.light_theta_deg, "directional light polar (deg)")
        ->capture_default_str();
    render->add_option("--light-phi", rd.render.light_phi_deg, "light azimuth (deg)")
        ->capture_default_str();
    render->add_option("--supersample", rd.render.supersample, "NxN rays per pixel, [1, 16]")
        ->capture_default_str();
    render->add_option("--wavelength", rd.render.wavelength_nm, "nm")->capture_default_str();
    render
        ->add_option("--exposure", rd.exposure,
                     "radiance·exposure = 1 is white (0: the 99th percentile of the quad)")
        ->capture_default_str();
    render->add_option("-o,--output", rd.output, ".png picture, or .exr linear radiance")
        ->required();

    CompareArgs cp;
    auto* compare = app.add_subcommand(
        "compare",
        "Error metrics of slice A against reference B: relative L1, RMS, energy, peak shift");
    compare->add_option("a", cp.a, "slice A: brdf eval --csv file, or a BSDF file")->required();
    compare->add_option("b", cp.b, "slice B (the reference), likewise")->required();
    compare->add_option("--theta-i", cp.theta_i,
                        "BSDF files: the slice nearest this incidence (deg; default the first)");
    compare->add_option("--phi-i", cp.phi_i, "BSDF files: its azimuth (deg)")
        ->capture_default_str();
    compare->add_option("--wavelength", cp.wavelength,
                        "BSDF files: the nearest wavelength (nm; default the first)");
    compare->add_flag("--raw", cp.raw, "BSDF files: ignore their normalisation");
    compare->add_flag("--json", cp.json, "machine-readable output");

    return ms::cli::Run(app, argc, argv, [&] {
        if (eval->parsed()) {
            RunEval(ev, command_line);
        } else if (contrast->parsed()) {
            ct.study.wavelength_nm = ct.orientation.wavelength_nm = contrast_wavelength;
            RunContrast(ct);
        } else if (render->parsed()) {
            RunRender(rd);
        } else if (compare->parsed()) {
            RunCompare(cp);
        }
    });
}
