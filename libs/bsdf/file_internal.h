// Between the BSDF file (file.cpp) and BSDF folders (folder.cpp): the table's
// JSON both layouts share, and each layout's readers for file.h's functions.
#pragma once

#include <cstddef>
#include <string>

#include "microscatter/bsdf/table.h"

namespace microscatter::bsdf::detail {

// The table's header as the file's "microscatter:table" JSON, and back (a
// table with no slices; DataError naming `path` and the field).
std::string TableJsonText(const BsdfTable& table);
BsdfTable TableFromJsonText(const std::string& path, const std::string& text);

// A BSDF folder: every slice (with or without bins), or one.
BsdfTable ReadFolderTable(const std::string& path, bool with_bins);
Slice ReadFolderSlice(const std::string& path, std::size_t incident_index,
                      std::size_t wavelength_index);

}  // namespace microscatter::bsdf::detail
