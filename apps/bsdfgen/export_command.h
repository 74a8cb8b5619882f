// bsdfgen export, run --export and info on exported files: the CLI side of
// include/microscatter/bsdf/export.h.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "microscatter/bsdf/export.h"

namespace bsdfgen {

struct ExportArgs {
    std::string input, output, format, basis = "full", illuminant = "E", side = "both";
    double merl_tolerance = 0.02;
    int warp_resolution = 32;
    int tree_resolution = 6;
    double tree_error = 0.01;
};
// Adds the `export` subcommand's options.
void AddExportOptions(CLI::App* cmd, ExportArgs& args);
// Runs it: reads the summary, checks before reading the slices, writes.
void RunExport(const ExportArgs& args);

// `run --export FORMAT:PATH` (repeatable): parsed and checked against the
// run's incident directions before any work; the basis follows the run's
// --incident-basis.
struct PlannedExport {
    microscatter::bsdf::ExportFormat format;
    std::string path;
};
std::vector<PlannedExport> PlanExports(
    const std::vector<std::string>& specs,
    const std::vector<microscatter::bsdf::IncidentDirection>& incident,
    const std::string& incident_basis, microscatter::bsdf::ExportOptions* options);
void WriteExports(const std::vector<PlannedExport>& exports,
                  const microscatter::bsdf::BsdfTable& table,
                  const microscatter::bsdf::ExportOptions& options);

// `info` on a file that is not a microscatter table: true (and printed) when
// it is an exported format.
bool InfoOnExportedFile(const std::string& path);

}  // namespace bsdfgen
