// Particle size distributions and the bulk optical properties of a medium of
// independently scattering spheres (C2 Eqs. 1–4; Frisvad et al. 2007).
//
// Units: radii in µm, wavelengths in nm (vacuum), coefficients per cm (as C2
// reports them), number densities per µm³.
#pragma once

#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "microscatter/spectral/ior.h"

namespace microscatter::mie {

// One lognormal mode of one particle type, by volume frequency (C2 Eq. 3):
// (4π/3) r³ N(r) = v / (r β √(2π)) exp(−½((ln r − α)/β)²), so that v is the
// volume fraction (Eq. 2), with α, β from the volume-weighted mean µ and
// standard deviation σ of the radius (Eq. 4).
struct LognormalMode {
    std::string name;                                 // "casein", "fat", ...
    std::shared_ptr<const spectral::IorModel> index;  // the particles' n + ik
    double volume_fraction = 0.0;                     // v, in [0, 1)
    double mean_um = 0.0;                             // µ > 0
    double std_um = 0.0;                              // σ > 0
};

// α and β of C2 Eq. 4 (natural log of µm): β² = ln(1 + σ²/µ²),
// α = ln µ − β²/2.
struct LognormalShape {
    double alpha = 0.0;
    double beta = 0.0;
};
LognormalShape ShapeFromMeanStd(double mean_um, double std_um);

// InvalidArgument naming the mode and the field unless 0 <= v < 1, µ > 0,
// σ > 0 (finite) and the index is set.
void ValidateMode(const LognormalMode& mode);

// (4π/3) r³ N(r): volume fraction per µm of radius.
double VolumeFrequency(const LognormalMode& mode, double radius_um);
// N(r): number of particles per µm³ per µm of radius.
double NumberDensity(const LognormalMode& mode, double radius_um);
// ∫ N(r) dr, particles per µm³.
double TotalNumberDensity(const LognormalMode& mode);

// A mode given by its number distribution: total number density (per µm³) and
// the mean and standard deviation of the radius over particles (Eq. 4 applied
// to N(r) instead of r³N(r)). The volume-frequency form of a number lognormal
// is lognormal with the same β and α_v = α_n + 3β².
LognormalMode ModeFromNumberDistribution(std::string name,
                                         std::shared_ptr<const spectral::IorModel> index,
                                         double number_per_um3, double number_mean_um,
                                         double number_std_um);
// The mean and standard deviation of the radius over particles.
struct NumberMoments {
    double mean_um = 0.0;
    double std_um = 0.0;
};
NumberMoments NumberMeanStd(const LognormalMode& mode);

struct BulkOptions {
    // Relative error allowed in each coefficient at each wavelength: the
    // radius quadrature (trapezoid in ln r over α ± 8β) doubles its points
    // until two successive levels agree this well.
    double relative_tolerance = 1e-5;
    int min_points = 33;
    int max_points = 8193;
    // Radii are limited to [min_radius_um, max_radius_um]; the volume outside
    // is reported in truncated_volume_fraction.
    double min_radius_um = 1e-4;
    double max_radius_um = 200.0;
};

struct BulkProperties {
    double wavelength_nm = 0.0;
    double mus_per_cm = 0.0;        // scattering coefficient ∫ Cs N dr
    double mua_per_cm = 0.0;        // particles' ∫ Ca N dr + (1 − Σv) host absorption
    double g = 0.0;                 // ∫ g Cs N dr / µs
    double mus_prime_per_cm = 0.0;  // (1 − g) µs (C2 Eq. 1)
    std::vector<double> mode_mus_prime_per_cm;  // each mode's part of µ′s
    double quadrature_error = 0.0;              // estimated relative error of µ′s
};

struct BulkResult {
    std::vector<BulkProperties> spectrum;
    std::vector<int> radius_points;          // per mode, the level that converged
    bool converged = true;                   // every mode reached the tolerance
    double truncated_volume_fraction = 0.0;  // largest, over modes, relative to v
};

// Bulk properties at each wavelength for a host (n + ik; its k adds host
// absorption 4πk/λ) and independent modes. InvalidArgument naming the model
// when a wavelength is outside an index model's domain.
BulkResult ComputeBulkProperties(const std::vector<LognormalMode>& modes,
                                 const spectral::IorModel& host,
                                 const std::vector<double>& wavelengths_nm,
                                 const BulkOptions& options = {});

// The precomputed kernel of a fit: K(λ_i, r_j) = (1 − g) Cs for one particle
// type on a fixed log-uniform radius grid, with the trapezoid weights folded
// in, so that a mode's µ′s spectrum is one matrix–vector product (C2 Eq. 1 in
// ln r: µ′s(λ) = v Σ_j M_ij φ((ln r_j − α)/β)/β).
class ReducedScatteringKernel {
  public:
    // points >= 3 log-uniform radii in [min_radius_um, max_radius_um].
    ReducedScatteringKernel(const spectral::IorModel& particle, const spectral::IorModel& host,
                            std::vector<double> wavelengths_nm, double min_radius_um,
                            double max_radius_um, int points);

    std::size_t wavelengths() const { return wavelengths_nm_.size(); }
    int points() const { return static_cast<int>(radii_um_.size()); }
    const std::vector<double>& radii_um() const { return radii_um_; }
    const std::vector<double>& wavelengths_nm() const { return wavelengths_nm_; }
    double min_radius_um() const { return radii_um_.front(); }
    double max_radius_um() const { return radii_um_.back(); }
    // K(λ_i, r_j) = (1 − g) Cs in µm².
    double K(std::size_t i, std::size_t j) const { return k_um2_[i * radii_um_.size() + j]; }

    // µ′s(λ_i) in cm⁻¹ of a mode (v, µ, σ) into out[i]; with derivatives
    // d_out (3 per wavelength, row-major) with respect to (ln v, ln µ,
    // ln(σ/µ)) when d_out is not null. `stride` 2 uses every other radius
    // (the coarser level, for error estimates).
    void MusPrime(double v, double mean_um, double std_um, double* out, double* d_out = nullptr,
                  int stride = 1) const;
    // max_i |full − coarse| / |full|: the quadrature's error estimate.
    double QuadratureError(double v, double mean_um, double std_um) const;
    // Fraction of the mode's volume outside the grid.
    double TruncatedVolume(double mean_um, double std_um) const;
    // The same kernel with twice the density (2n − 1 points; the old radii
    // are reused, only the new midpoints are computed).
    ReducedScatteringKernel Refined(const spectral::IorModel& particle,
                                    const spectral::IorModel& host) const;

  private:
    ReducedScatteringKernel() = default;
    void ComputeColumns(const spectral::IorModel& particle, const spectral::IorModel& host,
                        const std::vector<std::size_t>& columns);
    void FoldWeights();
    std::vector<double> wavelengths_nm_;
    std::vector<double> radii_um_;
    double log_step_ = 0.0;
    std::vector<double> k_um2_;  // wavelengths × points
    // K · number-density factor · trapezoid weight · 1e4, radius-major
    // (j · wavelengths + i) so that a mode's sum runs along memory.
    std::vector<double> m_;
    std::vector<double> coarse_;  // the same with the stride-2 weights
};

}  // namespace microscatter::mie
