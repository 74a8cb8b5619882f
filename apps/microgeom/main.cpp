// microgeom: make, import, refine, roughen, inspect and picture microgeometry
// meshes. Parses, calls microscatter::microgeom, prints.
#include <fmt/format.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <optional>

#include "microscatter/cli/cli.h"
#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "microscatter/image/image.h"
#include "microscatter/microgeom/heightmap.h"
#include "microscatter/microgeom/io.h"
#include "microscatter/microgeom/metrics.h"
#include "microscatter/microgeom/noise.h"
#include "microscatter/microgeom/normals.h"
#include "microscatter/microgeom/preview.h"
#include "microscatter/microgeom/procedural.h"
#include "microscatter/microgeom/subdivide.h"

namespace ms = microscatter;
namespace mg = microscatter::microgeom;
using nlohmann::json;

namespace {

// "100x100" or "100" (square), in µm; decimal numbers only.
mg::PatchSize ParseSize(const std::string& text) {
    auto number = [&](std::string_view part, double& value) {
        const char* end = part.data() + part.size();
        const auto result = std::from_chars(part.data(), end, value);
        return !part.empty() && result.ec == std::errc() && result.ptr == end;
    };
    const std::size_t x = text.find_first_of("xX");
    const std::string_view all(text);
    double w = 0, h = 0;
    const bool ok = x == std::string::npos
                        ? number(all, w) && (h = w, true)
                        : number(all.substr(0, x), w) && number(all.substr(x + 1), h);
    if (!ok) {
        throw ms::InvalidArgument(
            fmt::format("--size '{}': expected WIDTHxHEIGHT in µm, e.g. 100x100", text));
    }
    if (!(w > 0 && h > 0 && std::isfinite(w) && std::isfinite(h))) {
        throw ms::InvalidArgument(fmt::format("--size '{}': both sides must be > 0 µm", text));
    }
    return {w, h};
}

double Seconds(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// Options every command that writes a mesh shares.
struct Output {
    std::string path;
    bool ascii = false;
    std::string preview;
};

void AddOutputOptions(CLI::App* cmd, Output& out) {
    cmd->add_option("-o,--output", out.path, "mesh file to write (.ply, .obj, .stl, .off)")
        ->required();
    cmd->add_flag("--ascii", out.ascii, "write PLY/STL as text instead of binary");
    cmd->add_option("--preview", out.preview, "also write a shaded picture (.png)");
}

void CheckOutputs(const Output& out) {
    mg::MeshFormatFromPath(out.path);  // unknown extension: error before any work
    ms::CheckOutputPath(out.path);
    if (!out.preview.empty()) ms::CheckOutputPath(out.preview);
}

void WriteOutputs(const mg::Mesh& mesh, const Output& out, double seconds) {
    mg::WriteOptions options;
    options.binary = !out.ascii;
    mg::WriteMesh(out.path, mesh, options);
    std::cerr << fmt::format("microgeom: wrote {} ({} vertices, {} triangles, {}; {:.2f} s)\n",
                             out.path, mesh.vertex_count(), mesh.triangle_count(),
                             mesh.tiling.periodic ? "tileable" : "not tileable", seconds);
    if (!out.preview.empty()) {
        ms::image::WriteImage(out.preview, mg::RenderPreview(mesh));
        std::cerr << fmt::format("microgeom: wrote {}\n", out.preview);
    }
}

// Defects other than an open boundary (every patch has one), one line each.
std::string Problems(const mg::ValidationReport& v) {
    std::string out;
    for (const mg::Defect& d : v.defects) {
        if (d.kind == mg::DefectKind::kBoundaryEdge) continue;
        out +=
            fmt::format("    {}: {} x {}", d.severity == mg::Severity::kError ? "error" : "warning",
                        d.count, mg::DefectKindName(d.kind));
        if (!d.locations.empty()) {
            const auto& p = d.locations.front().position;
            out += fmt::format(", first at ({:.4g}, {:.4g}, {:.4g})", p.x, p.y, p.z);
        }
        out += "\n";
    }
    return out;
}

mg::Mesh Read(const std::string& path, bool repair, mg::ReadReport* report_out = nullptr) {
    mg::ReadOptions options;
    options.repair = repair;
    mg::ReadReport local;
    mg::ReadReport& report = report_out ? *report_out : local;
    mg::Mesh mesh = mg::ReadMesh(path, options, &report);
    for (const auto& note : report.notes)
        std::cerr << "microgeom: " << path << ": " << note << "\n";
    const std::string problems = Problems(report.validation);
    if (!problems.empty()) std::cerr << "microgeom: " << path << ":\n" << problems;
    return mesh;
}

// ---------------------------------------------------------------- info
// Whether the patch tiles: known only where the file records its tiling (PLY,
// OBJ and OFF written by this suite); STL and foreign files do not say.
enum class Tileable { kYes, kNo, kUnknown };

Tileable TileableOf(const mg::Mesh& mesh, const mg::ReadReport& report) {
    if (mesh.tiling.periodic) return Tileable::kYes;
    return report.tiling_recorded ? Tileable::kNo : Tileable::kUnknown;
}

std::string_view TileableText(Tileable tileable) {
    switch (tileable) {
        case Tileable::kYes:
            return "yes";
        case Tileable::kNo:
            return "no";
        case Tileable::kUnknown:
            break;
    }
    return "unknown (the file does not record it)";
}

json MetricsJson(const mg::Mesh& mesh, const mg::MeshMetrics& m, const mg::ValidationReport& v,
                 Tileable tileable) {
    return {{"source", mesh.source},
            {"vertices", m.vertices},
            {"triangles", m.triangles},
            {"area_um2", m.area_um2},
            {"projected_area_um2", m.projected_area_um2},
            {"upward_projected_area_um2", m.upward_projected_area_um2},
            {"bounds_um",
             {{m.bounds.min.x, m.bounds.min.y, m.bounds.min.z},
              {m.bounds.max.x, m.bounds.max.y, m.bounds.max.z}}},
            {"bounding_sphere_radius_um", m.sphere.radius_um},
            {"mean_height_um", m.heights.mean_um},
            {"sa_um", m.heights.sa_um},
            {"sq_um", m.heights.sq_um},
            {"heightfield", m.heightfield.is_heightfield},
            {"downward_triangles", m.heightfield.downward_triangles},
            {"smallest_feature_um", m.smallest_feature_um},
            {"edge_length_um", {m.min_edge_um, m.max_edge_um}},
            {"closed", v.closed()},
            {"boundary_edges", v.boundary_edge_count},
            {"components", v.component_count},
            {"tileable",
             tileable == Tileable::kUnknown ? json(nullptr) : json(tileable == Tileable::kYes)},
            {"problems", Problems(v)}};
}

void RunInfo(const std::string& path, bool repair, bool as_json) {
    mg::ReadReport report;
    const mg::Mesh mesh = Read(path, repair, &report);
    const Tileable tileable = TileableOf(mesh, report);
    const mg::MeshMetrics m = mg::ComputeMeshMetrics(mesh);
    const mg::ValidationReport v = mg::Validate(mesh);
    if (as_json) {
        ms::cli::PrintJson(MetricsJson(mesh, m, v, tileable));
        return;
    }
    fmt::print("{}\n", path);
    fmt::print("  vertices, triangles   {} , {}\n", m.vertices, m.triangles);
    fmt::print("  bounds (µm)           x {:.4g}..{:.4g}  y {:.4g}..{:.4g}  z {:.4g}..{:.4g}\n",
               m.bounds.min.x, m.bounds.max.x, m.bounds.min.y, m.bounds.max.y, m.bounds.min.z,
               m.bounds.max.z);
    fmt::print("  area A                {:.6g} µm²\n", m.area_um2);
    fmt::print("  projected area A′     {:.6g} µm² (upward-facing {:.6g} µm²)\n",
               m.projected_area_um2, m.upward_projected_area_um2);
    fmt::print("  bounding sphere r     {:.6g} µm\n", m.sphere.radius_um);
    fmt::print("  Sa, Sq                {:.6g} µm, {:.6g} µm\n", m.heights.sa_um, m.heights.sq_um);
    fmt::print("  heightfield           {}{}\n", m.heightfield.is_heightfield ? "yes" : "no",
               m.heightfield.is_heightfield ? ""
                                            : fmt::format(" ({} triangles face down: overhangs)",
                                                          m.heightfield.downward_triangles));
    fmt::print("  smallest feature      {:.4g} µm (edges {:.4g}..{:.4g} µm)\n",
               m.smallest_feature_um, m.min_edge_um, m.max_edge_um);
    fmt::print("  closed                {}{}\n", v.closed() ? "yes" : "no",
               v.closed() ? "" : fmt::format(" ({} boundary edges)", v.boundary_edge_count));
    fmt::print("  components            {}\n", v.component_count);
    fmt::print("  tileable              {}\n", TileableText(tileable));
    const std::string problems = Problems(v);
    if (!problems.empty()) fmt::print("  problems:\n{}", problems);
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{
        "Microgeometry meshes: generate, import heightmaps, subdivide, add noise, inspect, "
        "preview.\n"
        "Lengths in µm; z is the macro-surface normal.",
        "microgeom"};
    ms::cli::ConfigureApp(app);
    app.require_subcommand(1);

    // ---- generate
    auto* gen = app.add_subcommand("generate", "Make a procedural microgeometry");
    gen->require_subcommand(1);
    Output gen_out;
    // One size per shape: each has its own default.
    std::map<const CLI::App*, std::string> size_texts;
    double resolution_um = 0.0;
    auto add_common = [&](CLI::App* cmd, const char* default_size) {
        std::string& size_text = size_texts[cmd];
        size_text = default_size;
        cmd->add_option("--size", size_text, "patch size WIDTHxHEIGHT (µm)");
        cmd->add_option("--resolution", resolution_um,
                        "longest edge (µm); 0 picks one from the shape");
        AddOutputOptions(cmd, gen_out);
    };

    mg::FlatParams flat;
    auto* g_flat = gen->add_subcommand("flat", "A plane z = 0 (tileable)");
    add_common(g_flat, "10x10");

    mg::RidgedParams ridged;
    auto* g_ridged = gen->add_subcommand(
        "ridged", "Parallel ridges (thesis C3 Fig. 1): sawtooth with a steep back wall");
    g_ridged->add_option("--theta-r", ridged.ridge_angle_deg, "ridge angle θr (deg), (0, 90)");
    g_ridged->add_option("--pitch", ridged.pitch_um, "ridge period (µm)");
    g_ridged->add_option("--back-wall", ridged.back_wall_angle_deg,
                         "slope of the back wall (deg), [θr, 90]");
    std::string ridge_axis = "x";
    g_ridged->add_option("--axis", ridge_axis, "direction the ridges run along: x or y");
    add_common(g_ridged, "400x400");

    mg::SinusoidParams sinusoid;
    auto* g_sin = gen->add_subcommand("sinusoid", "z = A·sin(2πx/λu)·sin(2πy/λv) (thesis C4 Eq 3)");
    g_sin->add_option("--amplitude", sinusoid.amplitude_um, "A (µm)");
    g_sin->add_option("--wavelength-u", sinusoid.wavelength_u_um, "λu along x (µm)");
    g_sin->add_option("--wavelength-v", sinusoid.wavelength_v_um, "λv along y (µm)");
    add_common(g_sin, "40x40");

    mg::HemispheresParams hemi;
    auto* g_hemi =
        gen->add_subcommand("hemispheres", "Regular array of hemispherical caps (C5 Fig. 11)");
    g_hemi->add_option("--radius", hemi.radius_um, "cap radius (µm)");
    g_hemi->add_option("--spacing", hemi.spacing_um, "centre-to-centre distance (µm), > 2·radius");
    add_common(g_hemi, "20x20");

    mg::OverhangParams over;
    auto* g_over =
        gen->add_subcommand("overhang", "Caps with undercuts no heightmap can hold (C5 Fig. 1)");
    g_over->add_option("--radius", over.radius_um, "sphere radius R (µm)");
    g_over->add_option("--center-height", over.center_height_um,
                       "sphere centre above the base (µm), (0, R)");
    g_over->add_option("--spacing", over.spacing_um, "centre-to-centre distance (µm), > 2R");
    add_common(g_over, "12x12");

    mg::AxiconParams axicon;
    auto* g_axicon = gen->add_subcommand("axicon", "Elongated half-ellipsoids (C5 Fig. 12)");
    g_axicon->add_option("--radius-x", axicon.radius_x_um, "semi-axis along x (µm)");
    g_axicon->add_option("--radius-y", axicon.radius_y_um, "semi-axis along y (µm)");
    g_axicon->add_option("--height", axicon.height_um, "semi-axis along z (µm)");
    g_axicon->add_option("--spacing-x", axicon.spacing_x_um, "period along x (µm)");
    g_axicon->add_option("--spacing-y", axicon.spacing_y_um, "period along y (µm)");
    add_common(g_axicon, "3x3");

    mg::GratingParams grating;
    std::string grating_profile(mg::ToString(grating.profile));
    auto* g_grating = gen->add_subcommand(
        "grating",
        "1D grating: a profile along x extruded along y (tileable); sinusoidal, binary (vertical "
        "walls) or blazed (sawtooth with a vertical back wall)");
    g_grating->add_option("--profile", grating_profile, "sinusoidal, binary or blazed");
    g_grating->add_option("--period", grating.period_um,
                          "period along x (µm); the width is rounded to whole periods");
    auto* grating_depth =
        g_grating->add_option("--depth", grating.depth_um, "peak-to-valley depth (µm), > 0");
    g_grating->add_option("--duty", grating.duty, "binary: land width / period, (0, 1)");
    g_grating
        ->add_option("--blaze", grating.blaze_deg,
                     "blazed: facet angle (deg), (0, 90), instead of --depth (depth = period·tan); "
                     "0: from --depth")
        ->excludes(grating_depth);
    g_grating->add_option("--chords", grating.chords_per_period,
                          "sinusoidal: chords per period, even, >= 4");
    g_grating->add_option("--rows", grating.rows, "cells along y, >= 1");
    add_common(g_grating, "40x40");

    mg::NoiseSurfaceParams noise_surface;
    double noise_scale_um = 5.0;
    auto* g_noise = gen->add_subcommand(
        "noise", "Sparse convolution noise surface scaled to a target Sq (C5 §6)");
    g_noise->add_option("--sq", noise_surface.sq_um, "root-mean-square height Sq (µm)");
    g_noise->add_option("--scale", noise_scale_um, "noise feature size (µm)");
    g_noise->add_option("--seed", noise_surface.seed, "random seed");
    add_common(g_noise, "20x20");

    // ---- import
    auto* imp =
        app.add_subcommand("import", "Heightmap (EXR, TIFF, PNG 8/16-bit, text grid) to a mesh");
    std::string imp_path;
    mg::HeightmapReadOptions hread;
    bool imp_periodic = false;
    Output imp_out;
    imp->add_option("heightmap", imp_path, "heightmap file")->required();
    imp->add_option("--pitch", hread.pitch_um,
                    "pixel pitch (µm); default: the pitch stored in the file");
    imp->add_option("--height-scale", hread.height_scale_um,
                    "µm per stored unit (integer formats: per full scale); default 1");
    imp->add_option("--offset", hread.offset_um, "µm added to every height; default 0");
    imp->add_option("--channel", hread.channel,
                    "channel of a multi-channel image (-1: must be single-channel)");
    imp->add_flag("--periodic", imp_periodic, "treat the map as one period of a tileable surface");
    AddOutputOptions(imp, imp_out);

    // ---- subdivide
    auto* sub = app.add_subcommand("subdivide", "Split triangles until no edge exceeds a length");
    std::string sub_path;
    double max_edge_um = 0.3;
    int loop_iterations = 0;
    bool sub_repair = false;
    Output sub_out;
    sub->add_option("mesh", sub_path, "input mesh")->required();
    sub->add_option("--max-edge", max_edge_um, "longest edge allowed (µm; the thesis uses 0.3)");
    sub->add_option("--loop", loop_iterations,
                    "instead: N Loop subdivision steps (smooths, moves vertices)");
    sub->add_flag("--repair", sub_repair, "repair the input if it is broken");
    AddOutputOptions(sub, sub_out);

    // ---- noise
    auto* noi = app.add_subcommand("noise",
                                   "Displace a mesh along its normals by sparse convolution noise");
    std::string noi_path;
    double sq_um = 0.0136;
    double noi_scale_um = 1.0;
    std::uint64_t noi_seed = 1;
    bool printer = false;
    bool noi_repair = false;
    Output noi_out;
    noi->add_option("mesh", noi_path, "input mesh")->required();
    noi->add_option("--sq", sq_um, "amplitude S*q: RMS of the displacement (µm)");
    noi->add_option("--scale", noi_scale_um, "noise feature size (µm)");
    noi->add_flag("--printer", printer,
                  "the DLP printer ground-noise model of C4 instead of one scale");
    noi->add_option("--seed", noi_seed, "random seed");
    noi->add_flag("--repair", noi_repair, "repair the input if it is broken");
    AddOutputOptions(noi, noi_out);

    // ---- info
    auto* info =
        app.add_subcommand("info", "Size, area, roughness, heightfield or not, closed or not");
    std::string info_path;
    bool info_json = false, info_repair = false;
    info->add_option("mesh", info_path, "input mesh")->required();
    info->add_flag("--json", info_json, "machine-readable output");
    info->add_flag("--repair", info_repair, "repair the input if it is broken");

    // ---- preview
    auto* pre = app.add_subcommand("preview", "A shaded picture of a mesh");
    std::string pre_path, pre_out;
    mg::PreviewOptions popt;
    pre->add_option("mesh", pre_path, "input mesh")->required();
    pre->add_option("-o,--output", pre_out, "picture to write (.png)")->required();
    pre->add_option("--width", popt.width, "pixels");
    pre->add_option("--height", popt.height, "pixels");
    pre->add_option("--azimuth", popt.azimuth_deg, "camera azimuth (deg)");
    pre->add_option("--elevation", popt.elevation_deg, "camera elevation (deg)");
    pre->add_option("--z-scale", popt.z_scale, "vertical exaggeration");

    return ms::cli::Run(app, argc, argv, [&] {
        const auto start = std::chrono::steady_clock::now();
        if (gen->parsed()) {
            CheckOutputs(gen_out);
            const CLI::App* shape = gen->get_subcommands().front();
            const mg::PatchSize size = ParseSize(size_texts.at(shape));
            mg::Mesh mesh;
            if (g_flat->parsed()) {
                flat.size = size;
                flat.resolution_um = resolution_um;
                mesh = mg::GenerateFlat(flat);
            } else if (g_ridged->parsed()) {
                if (ridge_axis != "x" && ridge_axis != "y") {
                    throw ms::InvalidArgument(
                        fmt::format("--axis '{}': allowed x or y", ridge_axis));
                }
                ridged.ridge_axis = ridge_axis == "x" ? mg::RidgeAxis::kX : mg::RidgeAxis::kY;
                ridged.size = size;
                ridged.resolution_um = resolution_um;
                mesh = mg::GenerateRidged(ridged);
            } else if (g_sin->parsed()) {
                sinusoid.size = size;
                sinusoid.resolution_um = resolution_um;
                mesh = mg::GenerateSinusoid(sinusoid);
            } else if (g_hemi->parsed()) {
                hemi.size = size;
                hemi.resolution_um = resolution_um;
                mesh = mg::GenerateHemispheres(hemi);
            } else if (g_over->parsed()) {
                over.size = size;
                over.resolution_um = resolution_um;
                mesh = mg::GenerateOverhang(over);
            } else if (g_axicon->parsed()) {
                axicon.size = size;
                axicon.resolution_um = resolution_um;
                mesh = mg::GenerateAxicon(axicon);
            } else if (g_grating->parsed()) {
                grating.profile = mg::ParseGratingProfile(grating_profile);
                grating.size = size;
                grating.resolution_um = resolution_um;
                mesh = mg::GenerateGrating(grating);
            } else if (g_noise->parsed()) {
                noise_surface.size = size;
                noise_surface.field = mg::SingleScaleNoise(noise_scale_um);
                noise_surface.spacing_um = resolution_um;
                mesh = mg::GenerateNoiseSurface(noise_surface);
            }
            std::cerr << "microgeom: generated " << mesh.source << "\n";
            WriteOutputs(mesh, gen_out, Seconds(start));
        } else if (imp->parsed()) {
            CheckOutputs(imp_out);
            const mg::Heightmap map = mg::ReadHeightmap(imp_path, hread);
            mg::HeightmapMeshOptions mopt;
            mopt.periodic = imp_periodic;
            const mg::Mesh mesh = mg::HeightmapToMesh(map, mopt);
            WriteOutputs(mesh, imp_out, Seconds(start));
        } else if (sub->parsed()) {
            CheckOutputs(sub_out);
            if (loop_iterations < 0 || loop_iterations > 8) {
                throw ms::InvalidArgument(fmt::format("--loop {}: allowed 0..8", loop_iterations));
            }
            const mg::Mesh in = Read(sub_path, sub_repair);
            mg::LoopSubdivideReport loop;
            const mg::Mesh out = loop_iterations > 0 ? mg::LoopSubdivide(in, loop_iterations, &loop)
                                                     : mg::SubdivideToMaxEdge(in, max_edge_um);
            if (loop.periodicity_lost) {
                std::cerr << fmt::format(
                    "microgeom: warning: {} is a periodic tile, but Loop subdivision moves its "
                    "border vertices: {} is written as not tileable (use --max-edge instead of "
                    "--loop to refine a tile and keep it tileable)\n",
                    sub_path, sub_out.path);
            }
            WriteOutputs(out, sub_out, Seconds(start));
        } else if (noi->parsed()) {
            CheckOutputs(noi_out);
            const mg::NoiseField field =
                printer ? mg::PrinterGroundNoise() : mg::SingleScaleNoise(noi_scale_um);
            mg::CheckNoiseField(field);
            mg::Mesh mesh = Read(noi_path, noi_repair);
            mg::DisplaceAlongNormals(mesh, sq_um, field, noi_seed);
            WriteOutputs(mesh, noi_out, Seconds(start));
        } else if (info->parsed()) {
            RunInfo(info_path, info_repair, info_json);
        } else if (pre->parsed()) {
            ms::CheckOutputPath(pre_out);
            const mg::Mesh mesh = Read(pre_path, false);
            ms::image::WriteImage(pre_out, mg::RenderPreview(mesh, popt));
            std::cerr << fmt::format("microgeom: wrote {} ({:.2f} s)\n", pre_out, Seconds(start));
        }
    });
}
