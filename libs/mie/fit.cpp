#include "microscatter/mie/fit.h"

#include <ceres/ceres.h>
#include <ceres/covariance.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <random>

#include "fit_internal.h"
#include "microscatter/core/error.h"
#include "microscatter/core/text_table.h"

namespace microscatter::mie {

// ---------------------------------------------------------------------------
// MeasuredSpectrum

MeasuredSpectrum MeasuredSpectrum::FromTable(const TextTable& table, bool per_mm) {
    MeasuredSpectrum s;
    s.source = table.source;
    if (table.rows.empty()) {
        throw DataError(fmt::format(
            "{}: no data rows (expected 'wavelength_nm,mus_prime_per_cm[,sigma]')", table.source));
    }
    const std::size_t columns = table.Columns();
    if (columns < 2 || columns > 3) {
        throw DataError(fmt::format(
            "{}: {} columns per row; expected 2 or 3 (wavelength_nm, mus_prime_per_{}[, sigma])",
            table.Where(0), columns, per_mm ? "mm" : "cm"));
    }
    const double scale = per_mm ? 10.0 : 1.0;
    const char* unit = per_mm ? "mm⁻¹" : "cm⁻¹";
    for (std::size_t r = 0; r < table.rows.size(); ++r) {
        const auto& row = table.rows[r];
        const double wl = row[0], mp = row[1];
        if (!(wl > 0.0)) {
            throw DataError(fmt::format("{}: wavelength {} nm must be > 0", table.Where(r), wl));
        }
        if (!s.wavelength_nm.empty() && wl <= s.wavelength_nm.back()) {
            throw DataError(fmt::format(
                "{}: wavelength {} nm {} the previous row's {} nm (wavelengths must be strictly "
                "increasing)",
                table.Where(r), wl, wl == s.wavelength_nm.back() ? "duplicates" : "is below",
                s.wavelength_nm.back()));
        }
        if (!(mp > 0.0)) {
            throw DataError(
                fmt::format("{}: µ′s = {} {} at {} nm must be > 0", table.Where(r), mp, unit, wl));
        }
        s.wavelength_nm.push_back(wl);
        s.mus_prime_per_cm.push_back(mp * scale);
        if (columns == 3) {
            if (!(row[2] > 0.0)) {
                throw DataError(fmt::format("{}: sigma = {} {} at {} nm must be > 0",
                                            table.Where(r), row[2], unit, wl));
            }
            s.sigma_per_cm.push_back(row[2] * scale);
        }
    }
    return s;
}

MeasuredSpectrum MeasuredSpectrum::ReadCsv(const std::string& path, bool per_mm) {
    TextTableOptions options;
    options.min_columns = 2;
    options.max_columns = 3;
    return FromTable(ReadTextTable(path, options), per_mm);
}

// ---------------------------------------------------------------------------
// Nelder–Mead (Lagarias, Reeds, Wright & Wright 1998, as MATLAB's fminsearch)

NelderMeadResult NelderMead(const std::function<double(const std::vector<double>&)>& f,
                            std::vector<double> x0, double tol_x, double tol_f,
                            int max_iterations) {
    const std::size_t n = x0.size();
    if (n == 0) throw InvalidArgument("NelderMead: empty starting point");
    const int max_iter = max_iterations > 0 ? max_iterations : static_cast<int>(200 * n);
    NelderMeadResult result;
    std::vector<std::vector<double>> x(n + 1, x0);
    std::vector<double> fx(n + 1);
    for (std::size_t i = 0; i < n; ++i) {
        x[i + 1][i] = x0[i] != 0.0 ? 1.05 * x0[i] : 0.00025;
    }
    for (std::size_t i = 0; i <= n; ++i) fx[i] = f(x[i]);
    result.evaluations = static_cast<int>(n + 1);
    std::vector<std::size_t> order(n + 1);
    auto sort = [&] {
        for (std::size_t i = 0; i <= n; ++i) order[i] = i;
        std::stable_sort(order.begin(), order.end(),
                         [&](std::size_t a, std::size_t b) { return fx[a] < fx[b]; });
        std::vector<std::vector<double>> xs(n + 1);
        std::vector<double> fs(n + 1);
        for (std::size_t i = 0; i <= n; ++i) {
            xs[i] = x[order[i]];
            fs[i] = fx[order[i]];
        }
        x = std::move(xs);
        fx = std::move(fs);
    };
    sort();
    auto point = [&](double t, const std::vector<double>& centre, const std::vector<double>& w) {
        std::vector<double> p(n);
        for (std::size_t j = 0; j < n; ++j) p[j] = centre[j] + t * (centre[j] - w[j]);
        return p;
    };
    while (result.iterations < max_iter && result.evaluations < max_iter) {
        double spread_f = 0.0, spread_x = 0.0;
        for (std::size_t i = 1; i <= n; ++i) {
            spread_f = std::max(spread_f, std::abs(fx[i] - fx[0]));
            for (std::size_t j = 0; j < n; ++j) {
                spread_x = std::max(spread_x, std::abs(x[i][j] - x[0][j]));
            }
        }
        if (std::isfinite(fx[0]) && spread_f <= tol_f && spread_x <= tol_x) {
            result.converged = true;
            break;
        }
        ++result.iterations;
        std::vector<double> centre(n, 0.0);
        for (std::size_t i = 0; i < n; ++i) {
            for (std::size_t j = 0; j < n; ++j) centre[j] += x[i][j] / static_cast<double>(n);
        }
        const std::vector<double> xr = point(1.0, centre, x[n]);
        const double fr = f(xr);
        ++result.evaluations;
        bool shrink = false;
        if (fr < fx[0]) {
            const std::vector<double> xe = point(2.0, centre, x[n]);
            const double fe = f(xe);
            ++result.evaluations;
            if (fe < fr) {
                x[n] = xe;
                fx[n] = fe;
            } else {
                x[n] = xr;
                fx[n] = fr;
            }
        } else if (fr < fx[n - 1]) {
            x[n] = xr;
            fx[n] = fr;
        } else if (fr < fx[n]) {
            const std::vector<double> xc = point(0.5, centre, x[n]);
            const double fc = f(xc);
            ++result.evaluations;
            if (fc <= fr) {
                x[n] = xc;
                fx[n] = fc;
            } else {
                shrink = true;
            }
        } else {
            const std::vector<double> xcc = point(-0.5, centre, x[n]);
            const double fcc = f(xcc);
            ++result.evaluations;
            if (fcc < fx[n]) {
                x[n] = xcc;
                fx[n] = fcc;
            } else {
                shrink = true;
            }
        }
        if (shrink) {
            for (std::size_t i = 1; i <= n; ++i) {
                for (std::size_t j = 0; j < n; ++j) x[i][j] = x[0][j] + 0.5 * (x[i][j] - x[0][j]);
                fx[i] = f(x[i]);
                ++result.evaluations;
            }
        }
        sort();
    }
    result.x = x[0];
    result.value = fx[0];
    return result;
}

namespace internal {

// ---------------------------------------------------------------------------
// The forward model of a fit

SpectrumModel::SpectrumModel(const MeasuredSpectrum& spectrum,
                             std::vector<const ReducedScatteringKernel*> kernels)
    : kernels_(std::move(kernels)), measured_(spectrum.mus_prime_per_cm) {
    scale_.resize(spectrum.size());
    for (std::size_t i = 0; i < spectrum.size(); ++i) {
        scale_[i] =
            spectrum.sigma_per_cm.empty() ? spectrum.mus_prime_per_cm[i] : spectrum.sigma_per_cm[i];
    }
}

void SpectrumModel::Evaluate(const double* const* log_params, double* residuals, double** jacobians,
                             std::vector<double>* per_mode) const {
    const std::size_t n = measured_.size();
    std::vector<double> part(n), d(3 * n);
    for (std::size_t i = 0; i < n; ++i) residuals[i] = 0.0;
    if (per_mode) per_mode->assign(kernels_.size() * n, 0.0);
    for (std::size_t k = 0; k < kernels_.size(); ++k) {
        const double* p = log_params[k];
        const double v = std::exp(p[0]), mean = std::exp(p[1]), std = std::exp(p[1] + p[2]);
        const bool want_d = jacobians != nullptr && jacobians[k] != nullptr;
        kernels_[k]->MusPrime(v, mean, std, part.data(), want_d ? d.data() : nullptr);
        for (std::size_t i = 0; i < n; ++i) residuals[i] += part[i];
        if (per_mode) std::copy(part.begin(), part.end(), per_mode->begin() + k * n);
        if (want_d) {
            for (std::size_t i = 0; i < n; ++i) {
                for (int c = 0; c < 3; ++c) {
                    jacobians[k][3 * i + c] = d[3 * i + c] / scale_[i];
                }
            }
        }
    }
    for (std::size_t i = 0; i < n; ++i) residuals[i] = (residuals[i] - measured_[i]) / scale_[i];
}

namespace {

class SpectrumCost final : public ceres::CostFunction {
  public:
    explicit SpectrumCost(const SpectrumModel* model) : model_(model) {
        set_num_residuals(static_cast<int>(model->points()));
        for (std::size_t k = 0; k < model->modes(); ++k)
            mutable_parameter_block_sizes()->push_back(3);
    }
    bool Evaluate(double const* const* parameters, double* residuals,
                  double** jacobians) const override {
        model_->Evaluate(parameters, residuals, jacobians);
        return true;
    }

