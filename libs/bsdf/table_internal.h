// The checks behind BsdfTable::Validate, shared with the file reader (which
// checks a summary without bins, and a single slice read on its own).
#pragma once

#include <string>

#include "microscatter/bsdf/table.h"

namespace microscatter::bsdf::detail {

// DataError naming `where` and the field unless the slice's bins (when
// with_bins; else the vectors must be empty), energy terms and counts are well
// formed for `grid`.
void ValidateSlice(const Slice& slice, const OutgoingGrid& grid, const std::string& where,
                   bool with_bins);

// BsdfTable::Validate, with or without the bins (a summary's are empty).
void ValidateTable(const BsdfTable& table, bool with_bins);

}  // namespace microscatter::bsdf::detail
