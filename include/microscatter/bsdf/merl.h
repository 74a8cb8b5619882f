// The MERL BRDF binary (Matusik et al. 2003; docs/formats/merl.md): an
// isotropic RGB reflection table over half and difference angles, as the
// MERL database's readers, Mitsuba's and pbrt's MERL loaders and most BRDF
// tools read it. The writer resamples a TabulatedBsdf; the reader repeats the
// published lookup (BRDFRead.cpp) so that tests and `bsdfgen info` evaluate
// the file as its users do.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "microscatter/bsdf/tabulated.h"

namespace microscatter::bsdf {

class MerlBrdf {
  public:
    // The fixed resolution: θh (square-root spaced), θd and φd (over π, by
    // reciprocity) bins.
    static constexpr int kThetaH = 90, kThetaD = 90, kPhiD = 180;
    static constexpr std::size_t kCount = std::size_t(kThetaH) * kThetaD * kPhiD;
    // The scales the readers multiply the stored R, G, B by.
    static constexpr std::array<double, 3> kScale = {1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0};

    // Resamples the front reflection (light from above, upper hemisphere) of
    // `bsdf` at each bin's centre: linear sRGB (D65 white = 1) of the spectrum
    // TabulatedBsdf::Eval gives; bins with a direction below the horizon hold
    // −1 (the format's "invalid"). InvalidArgument (CheckMerlExportable) first.
    static MerlBrdf FromTable(const TabulatedBsdf& bsdf);

    // IoError / DataError naming the file: the three dimensions must be 90,
    // 90, 180 and the size exactly 12 + 3·8·kCount bytes.
    static MerlBrdf Read(const std::string& path);
    // Atomically.
    void Write(const std::string& path) const;

    // The published lookup: the bin of (θh, θd, φd) of the pair, the stored
    // values times kScale. wi, wo unit vectors with z > 0 (else 0).
    std::array<double, 3> Eval(const Direction& wi, const Direction& wo) const;
    // The bin BRDFRead.cpp's lookup reads for a pair (index into each plane).
    static std::size_t Index(const Direction& wi, const Direction& wo);

    // What a loader sees: the count of valid bins, and the hemispherical
    // reflectance (R, G, B) for a few incident angles, integrated through Eval.
    std::string Describe() const;
    // ∫ Eval·cosθo dωo over the hemisphere for light at θi (φi = 0), by a
    // midpoint rule over the half vector in the format's √θh spacing
    // (`steps` × 4·`steps` cells), which resolves the specular peak.
    std::array<double, 3> Hemispherical(double theta_i_deg, int steps = 90) const;

    // Per incident direction of the table from above: the slice's reflected
    // energy and the file's hemispherical reflectance through the lookup,
    // both as luminance (fractions of the incident flux). What the
    // resampling lost or moved: the format folds φd onto [0, π), assuming
    // reciprocity, and a table's specular peak one bin wide is resampled by
    // bins far finer near θh = 0 than the table resolves.
    struct EnergyCheck {
        double theta_deg;
        double table;
        double file;
    };
    // `steps`: Hemispherical's quadrature resolution.
    std::vector<EnergyCheck> CompareEnergy(const TabulatedBsdf& bsdf, int steps = 180) const;

    // Stored values, plane by plane (R, G, B), kCount each.
    const std::vector<double>& values() const { return values_; }

  private:
    std::vector<double> values_;
};

// InvalidArgument, before work, unless the table holds light from above and
// is isotropic by construction (every incident direction from above at one
// azimuth, which TabulatedBsdf rotates): MERL holds isotropic reflection only;
// the message says what to run instead.
void CheckMerlExportable(const BsdfTable& table);

}  // namespace microscatter::bsdf
