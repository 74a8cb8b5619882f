// The BSDF file (docs/formats/bsdf.md): one self-describing multi-part
// OpenEXR file, one part per slice (incident direction × wavelength) holding
// both hemispheres' direct, indirect and standard-error channels, and the
// table's metadata as JSON in the header. Any OpenEXR viewer opens it; one
// slice can be read without reading the others.
#pragma once

#include <cstddef>
#include <string>

#include "microscatter/bsdf/table.h"

namespace microscatter::bsdf {

// Writes atomically (temporary file beside the target, then rename): an
// interrupted write never leaves a partial file under `path`. IoError naming
// the path on failure; InvalidArgument if the table does not Validate.
void WriteBsdfFile(const std::string& path, const BsdfTable& table);

// The whole table. IoError if the file cannot be read, DataError naming the
// file and what is wrong if it is not a microscatter BSDF file of a supported
// version.
BsdfTable ReadBsdfFile(const std::string& path);

// The table's metadata, grid, wavelengths, incident directions and every
// slice's energy terms and counts, without the bins (slices' vectors empty).
BsdfTable ReadBsdfSummary(const std::string& path);

// One slice, reading only its part.
Slice ReadBsdfSlice(const std::string& path, std::size_t incident_index,
                    std::size_t wavelength_index);

}  // namespace microscatter::bsdf
