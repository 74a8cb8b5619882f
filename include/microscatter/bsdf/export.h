// Exporting a BSDF table to the formats renderers load
// (docs/formats/radiance-klems.md, rgl.md, merl.md): one entry point for the tools,
// which checks before any work that the format can hold what is asked, and
// a reader that tells which format a file is in and what its loader sees.
#pragma once

#include <string>
#include <string_view>

#include "microscatter/bsdf/klems.h"
#include "microscatter/bsdf/rgl.h"
#include "microscatter/bsdf/table.h"
#include "microscatter/bsdf/ttree.h"

namespace microscatter::bsdf {

enum class ExportFormat { kRadianceKlems, kRadianceTtree, kRgl, kMerl };
// "radiance-klems", "radiance-ttree", "rgl", "merl"; InvalidArgument listing them otherwise.
ExportFormat ParseExportFormat(std::string_view name);
std::string_view ExportFormatName(ExportFormat format);
// The allowed names, for help texts: "radiance-klems|radiance-ttree|rgl|merl".
std::string ExportFormatNames();

struct ExportOptions {
    KlemsExportOptions klems;
    TensorTreeOptions ttree;
    RglOptions rgl;
    // MERL: the largest difference allowed, at any of the table's incident
    // directions, between the file's hemispherical reflectance (through the
    // published lookup) and the table's, as luminance in fractions of the
    // incident light; a larger one refuses the export (nothing is written).
    double merl_tolerance = 0.02;
};

// InvalidArgument naming what the format cannot hold and what to run
// instead, on a summary (ReadBsdfSummary) before the slices are read.
void CheckExport(const BsdfTable& summary, ExportFormat format, const ExportOptions& options);

// Writes `path` atomically (nothing is left under it on failure). Returns a
// one-line account of what was written.
std::string ExportTable(const BsdfTable& table, ExportFormat format, const ExportOptions& options,
                        const std::string& path);

// The kind of file at `path` by its first bytes: "bsdf" (microscatter's
// OpenEXR table), "radiance-klems" (WINDOW XML Klems matrices),
// "radiance-ttree" (WINDOW XML tensor trees), "rgl" (the RGL tensor file
// Mitsuba 3 and pbrt-v4 read), "merl", or "" if none.
std::string DetectBsdfFileFormat(const std::string& path);

// What the format's loader sees (DescribeKlems, RglFile::Summary,
// MerlBrdf::Describe);
// DataError naming the file and what is wrong for a damaged or foreign file.
std::string DescribeExportedFile(const std::string& path);

}  // namespace microscatter::bsdf
