#include "export_command.h"

#include <fmt/format.h>

#include <iostream>

#include "microscatter/bsdf/file.h"
#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "microscatter/spectral/colour.h"

namespace ms = microscatter;
namespace bs = microscatter::bsdf;

namespace bsdfgen {

void AddExportOptions(CLI::App* cmd, ExportArgs& a) {
    cmd->add_option("file", a.input, "BSDF file (from bsdfgen run)")->required();
    cmd->add_option("--format", a.format,
                    "radiance-klems (WINDOW XML Klems matrices, Radiance's BSDF material), "
                    "radiance-ttree (WINDOW XML isotropic tensor tree), rgl "
                    "(the RGL tensor file of Mitsuba 3's and pbrt-v4's measured BSDF: spectral "
                    "front reflection) or merl (MERL binary: isotropic RGB front reflection)")
        ->required();
    cmd->add_option("--basis", a.basis,
                    "radiance-klems: full (145 patches), half (73), quarter (41)")
        ->capture_default_str();
    cmd->add_option("--illuminant", a.illuminant,
                    "radiance-klems: the spectrum's weighting to CIE XYZ: E (equal energy) or D65")
        ->capture_default_str();
    cmd->add_option(
           "--side", a.side,
           "radiance-klems: front (light from above, +z), back (from below) or both (every "
           "side the table has)")
        ->capture_default_str();
    cmd->add_option("--tree-resolution", a.tree_resolution,
                    "radiance-ttree: log2 of the leaf grid per dimension before reduction "
                    "(genBSDF's -t3 N)")
        ->capture_default_str();
    cmd->add_option("--tree-error", a.tree_error,
                    "radiance-ttree: merge 8 sibling leaves into their mean where each is within "
                    "this relative error of it")
        ->capture_default_str();
    cmd->add_option("--warp-resolution", a.warp_resolution,
                    "rgl: n x n nodes of each of the file's 2D grids (the error between nodes "
                    "falls as 1/n^2)")
        ->capture_default_str();
    cmd->add_option("--merl-tolerance", a.merl_tolerance,
                    "merl: refuse (writing nothing) if the file's hemispherical reflectance "
                    "differs from the table's by more than this at any incident angle "
                    "(luminance, fraction of the incident light)")
        ->capture_default_str();
    cmd->add_option("-o,--output", a.output,
                    "file to write (.xml for radiance-klems and radiance-ttree, .bsdf for rgl, "
                    ".binary for merl)")
        ->required();
}

namespace {

bs::ExportOptions MakeExportOptions(const std::string& basis, const std::string& illuminant,
                                    const std::string& side) {
    bs::ExportOptions options;
    options.klems.basis = bs::FindKlemsBasis(basis).key;
    options.klems.illuminant = ms::spectral::ParseIlluminant(illuminant);
    options.klems.sides = bs::ParseKlemsSides(side);
    return options;
}

}  // namespace

void RunExport(const ExportArgs& a) {
    ms::CheckOutputPath(a.output);
    const bs::ExportFormat format = bs::ParseExportFormat(a.format);
    bs::ExportOptions options = MakeExportOptions(a.basis, a.illuminant, a.side);
    if (!(a.merl_tolerance > 0.0)) {
        throw ms::InvalidArgument(
            fmt::format("--merl-tolerance {}: must be > 0", a.merl_tolerance));
    }
    options.merl_tolerance = a.merl_tolerance;
    options.rgl.warp_resolution = a.warp_resolution;
    options.ttree.log2_resolution = a.tree_resolution;
    options.ttree.tree_error = a.tree_error;
    options.ttree.illuminant = options.klems.illuminant;
    options.ttree.sides = options.klems.sides;
    options.ttree.Validate();
    options.rgl.Validate();
    // Refuse what the format cannot hold before reading the slices.
    bs::CheckExport(bs::ReadBsdfSummary(a.input), format, options);
    const bs::BsdfTable table = bs::ReadBsdfFile(a.input);
    const std::string written = bs::ExportTable(table, format, options, a.output);
    std::cerr << "bsdfgen: wrote " << written << "\n";
}

std::vector<PlannedExport> PlanExports(const std::vector<std::string>& specs,
                                       const std::vector<bs::IncidentDirection>& incident,
                                       const std::string& incident_basis,
                                       bs::ExportOptions* options) {
    *options = MakeExportOptions(incident_basis.empty() ? "full" : incident_basis, "E", "both");
    // What the checks look at: the incident directions (the wavelengths are
    // decided later, and any list passes).
    bs::BsdfTable summary;
    summary.incident = incident;
    summary.wavelengths_nm = {550.0};
    std::vector<PlannedExport> out;
    for (const std::string& spec : specs) {
        const std::size_t colon = spec.find(':');
        if (colon == std::string::npos || colon == 0 || colon + 1 == spec.size()) {
            throw ms::InvalidArgument(
                fmt::format("--export '{}': expected FORMAT:PATH, e.g. radiance-klems:out.xml ({})",
                            spec, bs::ExportFormatNames()));
        }
        PlannedExport e{bs::ParseExportFormat(spec.substr(0, colon)), spec.substr(colon + 1)};
        ms::CheckOutputPath(e.path);
        bs::CheckExport(summary, e.format, *options);
        out.push_back(e);
    }
    return out;
}

void WriteExports(const std::vector<PlannedExport>& exports, const bs::BsdfTable& table,
                  const bs::ExportOptions& options) {
    for (const PlannedExport& e : exports) {
        const std::string written = bs::ExportTable(table, e.format, options, e.path);
        std::cerr << "bsdfgen: wrote " << written << "\n";
    }
}

bool InfoOnExportedFile(const std::string& path) {
    const std::string kind = bs::DetectBsdfFileFormat(path);
    if (kind == "bsdf") return false;
    std::cout << bs::DescribeExportedFile(path);
    return true;
}

}  // namespace bsdfgen
