// Writing sliced layers: a PNG stack or an SL1 archive, and reading SL1
// archives back.
//
// SL1 (PrusaSlicer's SLA archive, also read by UVtools; see
// docs/tools/dlp-slice.md): a zip holding config.ini (sorted `key = value`),
// prusaslicer.ini (the display: size in mm, pixels, orientation, mirroring,
// layer height, printer_technology = SLA), the layers `<jobDir>%05d.png`
// (8-bit gray, from 00000) and the thumbnails thumbnail/thumbnail400x400.png
// and thumbnail/thumbnail800x480.png (a top view of the part).
//
// Layers are sliced, patterned, quantised and PNG-encoded in parallel and
// written in order. Outputs are atomic: an archive is written to a temporary
// file beside it and renamed; a PNG stack to a temporary folder beside the
// target, which replaces the target only when complete. A failure leaves what
// was there before.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "microscatter/dlp/cure.h"
#include "microscatter/dlp/pattern.h"
#include "microscatter/dlp/slice.h"

namespace microscatter::dlp {

enum class OutputFormat { kSl1, kPngStack };

// .sl1 (any case) is an archive; a path ending in '/' or naming an existing
// folder is a PNG stack; anything else is InvalidArgument.
OutputFormat OutputFormatFromPath(const std::string& path);

// IoError or InvalidArgument, before any work, unless `path` can be written
// in its format (the folder above exists and is writable).
void CheckOutput(const std::string& path);

struct SliceSummary {
    int layers = 0;
    int width = 0, height = 0;
    double pixel_pitch_um = 0, layer_um = 0;
    double mesh_volume_um3 = 0;        // of the placed mesh
    double sliced_volume_um3 = 0;      // Σ coverage × voxel volume (after any pattern)
    double printed_volume_um3 = 0;     // Σ cured fraction of the written gray values × voxel
    std::uint64_t lit_pixels = 0;      // gray > 0, all layers
    std::uint64_t partial_pixels = 0;  // 0 < gray < 255
    std::vector<std::uint64_t> histogram = std::vector<std::uint64_t>(256, 0);
    double slice_seconds = 0;  // wall time of slicing, quantising, encoding and writing
    std::string output;
};

struct WriteOptions {
    GrayOptions gray;
    Pattern pattern;
    std::string material = "resin";
    // Called from the writing thread after each layer: (layers done, total).
    std::function<void(int, int)> progress;
};

// Slices every layer of `slicer` and writes them to `path`.
SliceSummary WriteSlices(const Slicer& slicer, const std::string& path, const WriteOptions& options,
                         double mesh_volume_um3);

// An SL1 archive read back.
struct Sl1Archive {
    std::map<std::string, std::string> config;       // config.ini
    std::map<std::string, std::string> prusaslicer;  // prusaslicer.ini
    std::vector<std::string> layer_names;            // in order
    std::vector<std::string> thumbnails;
    int width = 0, height = 0;  // of the layers (all the same, checked)
    // Layer images, when asked for: width × height gray bytes each.
    std::vector<std::vector<std::uint8_t>> layers;
    // Σ gray/255 × voxel volume (the projected intensity, not the cure),
    // from prusaslicer.ini's display size and layer height.
    double intensity_volume_um3 = 0;
};

// DataError naming the archive and entry for anything malformed: a missing
// config.ini or prusaslicer.ini, numFast + numSlow unequal to the layers, a
// missing or misnumbered layer, layers of a size other than display_pixels.
Sl1Archive ReadSl1(const std::string& path, bool keep_layers = false);

}  // namespace microscatter::dlp
