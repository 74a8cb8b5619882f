// dlp-slice: grayscale DLP slicing with surface microstructure control
// (thesis C4). Parses, calls microscatter::dlp, prints.
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include "microscatter/cli/cli.h"
#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "microscatter/dlp/calibrate.h"
#include "microscatter/dlp/cure.h"
#include "microscatter/dlp/output.h"
#include "microscatter/dlp/pattern.h"
#include "microscatter/dlp/predict.h"
#include "microscatter/dlp/printer.h"
#include "microscatter/dlp/slice.h"
#include "microscatter/image/image.h"
#include "microscatter/microgeom/heightmap.h"
#include "microscatter/microgeom/io.h"
#include "microscatter/microgeom/metrics.h"

namespace ms = microscatter;
namespace dlp = microscatter::dlp;
namespace mg = microscatter::microgeom;
using nlohmann::json;

namespace {

// "2560x1600".
void ParseResolution(const std::string& text, int& x, int& y) {
    const std::size_t sep = text.find_first_of("xX");
    auto number = [](std::string_view s, int& v) {
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
        return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
    };
    const std::string_view all(text);
    if (sep == std::string::npos || !number(all.substr(0, sep), x) ||
        !number(all.substr(sep + 1), y)) {
        throw ms::InvalidArgument(fmt::format(
            "--resolution '{}': expected WIDTHxHEIGHT in pixels, e.g. 2560x1600", text));
    }
}

// "1000,2000" (µm).
void ParsePoint(const std::string& text, double& x, double& y) {
    const std::size_t sep = text.find(',');
    auto number = [](std::string_view s, double& v) {
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
        return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
    };
    const std::string_view all(text);
    if (sep == std::string::npos || !number(all.substr(0, sep), x) ||
        !number(all.substr(sep + 1), y)) {
        throw ms::InvalidArgument(
            fmt::format("--at '{}': expected X,Y in µm, e.g. 1000,2000", text));
    }
}

// "2000x1500" (µm), both > 0.
void ParseSizeUm(const std::string& text, double& x, double& y) {
    const std::size_t sep = text.find_first_of("xX");
    auto number = [](std::string_view s, double& v) {
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
        return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
    };
    const std::string_view all(text);
    if (sep == std::string::npos || !number(all.substr(0, sep), x) ||
        !number(all.substr(sep + 1), y) || !(x > 0 && y > 0)) {
        throw ms::InvalidArgument(fmt::format(
            "--size '{}': expected WIDTHxHEIGHT in µm, both > 0, e.g. 2000x2000", text));
    }
}

struct PrinterArgs {
    std::string name = "dlp9000-1x";
    std::string file;
    double pitch_um = 0, layer_um = 0;
    std::string resolution;
    bool mirror_x = false, mirror_y = false;
};

void AddPrinterOptions(CLI::App* cmd, PrinterArgs& a) {
    std::string names;
    for (const auto& n : dlp::PrinterNames()) names += (names.empty() ? "" : ", ") + n;
    cmd->add_option("--printer", a.name, "named printer profile (" + names + ")")
        ->capture_default_str();
    cmd->add_option("--printer-file", a.file, "printer profile file (key = value), instead");
    cmd->add_option("--pitch-um", a.pitch_um, "override the pixel pitch (µm)");
    cmd->add_option("--resolution", a.resolution, "override the projector resolution WxH");
    cmd->add_option("--layer-um", a.layer_um, "override the layer thickness (µm)");
    cmd->add_flag("--mirror-x", a.mirror_x, "mirror the images left-right");
    cmd->add_flag("--mirror-y", a.mirror_y, "mirror the images top-bottom");
}

dlp::PrinterProfile MakePrinter(const PrinterArgs& a, const CLI::App* cmd) {
    dlp::PrinterProfile p =
        a.file.empty() ? dlp::NamedPrinter(a.name) : dlp::ReadPrinterProfile(a.file);
    if (cmd->count("--pitch-um")) p.pixel_pitch_um = a.pitch_um;
    if (cmd->count("--layer-um")) p.layer_um = a.layer_um;
    if (!a.resolution.empty()) ParseResolution(a.resolution, p.resolution_x, p.resolution_y);
    p.mirror_x = p.mirror_x || a.mirror_x;
    p.mirror_y = p.mirror_y || a.mirror_y;
    if (cmd->count("--pitch-um") || cmd->count("--layer-um") || !a.resolution.empty()) {
        p.name += " (modified)";
    }
    dlp::CheckPrinterProfile(p, "--printer");
    return p;
}

json SummaryJson(const dlp::SliceSummary& s, const dlp::PrinterProfile& p,
                 const dlp::SliceOptions& so, const dlp::WriteOptions& wo, double total_s) {
    double gray_sum = 0;
    for (int b = 1; b < 256; ++b) gray_sum += static_cast<double>(s.histogram[b]) * b;
    return json{
        {"output", s.output},
        {"printer",
         {{"name", p.name},
          {"resolution", {p.resolution_x, p.resolution_y}},
          {"pixel_pitch_um", p.pixel_pitch_um},
          {"layer_um", p.layer_um},
          {"mirror_x", p.mirror_x},
          {"mirror_y", p.mirror_y}}},
        {"aa", dlp::AntialiasingName(so.aa)},
        {"subslices", so.aa == dlp::Antialiasing::kSubslices ? so.subslices : 1},
        {"engine", dlp::EngineName(so.engine)},
        {"pattern", dlp::DescribePattern(wo.pattern)},
        {"cure", wo.gray.cure ? json{{"alpha_um", wo.gray.cure->alpha_um},
                                     {"beta_um", wo.gray.cure->beta_um},
                                     {"gamma", wo.gray.cure->gamma}}
                              : json("none")},
        {"bits", wo.gray.bits},
        {"dither", wo.gray.dither},
        {"layers", s.layers},
        {"volume",
         {{"mesh_um3", s.mesh_volume_um3},
          {"sliced_um3", s.sliced_volume_um3},
          {"printed_um3", s.printed_volume_um3},
          {"sliced_relative_error", s.sliced_volume_um3 / s.mesh_volume_um3 - 1},
          {"printed_relative_error", s.printed_volume_um3 / s.mesh_volume_um3 - 1}}},
        {"gray",
         {{"lit_pixels", s.lit_pixels},
          {"partial_pixels", s.partial_pixels},
          {"mean_lit", s.lit_pixels ? gray_sum / static_cast<double>(s.lit_pixels) : 0.0}}},
        {"time",
         {{"slice_s", s.slice_seconds},
          {"total_s", total_s},
          {"layers_per_s", s.layers / s.slice_seconds}}},
    };
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{
        "Grayscale DLP slicing with exact 3D antialiasing, surface patterns and "
        "cure-curve inversion (thesis C4).\nLengths in µm unless named otherwise.",
        "dlp-slice"};
    ms::cli::ConfigureApp(app);
    app.require_subcommand(1);

    // ---- slice
    auto* slice =
        app.add_subcommand("slice", "Slice a closed mesh into an SL1 archive or a PNG stack");
    std::string mesh_path, output;
    PrinterArgs printer_args;
    dlp::Placement placement;
    std::string at;
    std::string aa = "exact", engine = "raster", pattern = "none", cure = "c4";
    dlp::SliceOptions slice_options;
    dlp::WriteOptions write_options;
    bool json_out = false;
    slice->add_option("mesh", mesh_path, "closed mesh (.stl, .obj, .ply, .off)")->required();
    slice->add_option("-o,--output", output, "out.sl1, or a folder/ for a PNG stack (%05d.png)")
        ->required();
    AddPrinterOptions(slice, printer_args);
    slice->add_option("--scale", placement.scale, "mesh units to µm (1000: the mesh is in mm)")
        ->capture_default_str();
    slice->add_option("--at", at, "put the mesh's lower corner at X,Y µm (default: centred)");
    slice
        ->add_option("--aa", aa,
                     "antialiasing: 2d (mid-layer area), 3d (K subslices), exact "
                     "(voxel volume)")
        ->capture_default_str();
    slice->add_option("--subslices", slice_options.subslices, "K for --aa 3d")
        ->capture_default_str();
    slice->add_option("--engine", engine, "raster (exact areas) or ray (Embree, sampled in x, y)")
        ->capture_default_str();
    slice
        ->add_option("--ray-samples", slice_options.ray_samples,
                     "ray engine: n×n jittered samples per pixel")
        ->capture_default_str();
    slice->add_option("--seed", slice_options.seed, "seed of the ray jitter")
        ->capture_default_str();
    slice
        ->add_option("--pattern", pattern,
                     "surface pattern: sinusoid:λu,λv | noise:A=0.625,B=32 | ridges:angle,pitch "
                     "| none (each with optional ,depth=D ,angle=DEG)")
        ->capture_default_str();
    slice->add_option("--cure", cure, "cure curve to invert: c4 | alpha,beta,gamma | none")
        ->capture_default_str();
    slice->add_option("--bits", write_options.gray.bits, "projector bit depth, 1..8")
        ->capture_default_str();
    slice->add_flag("--dither", write_options.gray.dither, "Floyd–Steinberg dithering to --bits");
    slice->add_option("--material", write_options.material, "material name for the archive")
        ->capture_default_str();
    bool skip_self_check = false;
    slice->add_flag("--no-self-intersection-check", skip_self_check,
                    "skip the check that no two triangles cross (about 1 s per 75 k triangles)");
    slice->add_flag("--json", json_out, "print the summary as JSON");

    // ---- info
    auto* info = app.add_subcommand("info", "Read an SL1 archive back and summarise it");
    std::string info_path;
    bool info_json = false;
    info->add_option("archive", info_path, "the .sl1 archive")->required();
    info->add_flag("--json", info_json, "print JSON");

    // ---- calibrate
    auto* cal = app.add_subcommand("calibrate", "Write a calibration layer image (C4 Figs 8, 9)");
    PrinterArgs cal_printer;
    std::string cal_kind = "gradient", cal_out, cal_cure = "c4";
    int band_px = 4;
    AddPrinterOptions(cal, cal_printer);
    cal->add_option("--pattern", cal_kind,
                    "gradient | log-gradient (Eq 2 of a linear ramp) | "
                    "checker (36 repetitions, Fig. 8)")
        ->capture_default_str();
    cal->add_option("--band-px", band_px, "gradient: columns per gray value")
        ->capture_default_str();
    cal->add_option("--cure", cal_cure, "log-gradient: the curve to invert (c4 | alpha,beta,gamma)")
        ->capture_default_str();
    cal->add_option("-o,--output", cal_out, "the image (.png)")->required();

    // ---- fit-cure
    auto* fitc = app.add_subcommand("fit-cure", "Fit C4 Eq 1 to measured voxel heights");
    std::string fit_csv;
    bool fit_json = false;
    fitc->add_option("heights", fit_csv, "CSV of intensity,height_um (intensity 0..1 or 0..255)")
        ->required();
    fitc->add_flag("--json", fit_json, "print JSON");

    // ---- predict
    auto* pred = app.add_subcommand(
        "predict", "Predict the printed top surface of a layer image or pattern (C4 §5)");
    PrinterArgs pred_printer;
    std::string pred_image, pred_pattern, pred_size = "2000x2000", pred_out, pred_cure = "c4";
    dlp::PredictOptions pred_options;
    bool pred_json = false;
    AddPrinterOptions(pred, pred_printer);
    pred->add_option("--image", pred_image, "a layer image (8-bit gray PNG) to predict");
    pred->add_option("--pattern", pred_pattern, "or a pattern on a flat top face (as slice)");
    pred->add_option("--size", pred_size, "the pattern's patch, WIDTHxHEIGHT µm")
        ->capture_default_str();
    pred->add_option("--cure", pred_cure, "the cure curve of the image (c4 | a,b,g | none)")
        ->capture_default_str();
    pred->add_option("--ground", pred_options.ground_scale,
                     "scale of C4's ground-noise model (0: the input alone)")
        ->capture_default_str();
    pred->add_option("--seed", pred_options.seed, "seed of the ground noise")
        ->capture_default_str();
    pred->add_option("-o,--output", pred_out, "the heightmap (.exr, µm)")->required();
    pred->add_flag("--json", pred_json, "print JSON");

    return ms::cli::Run(app, argc, argv, [&] {
        if (slice->parsed()) {
            const auto start = std::chrono::steady_clock::now();
            // Everything is checked before the mesh is read.
            const dlp::PrinterProfile printer = MakePrinter(printer_args, slice);
            slice_options.aa = dlp::ParseAntialiasing(aa);
            slice_options.engine = dlp::ParseEngine(engine);
            dlp::CheckSliceOptions(slice_options);
            write_options.pattern = dlp::ParsePattern(pattern);
            dlp::CheckPattern(write_options.pattern, printer.layer_um);
            write_options.gray.cure = dlp::ParseCureCurve(cure);
            dlp::CheckGrayOptions(write_options.gray);
            if (!at.empty()) {
                placement.center = false;
                ParsePoint(at, placement.x_um, placement.y_um);
            }
            dlp::CheckOutput(output);

            const mg::Mesh mesh = mg::ReadMesh(mesh_path);
            dlp::CheckClosedMesh(mesh);
            if (!skip_self_check) dlp::CheckSelfIntersections(mesh);
            const mg::Mesh placed = dlp::PlaceOnPlatform(mesh, printer, placement);
            const double volume = dlp::MeshVolume(placed);
            const dlp::Slicer slicer(placed, printer, slice_options);
            ms::cli::ProgressBar bar("slicing", slicer.layer_count());
            write_options.progress = [&](int done, int total) {
                bar.Update(done, fmt::format("layer {}/{}", done, total));
            };
            const dlp::SliceSummary s = dlp::WriteSlices(slicer, output, write_options, volume);
            bar.Finish();
            const double total_s =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            const json j = SummaryJson(s, printer, slice_options, write_options, total_s);
            if (json_out) {
                ms::cli::PrintJson(j);
            } else {
                fmt::print("{}: {} layers of {}×{} at {} µm, {} µm layers ({}{}, {} engine)\n",
                           s.output, s.layers, s.width, s.height, s.pixel_pitch_um, s.layer_um,
                           dlp::AntialiasingName(slice_options.aa),
                           slice_options.aa == dlp::Antialiasing::kSubslices
                               ? fmt::format(" K = {}", slice_options.subslices)
                               : "",
                           dlp::EngineName(slice_options.engine));
                fmt::print(
                    "  volume: mesh {:.6g} µm³, sliced {:.6g} ({:+.2e}), printed {:.6g} "
                    "({:+.2e})\n",
                    s.mesh_volume_um3, s.sliced_volume_um3,
                    s.sliced_volume_um3 / s.mesh_volume_um3 - 1, s.printed_volume_um3,
                    s.printed_volume_um3 / s.mesh_volume_um3 - 1);
                fmt::print("  pixels: {} lit, {} gray; pattern {}; {} bits{}\n", s.lit_pixels,
                           s.partial_pixels, dlp::DescribePattern(write_options.pattern),
                           write_options.gray.bits, write_options.gray.dither ? " dithered" : "");
                fmt::print(
                    "  time: {:.3f} s slicing and writing ({:.1f} layers/s), {:.3f} s in "
                    "all\n",
                    s.slice_seconds, s.layers / s.slice_seconds, total_s);
            }
        } else if (cal->parsed()) {
            const dlp::PrinterProfile printer = MakePrinter(cal_printer, cal);
            const auto kind = dlp::ParseCalibrationKind(cal_kind);
            const auto curve = dlp::ParseCureCurve(cal_cure);
            ms::CheckOutputPath(cal_out);
            const auto bytes =
                dlp::CalibrationImage(kind, printer, curve.value_or(dlp::CureCurve{}), band_px);
            ms::image::WriteImage(cal_out, ms::image::ByteImage(printer.resolution_x,
                                                                printer.resolution_y, 1, bytes));
            fmt::print("{}: {} calibration image, {}×{} pixels of {} µm\n", cal_out, cal_kind,
                       printer.resolution_x, printer.resolution_y, printer.pixel_pitch_um);
        } else if (fitc->parsed()) {
            const dlp::CureFit f = dlp::FitCureCurve(dlp::ReadCureSamples(fit_csv));
            if (fit_json) {
                ms::cli::PrintJson(json{{"alpha_um", f.curve.alpha_um},
                                        {"beta_um", f.curve.beta_um},
                                        {"gamma", f.curve.gamma},
                                        {"alpha_se_um", f.alpha_se_um},
                                        {"beta_se_um", f.beta_se_um},
                                        {"gamma_se", f.gamma_se},
                                        {"rms_residual_um", f.rms_residual_um},
                                        {"samples", f.samples_used},
                                        {"iterations", f.iterations}});
            } else {
                fmt::print(
                    "alpha = {:.4f} ± {:.4f} µm\nbeta  = {:.4f} ± {:.4f} µm\n"
                    "gamma = {:.5f} ± {:.5f}\nrms residual {:.4f} µm over {} samples "
                    "({} iterations)\n--cure {:.6g},{:.6g},{:.6g}\n",
                    f.curve.alpha_um, f.alpha_se_um, f.curve.beta_um, f.beta_se_um, f.curve.gamma,
                    f.gamma_se, f.rms_residual_um, f.samples_used, f.iterations, f.curve.alpha_um,
                    f.curve.beta_um, f.curve.gamma);
            }
        } else if (pred->parsed()) {
            const dlp::PrinterProfile printer = MakePrinter(pred_printer, pred);
            pred_options.gray.cure = dlp::ParseCureCurve(pred_cure);
            if (pred_image.empty() == pred_pattern.empty()) {
                throw ms::InvalidArgument("predict: give either --image or --pattern");
            }
            ms::CheckOutputPath(pred_out);
            std::vector<std::uint8_t> bytes;
            int w = 0, h = 0;
            if (!pred_image.empty()) {
                const ms::image::FloatImage img = ms::image::ReadImage(pred_image);
                w = img.width();
                h = img.height();
                bytes.resize(static_cast<std::size_t>(w) * h);
                for (int j = 0; j < h; ++j) {
                    for (int i = 0; i < w; ++i) {
                        bytes[static_cast<std::size_t>(j) * w + i] = static_cast<std::uint8_t>(
                            std::lround(std::clamp(img.at(i, j, 0), 0.0f, 1.0f) * 255));
                    }
                }
            } else {
                double sx = 0, sy = 0;
                ParseSizeUm(pred_size, sx, sy);
                w = std::max(1, static_cast<int>(std::lround(sx / printer.pixel_pitch_um)));
                h = std::max(1, static_cast<int>(std::lround(sy / printer.pixel_pitch_um)));
                bytes =
                    dlp::PatternLayer(dlp::ParsePattern(pred_pattern), w, h, printer.pixel_pitch_um,
                                      printer.layer_um, pred_options.gray);
            }
            const mg::Heightmap map = dlp::PredictSurface(bytes, w, h, printer.pixel_pitch_um,
                                                          printer.layer_um, pred_options);
            mg::WriteHeightmap(pred_out, map);
            const mg::HeightStats stats = mg::HeightmapHeightStats(map);
            const double sdq = dlp::RmsSlope(map);
            if (pred_json) {
                ms::cli::PrintJson(json{{"output", pred_out},
                                        {"width", w},
                                        {"height", h},
                                        {"pitch_um", printer.pixel_pitch_um},
                                        {"sa_um", stats.sa_um},
                                        {"sq_um", stats.sq_um},
                                        {"sdq", sdq},
                                        {"ground", pred_options.ground_scale}});
            } else {
                fmt::print("{}: {}×{} heights at {} µm; Sa {:.3f} µm, Sq {:.3f} µm, Sdq {:.4f}\n",
                           pred_out, w, h, printer.pixel_pitch_um, stats.sa_um, stats.sq_um, sdq);
            }
        } else if (info->parsed()) {
            const dlp::Sl1Archive a = dlp::ReadSl1(info_path);
            if (info_json) {
                ms::cli::PrintJson(json{{"archive", info_path},
                                        {"layers", a.layer_names.size()},
                                        {"width", a.width},
                                        {"height", a.height},
                                        {"thumbnails", a.thumbnails},
                                        {"intensity_volume_um3", a.intensity_volume_um3},
                                        {"config", a.config},
                                        {"prusaslicer", a.prusaslicer}});
            } else {
                fmt::print("{}: {} layers of {}×{}, intensity volume {:.6g} µm³\n", info_path,
                           a.layer_names.size(), a.width, a.height, a.intensity_volume_um3);
                for (const auto& [k, v] : a.config)
                    fmt::print("  config.ini       {} = {}\n", k, v);
                for (const auto& [k, v] : a.prusaslicer) {
                    fmt::print("  prusaslicer.ini  {} = {}\n", k, v);
                }
                for (const auto& t : a.thumbnails) fmt::print("  thumbnail        {}\n", t);
            }
        }
    });
}
