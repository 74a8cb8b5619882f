// Inverse problem of C2: lognormal volume-frequency modes (v, µ, σ) per
// particle type from a measured reduced-scattering spectrum µ′s(λ).
//
// The forward model is C2 Eq. 1 on a precomputed kernel per particle type
// (ReducedScatteringKernel), refined until its radius quadrature meets the
// tolerance at the solution. Parameters are fitted in log space, (ln v, ln µ,
// ln σ/µ), which keeps v, µ, σ > 0 and turns a minimum coefficient of
// variation into a bound. Residuals are (model − measured)/s with s the
// measurement's σ when given and the measured value otherwise (relative).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "microscatter/mie/distribution.h"
#include "microscatter/spectral/ior.h"

namespace microscatter {
struct TextTable;
}

namespace microscatter::mie {

// A measured spectrum: strictly increasing wavelengths, µ′s > 0, optional σ.
struct MeasuredSpectrum {
    std::string source;
    std::vector<double> wavelength_nm;
    std::vector<double> mus_prime_per_cm;
    std::vector<double> sigma_per_cm;  // empty when the input has no σ column

    std::size_t size() const { return wavelength_nm.size(); }
    // DataError naming source:line and field for: no rows, a wrong number of
    // columns (2 or 3), a non-numeric field, an unsorted or duplicate
    // wavelength, a non-positive wavelength or µ′s, a non-positive σ.
    // `per_mm`: the µ′s and σ columns are in mm⁻¹ (converted to cm⁻¹).
    static MeasuredSpectrum FromTable(const TextTable& table, bool per_mm = false);
    static MeasuredSpectrum ReadCsv(const std::string& path, bool per_mm = false);
};

enum class FitMethod { kCeres, kNelderMead };
enum class RobustLoss { kNone, kHuber, kCauchy, kSoftL1 };

struct FitOptions {
    FitMethod method = FitMethod::kCeres;
    // Starts: the given guess, then starts − 1 points spread around it
    // (seeded): v × e^U(−s_v, s_v), µ × e^U(−s_µ, s_µ), σ/µ × e^U(−s_cv, s_cv).
    int starts = 32;
    std::uint64_t seed = 1;
    double spread_log_v = 0.7;
    double spread_log_mean = 1.0;
    double spread_log_cv = 0.7;
    // Bounds: σ/µ in [min_cv, max_cv]; µ within a factor mean_range of the
    // guess; v in [1e-6, 0.74]. C2 §4 found the fit independent of the
    // initial guess with known volume fractions and σ/µ >= 0.3; narrower
    // modes than 0.1 let ripples of near-monodisperse spheres fit noise.
    double min_cv = 0.1;
    double max_cv = 2.0;
    double mean_range = 10.0;
    // Hold each v at its initial value (known volume fractions, C2 §4).
    bool fix_volume_fractions = false;
    RobustLoss loss = RobustLoss::kNone;
    double loss_scale = 1.0;  // in units of the weighted residual
    int max_iterations = 200;
    // Relative error allowed in the model from the radius quadrature (its
    // estimate: full grid against every other radius). 1e-3 is well below
    // the 1–5% noise of measured µ′s; Mie ripples of large spheres make
    // tighter tolerances cost many more radii.
    double quadrature_tolerance = 1e-3;
    // Starting kernel density (radii per e-fold of r), its refinement cap
    // and its range cap.
    double points_per_e_fold = 24.0;
    int max_kernel_points = 4097;
    double min_radius_um = 1e-3;
    double max_radius_um = 40.0;
};

struct FittedMode {
    std::string name;
    double v = 0.0, mean_um = 0.0, std_um = 0.0;
    // Standard errors from the covariance (NaN when it is not available).
    double v_se = 0.0, mean_se = 0.0, std_se = 0.0;
};

// One distinct local minimum reached from one or more starts.
struct FitMinimum {
    std::vector<FittedMode> modes;
    double cost = 0.0;  // ½ Σ ρ(r_i²)
    int starts = 0;     // how many starts ended here
    bool converged = false;
};

struct FitResult {
    std::vector<FittedMode> modes;  // the chosen (lowest-cost) minimum
    double cost = 0.0;
    double rms_relative = 0.0;  // RMS of (model − measured)/measured
    double reduced_chi2 = 0.0;  // 2·cost / (n − p)
    bool converged = false;     // the chosen start's solver reported convergence
    std::string solver_message;
    std::vector<FitMinimum> minima;  // sorted by cost; minima[0] is the chosen one
    // Covariance of (v, µ, σ) per mode, flattened p×p (p = 3·modes), from
    // Ceres' covariance of the log parameters (scaled by the reduced χ² when
    // the spectrum has no σ column); correlations likewise.
    bool covariance_available = false;
    std::vector<std::string> parameter_names;  // "casein.v", "casein.mean_um", ...
    std::vector<double> correlation;
    double condition_number = 0.0;  // of the weighted Jacobian in log parameters
    bool ill_conditioned = false;
    std::vector<std::string> warnings;
    // Model at the measured wavelengths: total and per mode.
    std::vector<double> fitted_per_cm;
    std::vector<std::vector<double>> mode_fitted_per_cm;
    double quadrature_error = 0.0;  // estimated relative error of the model
    std::vector<int> kernel_points;
    int iterations = 0;  // over all starts
    int evaluations = 0;
    double seconds = 0.0;
    double kernel_seconds = 0.0;
};

// Fits the spectrum. `guess` gives each mode's name, index and initial
// (v, µ, σ). InvalidArgument for fewer points than parameters, a wavelength
// outside an index model's domain, a bad guess or option (naming it).
FitResult FitSpectrum(const MeasuredSpectrum& spectrum, const std::vector<LognormalMode>& guess,
                      const spectral::IorModel& host, const FitOptions& options = {});

// Nelder–Mead simplex as C2 used it (MATLAB fminsearch defaults: 5% initial
// steps, reflection 1, expansion 2, contraction ½, shrink ½, TolX = TolFun =
// 1e-4, at most 200·n iterations). Minimises f from x0; infeasible points
// return +inf. Exposed for tests and the baseline.
struct NelderMeadResult {
    std::vector<double> x;
    double value = 0.0;
    int iterations = 0;
    int evaluations = 0;
    bool converged = false;
};
NelderMeadResult NelderMead(const std::function<double(const std::vector<double>&)>& f,
                            std::vector<double> x0, double tol_x = 1e-4, double tol_f = 1e-4,
                            int max_iterations = 0);

}  // namespace microscatter::mie
