// Slices of an analytic BRDF in exactly the outgoing layout of bsdfgen
// (bsdf::OutgoingGrid, thesis C5 Eq 11), so analytic and simulated results
// compare bin by bin, and the metrics that compare two slices.
//
// Layout (the upper hemisphere of bsdf::OutgoingGrid): W × H bins over the
// direction cosines [-1, 1]²; bin (column i, row j) covers
// x ∈ [-1 + 2i/W, -1 + 2(i+1)/W], y ∈ [1 - 2(j+1)/H, 1 - 2j/H] (row 0 at
// y = +1), bin index j·W + i, projected solid angle 4/(WH) each. A bin's value
// is what bsdfgen estimates there: the reflected flux into the bin divided by
// its projected solid angle, i.e. (WH/4)·∫_{bin ∩ disk} f dx dy (dx dy being the
// projected solid angle cos θo dωo), so a bin that straddles the horizon
// counts only its part inside the unit disk. Directions are in the world
// frame (z = n); the sample is rotated by phi_s (model.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "microscatter/brdf/brdf.h"

namespace microscatter::brdf {

struct SliceGrid {
    int width = 128;
    int height = 128;

    std::size_t bin_count() const {
        return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    }
    double projected_solid_angle() const { return 4.0 / (double(width) * double(height)); }
    // Direction cosines (x, y) of the centre of bin (i, j).
    double CentreX(int i) const { return -1.0 + (2.0 * i + 1.0) / width; }
    double CentreY(int j) const { return 1.0 - (2.0 * j + 1.0) / height; }
    // The unit upper-hemisphere direction of bin's centre; a centre outside the
    // unit disk is pulled onto the horizon (as bsdf::OutgoingGrid::Centre).
    Vec3 Centre(std::size_t bin) const;
    bool CentreInside(std::size_t bin) const;
    // InvalidArgument unless 1 <= width, height <= 8192.
    void Validate() const;
};

struct SliceSpec {
    double theta_i_deg = 30.0;  // [0, 90)
    double phi_i_deg = 0.0;     // finite
    double phi_s_deg = 0.0;     // rotation of the sample about n (model.h)
    double wavelength_nm = 550.0;
    // Each bin is the mean of f over supersample² stratified points (sub-cell
    // centres), those outside the unit disk counting 0. A lobe narrower than a
    // bin needs supersample ≳ 4·(bin width)/(lobe width). In [1, 256].
    int supersample = 4;
};

// InvalidArgument naming the field for anything outside the ranges above.
void ValidateSliceSpec(const SliceSpec& spec);

// f in 1/sr per bin (grid.bin_count() values, bin order as above).
std::vector<double> EvaluateSlice(const Brdf& brdf, const SliceSpec& spec, const SliceGrid& grid);

// The same bins by Monte Carlo, as bsdfgen estimates them: `samples` draws of
// brdf.Sample (a fixed-seed 64-bit Mersenne twister), each adding its weight
// f·cos θo/pdf to the bin it lands in, and bin = (WH/4)·Σ weight / N, with the
// per-bin standard error in *standard_error when not null. Unlike the
// supersampled quadrature it resolves lobes far narrower than a bin (a
// near-mirror model against sharp mesh facets) at no extra cost. samples in
// [1, 1e10]; InvalidArgument otherwise. spec.supersample is not used.
std::vector<double> SampleSlice(const Brdf& brdf, const SliceSpec& spec, const SliceGrid& grid,
                                std::uint64_t samples, std::uint64_t seed,
                                std::vector<double>* standard_error = nullptr);

// A slice as read from a file: values of the upper hemisphere per bin and,
// where the file has them, per-bin standard errors (empty otherwise).
struct SliceData {
    SliceGrid grid;
    std::vector<double> values;
    std::vector<double> standard_error;
    std::string source;  // file name or description, for messages
};

// Error metrics of slice A against the reference B (bins of the unit disk's
// grid; the same grid required):
//   relative_l1  = Σ|a − b| / Σ|b|
//   rms          = √(mean over bins with centre inside the disk of (a − b)²), 1/sr
//   relative_rms = rms / √(mean of b²) over the same bins
//   energy_a, _b = Σ f · 4/(WH): the directional albedo ∫ f cos θo dωo
//   energy_difference = energy_a − energy_b; relative_energy_difference = that / energy_b
//   peak_shift_deg = angle between the centres of the largest bins of A and B
//   noise_l1 = √(2/π) Σ σ_b / Σ|b|: the relative L1 that B's Monte Carlo noise
//              alone gives (E|N(0, σ)| = σ √(2/π)); 0 without standard errors.
struct SliceComparison {
    double relative_l1 = 0.0;
    double rms = 0.0;
    double relative_rms = 0.0;
    double energy_a = 0.0;
    double energy_b = 0.0;
    double energy_difference = 0.0;
    double relative_energy_difference = 0.0;
    double peak_a = 0.0, peak_b = 0.0;  // largest bin values
    Vec3 peak_direction_a, peak_direction_b;
    double peak_shift_deg = 0.0;
    double noise_l1 = 0.0;
};

// DataError naming both sources when the grids or sizes differ or a value is
// not finite.
SliceComparison CompareSlices(const SliceData& a, const SliceData& b);

// The CSV of a slice: a comment line "# microscatter brdf slice, grid WxH,
// <description>", a header line, then one row per bin in bin order:
//   bin,i,j,x,y,z,theta_o_deg,phi_o_deg,inside,f_per_sr
// (x, y, z the bin centre's direction, inside 1 when the centre lies in the
// unit disk).
std::string SliceToCsv(const std::vector<double>& values, const SliceGrid& grid,
                       const std::string& description);
// The inverse of SliceToCsv; DataError naming `source` and the line for
// anything malformed (no grid line, missing rows, non-numbers).
SliceData ParseSliceCsv(const std::string& text, const std::string& source);

}  // namespace microscatter::brdf