  private:
    const SpectrumModel* model_;
};

}  // namespace

ceres::CostFunction* NewSpectrumCost(const SpectrumModel* model) { return new SpectrumCost(model); }

}  // namespace internal

// ---------------------------------------------------------------------------
// FitSpectrum

namespace {

using Params = std::vector<std::array<double, 3>>;  // per mode (ln v, ln µ, ln cv)

struct Bounds {
    std::array<double, 3> lo, hi;
};

ceres::LossFunction* NewLoss(RobustLoss loss, double scale) {
    switch (loss) {
        case RobustLoss::kHuber:
            return new ceres::HuberLoss(scale);
        case RobustLoss::kCauchy:
            return new ceres::CauchyLoss(scale);
        case RobustLoss::kSoftL1:
            return new ceres::SoftLOneLoss(scale);
        case RobustLoss::kNone:
            break;
    }
    return nullptr;
}

double Cost(const internal::SpectrumModel& model, const Params& p,
            const ceres::LossFunction* loss) {
    std::vector<const double*> blocks;
    for (const auto& b : p) blocks.push_back(b.data());
    std::vector<double> r(model.points());
    model.Evaluate(blocks.data(), r.data(), nullptr);
    double cost = 0.0;
    for (double ri : r) {
        double rho[3] = {ri * ri, 1.0, 0.0};
        if (loss) loss->Evaluate(ri * ri, rho);
        cost += 0.5 * rho[0];
    }
    return cost;
}

struct StartResult {
    Params params;
    double cost = 0.0;
    bool converged = false;
    int iterations = 0;
    int evaluations = 0;
    std::string message;
};

StartResult SolveCeres(const internal::SpectrumModel& model, Params start,
                       const std::vector<Bounds>& bounds, const FitOptions& options) {
    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    std::vector<double*> blocks;
    for (auto& b : start) blocks.push_back(b.data());
    problem.AddResidualBlock(internal::NewSpectrumCost(&model),
                             NewLoss(options.loss, options.loss_scale), blocks);
    for (std::size_t k = 0; k < start.size(); ++k) {
        if (options.fix_volume_fractions) {
            problem.SetManifold(blocks[k], new ceres::SubsetManifold(3, {0}));
        }
        for (int c = options.fix_volume_fractions ? 1 : 0; c < 3; ++c) {
            problem.SetParameterLowerBound(blocks[k], c, bounds[k].lo[static_cast<std::size_t>(c)]);
            problem.SetParameterUpperBound(blocks[k], c, bounds[k].hi[static_cast<std::size_t>(c)]);
        }
    }
    ceres::Solver::Options so;
    so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = options.max_iterations;
    so.function_tolerance = 1e-7;
    so.gradient_tolerance = 1e-12;
    so.parameter_tolerance = 1e-8;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    so.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    StartResult r;
    r.params = start;
    r.cost = summary.final_cost;
    r.converged = summary.termination_type == ceres::CONVERGENCE;
    r.iterations = static_cast<int>(summary.iterations.size());
    r.evaluations = summary.num_residual_evaluations;
    r.message = summary.message;
    return r;
}

StartResult SolveNelderMead(const internal::SpectrumModel& model, const Params& start,
                            const std::vector<Bounds>& bounds, const FitOptions& options) {
    // C2's baseline works on (v, µ, σ) directly (µ, σ with v fixed); points
    // outside the bounds (or with v, µ, σ <= 0) are infeasible.
    const std::unique_ptr<ceres::LossFunction> loss(NewLoss(options.loss, options.loss_scale));
    const std::size_t modes = start.size();
    const bool fix_v = options.fix_volume_fractions;
    const std::size_t per = fix_v ? 2 : 3;
    auto to_log = [&](const std::vector<double>& x, Params& p) {
        bool ok = true;
        for (std::size_t k = 0; k < modes; ++k) {
            const double v = fix_v ? std::exp(start[k][0]) : x[per * k];
            const double mean = x[per * k + per - 2], std = x[per * k + per - 1];
            if (!(v > 0.0 && mean > 0.0 && std > 0.0)) return false;
            p[k] = {std::log(v), std::log(mean), std::log(std / mean)};
            for (std::size_t c = 0; c < 3; ++c) {
                if (p[k][c] < bounds[k].lo[c] || p[k][c] > bounds[k].hi[c]) ok = false;
            }
        }
        return ok;
    };
    Params p(modes);
    auto f = [&](const std::vector<double>& x) {
        if (!to_log(x, p)) return std::numeric_limits<double>::infinity();
        return Cost(model, p, loss.get());
    };
    std::vector<double> x0;
    for (const auto& b : start) {
        if (!fix_v) x0.push_back(std::exp(b[0]));
        x0.push_back(std::exp(b[1]));
        x0.push_back(std::exp(b[1] + b[2]));
    }
    const NelderMeadResult nm =
        NelderMead(f, x0, 1e-4, 1e-4, static_cast<int>(x0.size()) * options.max_iterations);
    StartResult r;
    r.params.resize(modes);
    to_log(nm.x, r.params);
    r.cost = nm.value;
    r.converged = nm.converged;
    r.iterations = nm.iterations;
    r.evaluations = nm.evaluations;
    r.message = nm.converged ? "Nelder-Mead: TolX and TolFun reached"
                             : "Nelder-Mead: iteration limit reached before TolX and TolFun";
    return r;
}

bool SameMinimum(const Params& a, const Params& b) {
    for (std::size_t k = 0; k < a.size(); ++k) {
        const double dv = std::abs(a[k][0] - b[k][0]);
        const double dm = std::abs(a[k][1] - b[k][1]);
        const double ds = std::abs(a[k][1] + a[k][2] - b[k][1] - b[k][2]);
        if (dv > 0.02 || dm > 0.02 || ds > 0.02) return false;
    }
    return true;
}

std::vector<FittedMode> ToModes(const Params& p, const std::vector<LognormalMode>& guess) {
    std::vector<FittedMode> out;
    for (std::size_t k = 0; k < p.size(); ++k) {
        FittedMode m;
        m.name = guess[k].name;
        m.v = std::exp(p[k][0]);
        m.mean_um = std::exp(p[k][1]);
        m.std_um = std::exp(p[k][1] + p[k][2]);
        m.v_se = m.mean_se = m.std_se = std::numeric_limits<double>::quiet_NaN();
        out.push_back(m);
    }
    return out;
}

}  // namespace

FitResult FitSpectrum(const MeasuredSpectrum& spectrum, const std::vector<LognormalMode>& guess,
                      const spectral::IorModel& host, const FitOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    if (guess.empty()) throw InvalidArgument("fit: no modes to fit");
    for (const auto& m : guess) {
        ValidateMode(m);
        if (!(m.volume_fraction > 0.0)) {
            throw InvalidArgument(
                fmt::format("fit: mode '{}': the initial volume fraction must be > 0 (got {})",
                            m.name, m.volume_fraction));
        }
    }
    const std::size_t n = spectrum.size(), p = 3 * guess.size();
    if (n != spectrum.mus_prime_per_cm.size() ||
        (!spectrum.sigma_per_cm.empty() && spectrum.sigma_per_cm.size() != n)) {
        throw InvalidArgument("fit: the spectrum's columns have different lengths");
    }
    for (std::size_t i = 0; i < n; ++i) {
        const std::string where = fmt::format(
            "{} point {} ({} nm)", spectrum.source.empty() ? "spectrum" : spectrum.source, i + 1,
            spectrum.wavelength_nm[i]);
        if (!(spectrum.wavelength_nm[i] > 0.0) ||
            (i > 0 && !(spectrum.wavelength_nm[i] > spectrum.wavelength_nm[i - 1]))) {
            throw InvalidArgument(where + ": wavelengths must be positive and strictly increasing");
        }
        if (!(spectrum.mus_prime_per_cm[i] > 0.0) || !std::isfinite(spectrum.mus_prime_per_cm[i])) {
            throw InvalidArgument(
                fmt::format("{}: µ′s = {} must be > 0", where, spectrum.mus_prime_per_cm[i]));
        }
        if (!spectrum.sigma_per_cm.empty() &&
            (!(spectrum.sigma_per_cm[i] > 0.0) || !std::isfinite(spectrum.sigma_per_cm[i]))) {
            throw InvalidArgument(
                fmt::format("{}: sigma = {} must be > 0", where, spectrum.sigma_per_cm[i]));
        }
    }
    const std::size_t free_p = options.fix_volume_fractions ? 2 * guess.size() : p;
    if (n < free_p + 1) {
        throw InvalidArgument(fmt::format(
            "fit: {} spectrum points for {} free parameters ({} modes); need at least {}", n,
            free_p, guess.size(), free_p + 1));
    }
    if (options.starts < 1 || options.starts > 100000) {
        throw InvalidArgument(
            fmt::format("fit: starts = {} must be in [1, 100000]", options.starts));
    }
    if (!(options.min_cv > 0.0) || !(options.max_cv > options.min_cv)) {
        throw InvalidArgument(
            fmt::format("fit: coefficient of variation bounds [{}, {}] need 0 < min < max",
                        options.min_cv, options.max_cv));
    }
    if (!(options.mean_range > 1.0)) {
        throw InvalidArgument(fmt::format("fit: mean_range = {} must be > 1", options.mean_range));
    }
    if (!(options.loss_scale > 0.0)) {
        throw InvalidArgument(fmt::format("fit: loss scale = {} must be > 0", options.loss_scale));
    }
    if (!(options.quadrature_tolerance > 0.0)) {
        throw InvalidArgument("fit: quadrature tolerance must be > 0");
    }
    if (options.max_kernel_points < 5 || !(options.points_per_e_fold > 1.0)) {
        throw InvalidArgument("fit: kernel needs points_per_e_fold > 1 and max_kernel_points >= 5");
    }

    // Bounds per mode and the kernel's radius range per particle index.
    std::vector<Bounds> bounds(guess.size());
    std::map<const spectral::IorModel*, std::pair<double, double>> ranges;
    for (std::size_t k = 0; k < guess.size(); ++k) {
        const auto& m = guess[k];
        const double mean_lo =
            std::max(m.mean_um / options.mean_range, 2.0 * options.min_radius_um);
        const double mean_hi =
            std::min(m.mean_um * options.mean_range, 0.5 * options.max_radius_um);
        if (!(mean_hi > mean_lo)) {
            throw InvalidArgument(fmt::format(
                "fit: mode '{}': mean radius {} µm leaves no room within the kernel's radii "
                "[{}, {}] µm",
                m.name, m.mean_um, options.min_radius_um, options.max_radius_um));
        }
        bounds[k].lo = {std::log(1e-6), std::log(mean_lo), std::log(options.min_cv)};
        bounds[k].hi = {std::log(0.74), std::log(mean_hi), std::log(options.max_cv)};
        const double r_lo = std::max(options.min_radius_um, mean_lo / 5.0);
        const double r_hi = std::min(options.max_radius_um, mean_hi * 5.0);
        auto it = ranges.find(m.index.get());
        if (it == ranges.end()) {
            ranges[m.index.get()] = {r_lo, r_hi};
        } else {
            it->second.first = std::min(it->second.first, r_lo);
            it->second.second = std::max(it->second.second, r_hi);
        }
    }
    // One kernel per particle index (modes of one type share it).
    std::map<const spectral::IorModel*, std::unique_ptr<ReducedScatteringKernel>> kernels;
    for (const auto& m : guess) {
        if (kernels.count(m.index.get())) continue;
        const auto [lo, hi] = ranges[m.index.get()];
        int points = static_cast<int>(std::ceil(std::log(hi / lo) * options.points_per_e_fold));
        points = std::max(5, points | 1);
        try {
            kernels[m.index.get()] = std::make_unique<ReducedScatteringKernel>(
                *m.index, host, spectrum.wavelength_nm, lo, hi, points);
        } catch (const InvalidArgument& e) {
            throw InvalidArgument(
                fmt::format("fit: mode '{}' in {}: {}", m.name,
                            spectrum.source.empty() ? "spectrum" : spectrum.source, e.what()));
        }
    }
    FitResult result;
    result.kernel_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    auto make_model = [&] {
        std::vector<const ReducedScatteringKernel*> ks;
        for (const auto& m : guess) ks.push_back(kernels[m.index.get()].get());
        return internal::SpectrumModel(spectrum, ks);
    };

    // Starts: the guess, then a seeded spread around it, clipped to bounds.
    std::vector<Params> starts;
    Params first(guess.size());
    for (std::size_t k = 0; k < guess.size(); ++k) {
        first[k] = {std::log(guess[k].volume_fraction), std::log(guess[k].mean_um),
                    std::log(guess[k].std_um / guess[k].mean_um)};
    }
    auto clip = [&](Params& q) {
        for (std::size_t k = 0; k < q.size(); ++k) {
            for (std::size_t c = 0; c < 3; ++c) {
                q[k][c] = std::clamp(q[k][c], bounds[k].lo[c] + 1e-9, bounds[k].hi[c] - 1e-9);
            }
        }
    };
    clip(first);
    starts.push_back(first);
    std::mt19937_64 rng(options.seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int s = 1; s < options.starts; ++s) {
        Params q = first;
        for (auto& b : q) {
            const double dv = options.spread_log_v * u(rng);
            if (!options.fix_volume_fractions) b[0] += dv;
            b[1] += options.spread_log_mean * u(rng);
            b[2] += options.spread_log_cv * u(rng);
        }
        clip(q);
        starts.push_back(q);
    }

    const std::unique_ptr<ceres::LossFunction> loss(NewLoss(options.loss, options.loss_scale));
    std::vector<StartResult> runs;
    auto solve_all = [&](const std::vector<Params>& from) {
        const internal::SpectrumModel model = make_model();
        std::vector<StartResult> out;
        for (const Params& s : from) {
            StartResult r = options.method == FitMethod::kCeres
                                ? SolveCeres(model, s, bounds, options)
                                : SolveNelderMead(model, s, bounds, options);
            // Report the cost the same way for both methods.
            r.cost = Cost(model, r.params, loss.get());
            result.iterations += r.iterations;
            result.evaluations += r.evaluations;
            out.push_back(std::move(r));
        }
        return out;
    };
    runs = solve_all(starts);

    // Distinct minima: runs sorted by cost, merged when their parameters
    // agree to 2% (in v, µ and σ).
    struct Cluster {
        StartResult run;
        int starts = 0;
        bool converged = false;
    };
    auto cluster = [&](std::vector<StartResult> rs, const std::vector<int>& counts) {
        std::vector<std::size_t> order(rs.size());
        for (std::size_t i = 0; i < rs.size(); ++i) order[i] = i;
        std::stable_sort(order.begin(), order.end(),
                         [&](std::size_t x, std::size_t y) { return rs[x].cost < rs[y].cost; });
        std::vector<Cluster> out;
        for (std::size_t i : order) {
            bool merged = false;
            for (auto& c : out) {
                if (SameMinimum(c.run.params, rs[i].params)) {
                    c.starts += counts[i];
                    c.converged = c.converged || rs[i].converged;
                    merged = true;
                    break;
                }
            }
            if (!merged) {
                const bool conv = rs[i].converged;
                out.push_back({std::move(rs[i]), counts[i], conv});
            }
        }
        return out;
    };
    std::vector<Cluster> clusters = cluster(runs, std::vector<int>(runs.size(), 1));

    // Refine the kernels until the quadrature meets the tolerance at the best
    // minimum, re-solving each distinct minimum from where it ended.
    for (int round = 0; round < 8; ++round) {
        const Params& at = clusters.front().run.params;
        bool refined = false;
        for (std::size_t k = 0; k < guess.size(); ++k) {
            auto& kernel = kernels[guess[k].index.get()];
            const double e = kernel->QuadratureError(std::exp(at[k][0]), std::exp(at[k][1]),
                                                     std::exp(at[k][1] + at[k][2]));
            // A mode cut by the grid's ends converges only as h² there: more
            // radii cannot fix a truncation (reported below), so do not try.
            const double cut =
                kernel->TruncatedVolume(std::exp(at[k][1]), std::exp(at[k][1] + at[k][2]));
            if (e > options.quadrature_tolerance && cut < 1e-4 &&
                2 * kernel->points() - 1 <= options.max_kernel_points) {
                kernel = std::make_unique<ReducedScatteringKernel>(
                    kernel->Refined(*guess[k].index, host));
                refined = true;
            }
        }
        if (!refined) break;
        std::vector<Params> from;
        std::vector<int> counts;
        for (const auto& c : clusters) {
            from.push_back(c.run.params);
            counts.push_back(c.starts);
        }
        clusters = cluster(solve_all(from), counts);
    }

    for (const auto& c : clusters) {
        FitMinimum m;
        m.modes = ToModes(c.run.params, guess);
        m.cost = c.run.cost;
        m.starts = c.starts;
        m.converged = c.converged;
        result.minima.push_back(m);
    }
    const StartResult& chosen = clusters.front().run;
    Params best = chosen.params;
    result.modes = ToModes(best, guess);
    result.cost = chosen.cost;
    result.converged = chosen.converged;
    result.solver_message = chosen.message;

    // Model, residuals, quadrature error at the solution.
    const internal::SpectrumModel model = make_model();
    {
        std::vector<const double*> blocks;
        for (const auto& b : best) blocks.push_back(b.data());
        std::vector<double> r(n), parts;
        model.Evaluate(blocks.data(), r.data(), nullptr, &parts);
        result.fitted_per_cm.assign(n, 0.0);
        result.mode_fitted_per_cm.assign(guess.size(), std::vector<double>(n));
        double rel2 = 0.0;
        for (std::size_t k = 0; k < guess.size(); ++k) {
            for (std::size_t i = 0; i < n; ++i) {
                result.mode_fitted_per_cm[k][i] = parts[k * n + i];
                result.fitted_per_cm[i] += parts[k * n + i];
            }
        }
        for (std::size_t i = 0; i < n; ++i) {
            const double e = (result.fitted_per_cm[i] - spectrum.mus_prime_per_cm[i]) /
                             spectrum.mus_prime_per_cm[i];
            rel2 += e * e;
        }
        result.rms_relative = std::sqrt(rel2 / static_cast<double>(n));
        result.reduced_chi2 = 2.0 * result.cost / static_cast<double>(n - free_p);
        for (std::size_t k = 0; k < guess.size(); ++k) {
            const auto& kernel = *kernels[guess[k].index.get()];
            result.quadrature_error =
                std::max(result.quadrature_error,
                         kernel.QuadratureError(result.modes[k].v, result.modes[k].mean_um,
                                                result.modes[k].std_um));
            result.kernel_points.push_back(kernel.points());
            const double cut =
                kernel.TruncatedVolume(result.modes[k].mean_um, result.modes[k].std_um);
            if (cut > 1e-4) {
                result.warnings.push_back(fmt::format(
                    "mode '{}': {:.2g} of its volume lies outside the kernel's radii [{:g}, {:g}] "
                    "µm",
                    guess[k].name, cut, kernel.min_radius_um(), kernel.max_radius_um()));
            }
        }
        for (std::size_t k = 0; k < guess.size(); ++k) {
            static const char* names[3] = {"volume fraction", "mean", "sigma/mean"};
            for (std::size_t c = options.fix_volume_fractions ? 1 : 0; c < 3; ++c) {
                const bool low = best[k][c] <= bounds[k].lo[c] + 1e-6;
                const bool high = best[k][c] >= bounds[k].hi[c] - 1e-6;
                if (low || high) {
                    result.warnings.push_back(
                        fmt::format("mode '{}': the {} ended at its {} bound {:.4g}", guess[k].name,
                                    names[c], low ? "lower" : "upper",
                                    std::exp(low ? bounds[k].lo[c] : bounds[k].hi[c])));
                }
            }
        }
        if (result.quadrature_error > options.quadrature_tolerance) {
            result.warnings.push_back(fmt::format(
                "radius quadrature error {:.2g} exceeds the tolerance {:.2g} at the finest kernel",
                result.quadrature_error, options.quadrature_tolerance));
        }
    }

    // Conditioning and covariance in log parameters.
    {
        Eigen::MatrixXd jac(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(p));
        std::vector<std::vector<double>> jblocks(guess.size(), std::vector<double>(3 * n));
        std::vector<double*> jptr;
        for (auto& b : jblocks) jptr.push_back(b.data());
        std::vector<const double*> blocks;
        for (const auto& b : best) blocks.push_back(b.data());
        std::vector<double> r(n);
        model.Evaluate(blocks.data(), r.data(), jptr.data());
        for (std::size_t k = 0; k < guess.size(); ++k) {
            for (std::size_t i = 0; i < n; ++i) {
                for (std::size_t c = 0; c < 3; ++c) {
                    jac(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(3 * k + c)) =
                        jblocks[k][3 * i + c];
                }
            }
        }
        // Held volume fractions are not part of the problem's conditioning.
        Eigen::MatrixXd free_jac = jac;
        if (options.fix_volume_fractions) {
            free_jac.resize(static_cast<Eigen::Index>(n),
                            static_cast<Eigen::Index>(2 * guess.size()));
            for (std::size_t k = 0; k < guess.size(); ++k) {
                free_jac.col(static_cast<Eigen::Index>(2 * k)) =
                    jac.col(static_cast<Eigen::Index>(3 * k + 1));
                free_jac.col(static_cast<Eigen::Index>(2 * k + 1)) =
                    jac.col(static_cast<Eigen::Index>(3 * k + 2));
            }
        }
        const Eigen::JacobiSVD<Eigen::MatrixXd> svd(free_jac);
        const auto& sv = svd.singularValues();
        result.condition_number = sv(sv.size() - 1) > 0.0 ? sv(0) / sv(sv.size() - 1)
                                                          : std::numeric_limits<double>::infinity();

        ceres::Problem::Options po;
        po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
        ceres::Problem problem(po);
        Params at = best;
        std::vector<double*> mutable_blocks;
        for (auto& b : at) mutable_blocks.push_back(b.data());
        problem.AddResidualBlock(internal::NewSpectrumCost(&model), nullptr, mutable_blocks);
        if (options.fix_volume_fractions) {
            for (double* b : mutable_blocks)
                problem.SetManifold(b, new ceres::SubsetManifold(3, {0}));
        }
        ceres::Covariance::Options co;
        co.algorithm_type = ceres::DENSE_SVD;
        co.min_reciprocal_condition_number = 1e-14;
        ceres::Covariance covariance(co);
        std::vector<const double*> cblocks(blocks.begin(), blocks.end());
        for (std::size_t k = 0; k < at.size(); ++k) cblocks[k] = at[k].data();
        std::vector<double> c_log(p * p, 0.0);
        // Held volume fractions: the tangent-space covariance (ln µ, ln σ/µ
        // per mode), expanded with zeros for v.
        auto get_covariance = [&] {
            if (!options.fix_volume_fractions) {
                return covariance.GetCovarianceMatrix(cblocks, c_log.data());
            }
            const std::size_t q = 2 * guess.size();
            std::vector<double> tangent(q * q);
            if (!covariance.GetCovarianceMatrixInTangentSpace(cblocks, tangent.data()))
                return false;
            for (std::size_t a = 0; a < q; ++a) {
                for (std::size_t b = 0; b < q; ++b) {
                    const std::size_t ia = 3 * (a / 2) + 1 + a % 2, ib = 3 * (b / 2) + 1 + b % 2;
                    c_log[ia * p + ib] = tangent[a * q + b];
                }
            }
            return true;
        };
        // Beyond κ(J) = 1e7, JᵀJ is singular to double precision: Ceres would
        // refuse (and log); say so directly.
        if (result.condition_number < 1e7 && covariance.Compute(cblocks, &problem) &&
            get_covariance()) {
            const double s2 = spectrum.sigma_per_cm.empty() ? result.reduced_chi2 : 1.0;
            Eigen::MatrixXd c = Eigen::Map<Eigen::MatrixXd>(
                c_log.data(), static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(p));
            c *= s2;
            Eigen::MatrixXd t =
                Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(p));
            for (std::size_t k = 0; k < guess.size(); ++k) {
                const auto b = static_cast<Eigen::Index>(3 * k);
                t(b, b) = result.modes[k].v;
                t(b + 1, b + 1) = result.modes[k].mean_um;
                t(b + 2, b + 1) = result.modes[k].std_um;
                t(b + 2, b + 2) = result.modes[k].std_um;
            }
            const Eigen::MatrixXd cl = t * c * t.transpose();
            result.covariance_available = true;
            result.correlation.assign(p * p, 0.0);
            for (std::size_t a = 0; a < p; ++a) {
                for (std::size_t b = 0; b < p; ++b) {
                    const double den =
                        std::sqrt(cl(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(a)) *
                                  cl(static_cast<Eigen::Index>(b), static_cast<Eigen::Index>(b)));
                    result.correlation[a * p + b] =
                        den > 0.0
                            ? cl(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) / den
                            : 0.0;
                }
            }
            for (std::size_t k = 0; k < guess.size(); ++k) {
                const auto b = static_cast<Eigen::Index>(3 * k);
                result.modes[k].v_se = std::sqrt(cl(b, b));
                result.modes[k].mean_se = std::sqrt(cl(b + 1, b + 1));
                result.modes[k].std_se = std::sqrt(cl(b + 2, b + 2));
            }
            result.minima.front().modes = result.modes;
        } else {
            result.warnings.push_back(
                "the covariance could not be computed (rank-deficient Jacobian): the parameters "
                "are not all determined by this spectrum");
            result.ill_conditioned = true;
        }
        for (std::size_t k = 0; k < guess.size(); ++k) {
            result.parameter_names.push_back(guess[k].name + ".v");
            result.parameter_names.push_back(guess[k].name + ".mean_um");
            result.parameter_names.push_back(guess[k].name + ".std_um");
        }
    }
    double max_corr = 0.0;
    std::string max_pair;
    for (std::size_t a = 0; a < p && result.covariance_available; ++a) {
        for (std::size_t b = a + 1; b < p; ++b) {
            const double c = std::abs(result.correlation[a * p + b]);
            if (c > max_corr) {
                max_corr = c;
                max_pair = result.parameter_names[a] + " and " + result.parameter_names[b];
            }
        }
    }
    if (result.condition_number > internal::kIllConditionedThreshold) {
        result.ill_conditioned = true;
        result.warnings.push_back(fmt::format(
            "ill-conditioned: the Jacobian's condition number is {:.3g} (> {:.0e}); the spectrum "
            "constrains some combinations of the parameters far less than others",
            result.condition_number, internal::kIllConditionedThreshold));
    }
    if (max_corr > 0.98) {
        result.ill_conditioned = true;
        result.warnings.push_back(fmt::format(
            "{} are {:.3f} correlated: a long flat valley (C2 §4); fix or bound one of them "
            "(e.g. --min-cv)",
            max_pair, max_corr));
    }
    // Other minima that fit about as well.
    for (std::size_t i = 1; i < result.minima.size(); ++i) {
        if (result.minima[i].cost <= 1.1 * result.cost + 1e-12) {
            result.warnings.push_back(fmt::format(
                "{} distinct minima fit within 10% of the best cost: the solution is not unique",
                std::count_if(result.minima.begin(), result.minima.end(), [&](const FitMinimum& m) {
                    return m.cost <= 1.1 * result.cost + 1e-12;
                })));
            result.ill_conditioned = true;
            break;
        }
    }
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

}  // namespace microscatter::mie
