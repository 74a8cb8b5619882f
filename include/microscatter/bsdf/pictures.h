// Pictures of BSDF slices: both hemispheres side by side (upper = reflection
// for light from above, left; lower, right), each the orthographic projection
// of C5 Eq 11 with +y up.
#pragma once

#include <cstddef>
#include <string_view>

#include "microscatter/bsdf/table.h"
#include "microscatter/image/image.h"

namespace microscatter::bsdf {

struct SlicePictureOptions {
    // kLinearRgb: linear sRGB through the spectral sampling (grey for an
    // achromatic table), scaled so `exposure`·f maps to 1 (0: the 99.5th
    // percentile of the nonzero bins, by largest component, maps to 1), then
    // sRGB-encoded.
    // kLog2: the thesis' false-colour scale (C5 Fig. 5), log2 f over
    // [log2_min, log2_max] = [-10, 10] through image::ColorMap::kSequential
    // (clamped), bins with f = 0 black; f of a spectral table is its
    // luminance-weighted mean over wavelengths (Y under D65, CIE 1931 2°).
    enum class Scale { kLinearRgb, kLog2 } scale = Scale::kLinearRgb;
    double exposure = 0.0;
    double log2_min = -10.0;
    double log2_max = 10.0;
    // Which term: direct + indirect (default), or one of them; for the
    // wave-optics modes also the coherent part (Slice::coherent) or all but
    // it (incoherent: total − coherent, clamped at 0).
    enum class Term { kTotal, kDirect, kIndirect, kCoherent, kIncoherent } term = Term::kTotal;
    bool apply_normalisation = true;
    // Draw the unit circle and a colour bar with its labels (kLog2).
    bool annotate = true;
    // Each bin drawn as a square of this many pixels; 0: the smallest that
    // makes a hemisphere at least 256 pixels wide and high.
    int pixels_per_bin = 0;
};

// Where RenderSlicePicture puts things (pixels, x right, y down). Bin (i, j)
// of the upper hemisphere covers columns upper_left + i·s .. + s - 1 and rows
// top + j·s .. + s - 1 (s = pixels_per_bin); the lower hemisphere likewise
// from lower_left. Inside a hemisphere, pixels whose centre lies outside the
// unit disk are black (or the circle's outline).
struct SlicePictureLayout {
    int width = 0;
    int height = 0;
    int pixels_per_bin = 1;
    int top = 0;
    int upper_left = 0;
    int lower_left = 0;
    // The colour bar (kLog2 with annotate; all 0 otherwise): log2_max at its
    // top row, log2_min at its bottom row.
    int bar_left = 0;
    int bar_top = 0;
    int bar_width = 0;
    int bar_height = 0;
};
// InvalidArgument for a negative pixels_per_bin or a picture over 16384 pixels.
SlicePictureLayout LayoutSlicePicture(const OutgoingGrid& grid,
                                      const SlicePictureOptions& options = {});

// 8-bit RGB picture of incident direction `incident_index` (all wavelengths).
// InvalidArgument for an index outside the table, a table that does not
// Validate, a negative exposure or an empty or non-finite log2 range.
image::ByteImage RenderSlicePicture(const BsdfTable& table, std::size_t incident_index,
                                    const SlicePictureOptions& options = {});

// The raw values of incident direction `incident_index`, for analysis
// elsewhere: one CSV row per bin of both hemispheres,
//   hemisphere,i,j,x,y,z,theta_o_deg,phi_o_deg,inside,
//   then per wavelength L: f_L,direct_L,indirect_L,stderr_L (1/sr)
// (x, y, z the bin centre's direction, inside 1 when it lies in the unit
// disk; values scaled by the slice's normalisation when apply_normalisation).
// A first comment line (#) describes the table. InvalidArgument as
// RenderSlicePicture.
std::string SliceCsv(const BsdfTable& table, std::size_t incident_index,
                     bool apply_normalisation = true);

// A term by name: "total", "direct", "indirect", "coherent", "incoherent";
// InvalidArgument listing them otherwise.
SlicePictureOptions::Term ParseSliceTerm(std::string_view name);
// One bin's raw value of a term; InvalidArgument for the coherent terms of a
// slice that has none (modes GS and GM).
double TermValue(const Slice& slice, std::size_t bin, SlicePictureOptions::Term term);

// One wavelength's slice as a 1-channel float image of W × 2H pixels, the
// upper hemisphere on top, in the bins' layout (OutgoingGrid): the term's raw
// f in 1/sr, for an EXR file.
image::FloatImage SliceValues(const BsdfTable& table, std::size_t incident_index,
                              std::size_t wavelength_index, SlicePictureOptions::Term term,
                              bool apply_normalisation = true);

}  // namespace microscatter::bsdf
