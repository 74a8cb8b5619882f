// Internals of fit.cpp shared with its tests: the weighted residuals of a fit
// and the Ceres cost function over them (Ceres stays out of public headers).
#pragma once

#include <vector>

#include "microscatter/mie/distribution.h"
#include "microscatter/mie/fit.h"

namespace ceres {
class CostFunction;
}

namespace microscatter::mie::internal {

// Above this condition number of the weighted Jacobian in log parameters a
// fit is reported ill-conditioned: a relative perturbation of the data of
// 1e-3 (a good µ′s measurement) can then move some parameter combination by
// order one.
inline constexpr double kIllConditionedThreshold = 1e3;

// r_i = (Σ_modes µ′s_k(λ_i) − measured_i) / s_i with s_i the measurement's σ
// or, without one, the measured value; one parameter block (ln v, ln µ,
// ln σ/µ) per mode; Jacobian blocks n×3 row-major.
class SpectrumModel {
  public:
    SpectrumModel(const MeasuredSpectrum& spectrum,
                  std::vector<const ReducedScatteringKernel*> kernels);
    std::size_t points() const { return measured_.size(); }
    std::size_t modes() const { return kernels_.size(); }
    void Evaluate(const double* const* log_params, double* residuals, double** jacobians,
                  std::vector<double>* per_mode = nullptr) const;

  private:
    std::vector<const ReducedScatteringKernel*> kernels_;
    std::vector<double> measured_;
    std::vector<double> scale_;
};

// A new ceres::CostFunction over `model` (which must outlive it).
ceres::CostFunction* NewSpectrumCost(const SpectrumModel* model);

}  // namespace microscatter::mie::internal
