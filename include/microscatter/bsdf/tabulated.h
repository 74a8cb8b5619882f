// A tabulated BSDF as a renderer uses it: evaluation, importance sampling and
// its density, from a BsdfTable (pbrt-v4's Sample/PDF pair; directions point
// away from the surface in the microgeometry frame, z the macro normal).
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "microscatter/bsdf/table.h"

namespace microscatter::bsdf {

class TabulatedBsdf {
  public:
    // apply_normalisation: scale slices by their normalisation_factor (the
    // table's Normalisation); false reads the raw values. InvalidArgument if
    // the table does not Validate.
    explicit TabulatedBsdf(BsdfTable table, bool apply_normalisation = true);

    // f_s(wi, wo, λ) in 1/sr: bilinear over the outgoing bins of the slices
    // around wi (interpolated between incident directions as described in
    // docs/formats/bsdf.md) and linear in wavelength (clamped at the ends;
    // ignored for an achromatic table). wi, wo unit vectors.
    double Eval(const Direction& wi, const Direction& wo, double wavelength_nm) const;

    struct SampleResult {
        Direction wo;
        double pdf = 0.0;     // per unit solid angle
        double weight = 0.0;  // Eval(wi, wo)·|cos θo| / pdf
    };
    // Draws wo with density proportional to f·|cos θo| of the slice nearest
    // wi and λ (the same bilinear reconstruction as Eval): a bin with
    // probability ∝ its energy, then a tent-distributed offset around its
    // centre, rejected (and redrawn from u, at most 64 times) outside the unit
    // disk. u in [0, 1)³. Empty when that slice holds no energy, or when every
    // draw fell outside the disk (probability (1 - P_accept)^64, see
    // docs/formats/bsdf.md).
    std::optional<SampleResult> Sample(const Direction& wi, double wavelength_nm,
                                       const std::array<double, 3>& u) const;
    // Density of Sample per unit solid angle (integrates to 1 over the sphere).
    double Pdf(const Direction& wi, const Direction& wo, double wavelength_nm) const;

    const BsdfTable& table() const { return table_; }

    // How the incident directions of one side (light from above or from
    // below) are interpolated (docs/formats/bsdf.md, "Reading a table").
    enum class IncidentLayout {
        kNone,       // no slice for this side: Eval 0, Sample empty
        kSinglePhi,  // all at one azimuth: linear in θ, wo rotated (isotropy)
        kGrid,       // a full θ × φ grid: bilinear, φ periodic
        kScattered,  // anything else: the nearest incident direction
    };
    IncidentLayout layout(bool from_below) const { return sides_[from_below ? 1 : 0].layout; }

  private:
    struct Side {
        IncidentLayout layout = IncidentLayout::kNone;
        std::vector<std::size_t> members;  // incident indices on this side
        std::vector<double> theta_deg;     // kSinglePhi, kGrid: distinct, increasing
        std::vector<double> phi_deg;       // kGrid: distinct, increasing, in [0, 360)
        double phi0_deg = 0.0;             // kSinglePhi: the shared azimuth
        // kSinglePhi: incident index per theta; kGrid: per (theta, phi), theta-major.
        std::vector<std::size_t> index;
    };
    struct Weighted {
        std::size_t index = 0;
        double weight = 0.0;
    };
    struct IncidentWeights {
        std::array<Weighted, 4> terms;
        int count = 0;
        double rotate_rad = 0.0;  // rotation about z taking wo to the table's frame
    };
    IncidentWeights InterpolateIncident(const Direction& wi) const;
    IncidentWeights NearestIncident(const Direction& wi) const;
    // Bilinear interpolation of slice values (raw) or sampling energies at wo.
    double InterpolateSlice(std::size_t slice, const Direction& wo, bool energies) const;
    double BinEnergy(std::size_t slice, std::size_t bin) const;
    std::size_t NearestSlice(const Direction& wi, double wavelength_nm, double* rotate_rad) const;

    BsdfTable table_;
    bool apply_normalisation_;
    std::array<Side, 2> sides_;
    // Per pixel of a hemisphere: the fraction of its bilinear basis function
    // (the tent over the 2 × 2 bins around its centre) inside the unit disk.
    std::vector<double> tent_in_disk_;
    // Per slice: cumulative bin energies for Sample, built in the constructor.
    std::vector<std::vector<double>> bin_cdf_;  // per slice, 2·W·H + 1 entries
    // Per slice: the probability that a tent sample lands inside the disk.
    std::vector<double> acceptance_;
};

}  // namespace microscatter::bsdf
