// A tabulated BSDF as a renderer uses it: evaluation, importance sampling and
// its density, from a BsdfTable (pbrt-v4's Sample/PDF pair; directions point
// away from the surface in the microgeometry frame, z the macro normal).
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "microscatter/bsdf/table.h"

namespace microscatter::bsdf {

class TabulatedBsdf {
  public:
    // apply_normalisation: scale slices by their normalisation_factor (the
    // table's Normalisation); false reads the raw values. InvalidArgument if
    // the table does not Validate.
    explicit TabulatedBsdf(BsdfTable table, bool apply_normalisation = true);

    // A BSDF file or folder (file.h, folder.h). A folder opens lazily: its
    // slices are read when first used and kept in a cache of at most
    // cache_bytes (least recently used dropped first; safe from many
    // threads), so a renderer can use a table of tens of GB in a few hundred
    // MB. A file is read whole (files hold at most ~1 GiB of bins, see
    // ResolveLayout). IoError / DataError as the readers.
    static constexpr std::size_t kDefaultCacheBytes = std::size_t(256) << 20;
    static TabulatedBsdf Open(const std::string& path, std::size_t cache_bytes = kDefaultCacheBytes,
                              bool apply_normalisation = true);
    // Slices read from disk so far (a lazily opened folder; 0 otherwise).
    std::size_t slices_loaded() const;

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

    // The table: its slices' terms (energy, normalisation, counts), not
    // their bins, which the evaluator holds in its own form.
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
    // A slice with its sampling tables: cumulative bin energies (2·W·H + 1
    // entries) and the probability that a tent sample lands inside the disk.
    struct SliceData {
        Slice slice;
        std::vector<double> cdf;
        double acceptance = 0.0;
    };
    class SliceCache;
    TabulatedBsdf(BsdfTable summary, bool apply_normalisation, std::shared_ptr<SliceCache> cache);
    void Prepare();
    std::shared_ptr<const SliceData> MakeSliceData(Slice slice) const;
    std::shared_ptr<const SliceData> Data(std::size_t slice) const;
    IncidentWeights InterpolateIncident(const Direction& wi) const;
    IncidentWeights NearestIncident(const Direction& wi) const;
    // Bilinear interpolation of slice values (raw) or sampling energies at wo.
    double InterpolateSlice(const SliceData& data, const Direction& wo, bool energies) const;
    double BinEnergy(const SliceData& data, std::size_t bin) const;
    std::size_t NearestSlice(const Direction& wi, double wavelength_nm, double* rotate_rad) const;

    BsdfTable table_;
    bool apply_normalisation_;
    std::array<Side, 2> sides_;
    // Per pixel of a hemisphere: the fraction of its bilinear basis function
    // (the tent over the 2 × 2 bins around its centre) inside the unit disk.
    std::vector<double> tent_in_disk_;
    // Every slice (built from a table), or none and the cache (opened lazily).
    std::vector<std::shared_ptr<const SliceData>> slices_;
    std::shared_ptr<SliceCache> cache_;
};

}  // namespace microscatter::bsdf
