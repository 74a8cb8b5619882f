#include "microscatter/mie/distribution.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "microscatter/core/error.h"
#include "microscatter/mie/sphere.h"
#include "sphere_internal.h"

namespace microscatter::mie {

namespace {

using cd = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;
constexpr double kInvSqrt2Pi = 0.39894228040143267794;
constexpr double kPerUmToPerCm = 1e4;
// The Gaussian in ln r is cut at ±8β: its mass beyond is 1.2e-15.
constexpr double kTailSigmas = 8.0;

double NormalCdf(double t) { return 0.5 * std::erfc(-t / std::sqrt(2.0)); }

struct PointOptics {
    double sca_um2 = 0.0;
    double abs_um2 = 0.0;
    double g = 0.0;
};

// One sphere's cross sections; the clear-host path reuses scratch buffers.
PointOptics Optics(cd n_particle, cd n_host, double radius_um, double wavelength_nm,
                   internal::MieScratch<double>& scratch) {
    PointOptics p;
    if (n_host.imag() == 0.0) {
        const double x = 2.0 * kPi * radius_um * n_host.real() / (wavelength_nm * 1e-3);
        const auto q = internal::FastQscaG(n_particle / n_host.real(), x, scratch);
        const double area = kPi * radius_um * radius_um;
        p.sca_um2 = q.qsca * area;
        // A real index absorbs nothing (Qext − Qsca is then rounding).
        p.abs_um2 = n_particle.imag() == 0.0 ? 0.0 : std::max(0.0, q.qext - q.qsca) * area;
        p.g = q.g;
    } else {
        const CrossSections c = SphereCrossSections(n_particle, n_host, radius_um, wavelength_nm);
        p.sca_um2 = c.sca_um2;
        p.abs_um2 = c.abs_um2;
        p.g = c.g;
    }
    return p;
}

std::complex<double> IndexAt(const spectral::IorModel& model, double wavelength_nm,
                             const std::string& role) {
    try {
        return model.Evaluate(wavelength_nm);
    } catch (const InvalidArgument& e) {
        throw InvalidArgument(fmt::format("{} index: {}", role, e.what()));
    }
}

void CheckWavelengths(const std::vector<double>& wavelengths_nm) {
    if (wavelengths_nm.empty()) throw InvalidArgument("mie: no wavelengths given");
    for (std::size_t i = 0; i < wavelengths_nm.size(); ++i) {
        if (!std::isfinite(wavelengths_nm[i]) || wavelengths_nm[i] <= 0.0) {
            throw InvalidArgument(
                fmt::format("mie: wavelength[{}] = {} nm must be > 0", i, wavelengths_nm[i]));
        }
    }
}

}  // namespace

LognormalShape ShapeFromMeanStd(double mean_um, double std_um) {
    const double cv = std_um / mean_um;
    LognormalShape s;
    const double beta2 = std::log1p(cv * cv);
    s.beta = std::sqrt(beta2);
    s.alpha = std::log(mean_um) - 0.5 * beta2;
    return s;
}

void ValidateMode(const LognormalMode& mode) {
    const std::string name = mode.name.empty() ? std::string("(unnamed)") : mode.name;
    if (!mode.index) throw InvalidArgument(fmt::format("mode '{}': no refractive index", name));
    if (!std::isfinite(mode.volume_fraction) || mode.volume_fraction < 0.0 ||
        mode.volume_fraction >= 1.0) {
        throw InvalidArgument(fmt::format("mode '{}': volume fraction v = {} is outside [0, 1)",
                                          name, mode.volume_fraction));
    }
    if (!std::isfinite(mode.mean_um) || mode.mean_um <= 0.0) {
        throw InvalidArgument(
            fmt::format("mode '{}': mean radius µ = {} µm must be > 0", name, mode.mean_um));
    }
    if (!std::isfinite(mode.std_um) || mode.std_um <= 0.0) {
        throw InvalidArgument(
            fmt::format("mode '{}': standard deviation σ = {} µm must be > 0", name, mode.std_um));
    }
}

double VolumeFrequency(const LognormalMode& mode, double radius_um) {
    if (!(radius_um > 0.0)) return 0.0;
    const LognormalShape s = ShapeFromMeanStd(mode.mean_um, mode.std_um);
    const double t = (std::log(radius_um) - s.alpha) / s.beta;
    return mode.volume_fraction * kInvSqrt2Pi / (radius_um * s.beta) * std::exp(-0.5 * t * t);
}

double NumberDensity(const LognormalMode& mode, double radius_um) {
    if (!(radius_um > 0.0)) return 0.0;
    return 3.0 / (4.0 * kPi * radius_um * radius_um * radius_um) * VolumeFrequency(mode, radius_um);
}

double TotalNumberDensity(const LognormalMode& mode) {
    const LognormalShape s = ShapeFromMeanStd(mode.mean_um, mode.std_um);
    return 3.0 * mode.volume_fraction / (4.0 * kPi) *
           std::exp(-3.0 * s.alpha + 4.5 * s.beta * s.beta);
}

LognormalMode ModeFromNumberDistribution(std::string name,
                                         std::shared_ptr<const spectral::IorModel> index,
                                         double number_per_um3, double number_mean_um,
                                         double number_std_um) {
    if (!std::isfinite(number_per_um3) || number_per_um3 < 0.0 || !(number_mean_um > 0.0) ||
        !(number_std_um > 0.0) || !std::isfinite(number_mean_um) || !std::isfinite(number_std_um)) {
        throw InvalidArgument(fmt::format(
            "mode '{}': number distribution (N = {} /µm³, mean {} µm, std {} µm) needs N >= 0, "
            "mean > 0 and std > 0",
            name, number_per_um3, number_mean_um, number_std_um));
    }
    const LognormalShape n = ShapeFromMeanStd(number_mean_um, number_std_um);
    const double b2 = n.beta * n.beta;
    LognormalMode mode;
    mode.name = std::move(name);
    mode.index = std::move(index);
    mode.volume_fraction = 4.0 * kPi / 3.0 * number_per_um3 * std::exp(3.0 * n.alpha + 4.5 * b2);
    const double alpha_v = n.alpha + 3.0 * b2;
    mode.mean_um = std::exp(alpha_v + 0.5 * b2);
    mode.std_um = mode.mean_um * std::sqrt(std::expm1(b2));
    ValidateMode(mode);
    return mode;
}

NumberMoments NumberMeanStd(const LognormalMode& mode) {
    const LognormalShape s = ShapeFromMeanStd(mode.mean_um, mode.std_um);
    const double b2 = s.beta * s.beta;
    NumberMoments m;
    m.mean_um = std::exp(s.alpha - 3.0 * b2 + 0.5 * b2);
    m.std_um = m.mean_um * std::sqrt(std::expm1(b2));
    return m;
}

BulkResult ComputeBulkProperties(const std::vector<LognormalMode>& modes,
                                 const spectral::IorModel& host,
                                 const std::vector<double>& wavelengths_nm,
                                 const BulkOptions& options) {
    CheckWavelengths(wavelengths_nm);
    if (!(options.relative_tolerance > 0.0) || options.min_points < 3 ||
        options.max_points < options.min_points || !(options.min_radius_um > 0.0) ||
        !(options.max_radius_um > options.min_radius_um)) {
        throw InvalidArgument(
            "mie: bulk options need tolerance > 0, 3 <= min_points <= max_points and "
            "0 < min_radius_um < max_radius_um");
    }
    double total_v = 0.0;
    for (const auto& m : modes) {
        ValidateMode(m);
        total_v += m.volume_fraction;
    }
    if (total_v >= 1.0) {
        throw InvalidArgument(
            fmt::format("mie: the modes' volume fractions add up to {} (must be < 1)", total_v));
    }
    const std::size_t nw = wavelengths_nm.size();
    std::vector<cd> host_n(nw);
    for (std::size_t i = 0; i < nw; ++i) {
        host_n[i] = IndexAt(host, wavelengths_nm[i], "host");
        host_n[i] = {host_n[i].real(), std::abs(host_n[i].imag())};
    }

    BulkResult result;
    result.spectrum.resize(nw);
    std::vector<double> sca(nw, 0.0), absorb(nw, 0.0), gsca(nw, 0.0);
    for (std::size_t i = 0; i < nw; ++i) {
        result.spectrum[i].wavelength_nm = wavelengths_nm[i];
        result.spectrum[i].mode_mus_prime_per_cm.assign(modes.size(), 0.0);
    }
    internal::MieScratch<double> scratch;

    for (std::size_t k = 0; k < modes.size(); ++k) {
        const LognormalMode& mode = modes[k];
        std::vector<cd> particle_n(nw);
        for (std::size_t i = 0; i < nw; ++i) {
            particle_n[i] = IndexAt(*mode.index, wavelengths_nm[i], "mode '" + mode.name + "'");
        }
        const LognormalShape s = ShapeFromMeanStd(mode.mean_um, mode.std_um);
        const double lo = std::max(s.alpha - kTailSigmas * s.beta, std::log(options.min_radius_um));
        const double hi = std::min(s.alpha + kTailSigmas * s.beta, std::log(options.max_radius_um));
        const double truncated =
            NormalCdf((std::log(options.min_radius_um) - s.alpha) / s.beta) +
            (1.0 - NormalCdf((std::log(options.max_radius_um) - s.alpha) / s.beta));
        result.truncated_volume_fraction = std::max(result.truncated_volume_fraction, truncated);
        if (mode.volume_fraction == 0.0 || !(hi > lo)) {
            result.radius_points.push_back(0);  // nothing to integrate
            continue;
        }

        // Nodes at level L: n = (min_points − 1)·2^L + 1, nested.
        int n = options.min_points % 2 == 1 ? options.min_points : options.min_points + 1;
        // Integrand values per node: (Cs, Ca, g·Cs) × N(r)·r, per wavelength.
        std::vector<std::array<double, 3>> values;  // node-major: node*nw + i
        auto evaluate_node = [&](double log_r) {
            const double r = std::exp(log_r);
            const double t = (log_r - s.alpha) / s.beta;
            // N(r) dr = 3v/(4π r³) · φ(t)/β d ln r
            const double weight = 3.0 * mode.volume_fraction / (4.0 * kPi * r * r * r) *
                                  kInvSqrt2Pi * std::exp(-0.5 * t * t) / s.beta;
            std::vector<std::array<double, 3>> column(nw);
            for (std::size_t i = 0; i < nw; ++i) {
                const PointOptics p =
                    Optics(particle_n[i], host_n[i], r, wavelengths_nm[i], scratch);
                column[i] = {p.sca_um2 * weight, p.abs_um2 * weight, p.g * p.sca_um2 * weight};
            }
            return column;
        };
        std::vector<std::vector<std::array<double, 3>>> nodes;
        for (int j = 0; j < n; ++j) nodes.push_back(evaluate_node(lo + (hi - lo) * j / (n - 1)));

        auto integrate = [&](int stride, std::vector<std::array<double, 3>>& out) {
            const int count = static_cast<int>(nodes.size());
            const double h = (hi - lo) / (count - 1) * stride;
            out.assign(nw, {0.0, 0.0, 0.0});
            for (int j = 0; j < count; j += stride) {
                const double w = (j == 0 || j == count - 1) ? 0.5 * h : h;
                for (std::size_t i = 0; i < nw; ++i) {
                    for (int c = 0; c < 3; ++c)
                        out[i][static_cast<std::size_t>(c)] +=
                            w * nodes[static_cast<std::size_t>(j)][i][static_cast<std::size_t>(c)];
                }
            }
        };
        std::vector<std::array<double, 3>> fine, coarse;
        double error = 0.0;
        for (;;) {
            integrate(1, fine);
            integrate(2, coarse);
            error = 0.0;
            for (std::size_t i = 0; i < nw; ++i) {
                const double mp_f = fine[i][0] - fine[i][2];
                const double mp_c = coarse[i][0] - coarse[i][2];
                error = std::max(error, std::abs(mp_f - mp_c) / std::max(std::abs(mp_f), 1e-300));
                error = std::max(error, std::abs(fine[i][0] - coarse[i][0]) /
                                            std::max(std::abs(fine[i][0]), 1e-300));
                const double abs_scale = std::max(std::abs(fine[i][1]), 1e-6 * fine[i][0]);
                error = std::max(error,
                                 std::abs(fine[i][1] - coarse[i][1]) / std::max(abs_scale, 1e-300));
            }
            const int count = static_cast<int>(nodes.size());
            if (error <= options.relative_tolerance || 2 * count - 1 > options.max_points) break;
            // Refine: insert midpoints.
            std::vector<std::vector<std::array<double, 3>>> refined;
            refined.reserve(static_cast<std::size_t>(2 * count - 1));
            const double h = (hi - lo) / (count - 1);
            for (int j = 0; j < count; ++j) {
                refined.push_back(std::move(nodes[static_cast<std::size_t>(j)]));
                if (j + 1 < count) refined.push_back(evaluate_node(lo + h * (j + 0.5)));
            }
            nodes = std::move(refined);
        }
        if (error > options.relative_tolerance) result.converged = false;
        result.radius_points.push_back(static_cast<int>(nodes.size()));
        for (std::size_t i = 0; i < nw; ++i) {
            sca[i] += fine[i][0];
            absorb[i] += fine[i][1];
            gsca[i] += fine[i][2];
            auto& b = result.spectrum[i];
            b.mode_mus_prime_per_cm[k] = (fine[i][0] - fine[i][2]) * kPerUmToPerCm;
            b.quadrature_error = std::max(b.quadrature_error, error);
        }
    }
    for (std::size_t i = 0; i < nw; ++i) {
        auto& b = result.spectrum[i];
        b.mus_per_cm = sca[i] * kPerUmToPerCm;
        const double host_absorption_per_um =
            4.0 * kPi * host_n[i].imag() / (wavelengths_nm[i] * 1e-3);
        b.mua_per_cm = (absorb[i] + (1.0 - total_v) * host_absorption_per_um) * kPerUmToPerCm;
        b.g = sca[i] > 0.0 ? gsca[i] / sca[i] : 0.0;
        b.mus_prime_per_cm = (sca[i] - gsca[i]) * kPerUmToPerCm;
    }
    return result;
}

// ---------------------------------------------------------------------------
// ReducedScatteringKernel

ReducedScatteringKernel::ReducedScatteringKernel(const spectral::IorModel& particle,
                                                 const spectral::IorModel& host,
                                                 std::vector<double> wavelengths_nm,
                                                 double min_radius_um, double max_radius_um,
                                                 int points)
    : wavelengths_nm_(std::move(wavelengths_nm)) {
    CheckWavelengths(wavelengths_nm_);
    if (!(min_radius_um > 0.0) || !(max_radius_um > min_radius_um) ||
        !std::isfinite(max_radius_um)) {
        throw InvalidArgument(
            fmt::format("mie kernel: radius range [{}, {}] µm must satisfy 0 < min < max",
                        min_radius_um, max_radius_um));
    }
    if (points < 3 || points % 2 == 0) {
        throw InvalidArgument(fmt::format("mie kernel: points = {} must be odd and >= 3", points));
    }
    const double lo = std::log(min_radius_um), hi = std::log(max_radius_um);
    log_step_ = (hi - lo) / (points - 1);
    radii_um_.resize(static_cast<std::size_t>(points));
    std::vector<std::size_t> all(radii_um_.size());
    for (std::size_t j = 0; j < radii_um_.size(); ++j) {
        radii_um_[j] = std::exp(lo + log_step_ * static_cast<double>(j));
        all[j] = j;
    }
    k_um2_.assign(wavelengths_nm_.size() * radii_um_.size(), 0.0);
    ComputeColumns(particle, host, all);
    FoldWeights();
}

void ReducedScatteringKernel::ComputeColumns(const spectral::IorModel& particle,
                                             const spectral::IorModel& host,
                                             const std::vector<std::size_t>& columns) {
    internal::MieScratch<double> scratch;
    const std::size_t n = radii_um_.size();
    for (std::size_t i = 0; i < wavelengths_nm_.size(); ++i) {
        cd nh = IndexAt(host, wavelengths_nm_[i], "host");
        nh = {nh.real(), std::abs(nh.imag())};
        const cd np = IndexAt(particle, wavelengths_nm_[i], "particle");
        for (std::size_t j : columns) {
            const PointOptics p = Optics(np, nh, radii_um_[j], wavelengths_nm_[i], scratch);
            k_um2_[i * n + j] = (1.0 - p.g) * p.sca_um2;
        }
    }
}

void ReducedScatteringKernel::FoldWeights() {
    const std::size_t n = radii_um_.size();
    m_.assign(k_um2_.size(), 0.0);
    coarse_.assign(k_um2_.size(), 0.0);
    for (std::size_t j = 0; j < n; ++j) {
        const double r = radii_um_[j];
        const double density = 3.0 / (4.0 * kPi * r * r * r) * kInvSqrt2Pi * kPerUmToPerCm;
        const bool end = j == 0 || j + 1 == n;
        const double w = (end ? 0.5 : 1.0) * log_step_;
        const double wc = j % 2 == 1 ? 0.0 : (end ? 1.0 : 2.0) * log_step_;
        const std::size_t nw = wavelengths_nm_.size();
        for (std::size_t i = 0; i < nw; ++i) {
            m_[j * nw + i] = k_um2_[i * n + j] * density * w;
            coarse_[j * nw + i] = k_um2_[i * n + j] * density * wc;
        }
    }
}

void ReducedScatteringKernel::MusPrime(double v, double mean_um, double std_um, double* out,
                                       double* d_out, int stride) const {
    const std::size_t n = radii_um_.size();
    const std::size_t nw = wavelengths_nm_.size();
    const LognormalShape s = ShapeFromMeanStd(mean_um, std_um);
    const double log_r0 = std::log(radii_um_.front());
    const double lo_d =
        std::max(0.0, std::ceil((s.alpha - kTailSigmas * s.beta - log_r0) / log_step_));
    const double hi_d = std::min(static_cast<double>(n - 1),
                                 std::floor((s.alpha + kTailSigmas * s.beta - log_r0) / log_step_));
    for (std::size_t i = 0; i < nw; ++i) {
        out[i] = 0.0;
        if (d_out) d_out[3 * i] = d_out[3 * i + 1] = d_out[3 * i + 2] = 0.0;
    }
    if (!(hi_d >= lo_d)) return;
    const long j_lo = static_cast<long>(lo_d), j_hi = static_cast<long>(hi_d);
    const std::vector<double>& weights = stride == 2 ? coarse_ : m_;
    const double cv = std_um / mean_um;
    const double q = 2.0 * cv * cv / (1.0 + cv * cv);  // d(β²)/d ln cv
    const double dbeta = q / (2.0 * s.beta), dalpha_cv = -0.5 * q;
    const double inv_beta = 1.0 / s.beta;
    const long first = stride == 2 ? (j_lo % 2 == 0 ? j_lo : j_lo + 1) : j_lo;
    for (long j = first; j <= j_hi; j += stride) {
        const double t = (log_r0 + log_step_ * static_cast<double>(j) - s.alpha) * inv_beta;
        const double f = std::exp(-0.5 * t * t) * inv_beta;  // φ·√(2π)/β, √(2π) is in m_
        const double* col = weights.data() + static_cast<std::size_t>(j) * nw;
        if (!d_out) {
            for (std::size_t i = 0; i < nw; ++i) out[i] += col[i] * f;
        } else {
            const double fa = f * t * inv_beta;              // ∂f/∂α
            const double fb = f * (t * t - 1.0) * inv_beta;  // ∂f/∂β
            const double fcv = fa * dalpha_cv + fb * dbeta;
            for (std::size_t i = 0; i < nw; ++i) {
                const double mij = col[i];
                out[i] += mij * f;
                d_out[3 * i + 1] += mij * fa;
                d_out[3 * i + 2] += mij * fcv;
            }
        }
    }
    for (std::size_t i = 0; i < nw; ++i) {
        out[i] *= v;
        if (d_out) {
            d_out[3 * i] = out[i];
            d_out[3 * i + 1] *= v;
            d_out[3 * i + 2] *= v;
        }
    }
}

double ReducedScatteringKernel::QuadratureError(double v, double mean_um, double std_um) const {
    std::vector<double> fine(wavelengths()), coarse(wavelengths());
    MusPrime(v, mean_um, std_um, fine.data());
    MusPrime(v, mean_um, std_um, coarse.data(), nullptr, 2);
    double e = 0.0;
    for (std::size_t i = 0; i < fine.size(); ++i) {
        if (fine[i] > 0.0) e = std::max(e, std::abs(fine[i] - coarse[i]) / fine[i]);
    }
    return e;
}

double ReducedScatteringKernel::TruncatedVolume(double mean_um, double std_um) const {
    const LognormalShape s = ShapeFromMeanStd(mean_um, std_um);
    return NormalCdf((std::log(min_radius_um()) - s.alpha) / s.beta) +
           (1.0 - NormalCdf((std::log(max_radius_um()) - s.alpha) / s.beta));
}

ReducedScatteringKernel ReducedScatteringKernel::Refined(const spectral::IorModel& particle,
                                                         const spectral::IorModel& host) const {
    ReducedScatteringKernel out;
    out.wavelengths_nm_ = wavelengths_nm_;
    const std::size_t n = radii_um_.size(), n2 = 2 * n - 1;
    out.log_step_ = 0.5 * log_step_;
    out.radii_um_.resize(n2);
    out.k_um2_.assign(wavelengths_nm_.size() * n2, 0.0);
    std::vector<std::size_t> fresh;
    const double log_r0 = std::log(radii_um_.front());
    for (std::size_t j = 0; j < n2; ++j) {
        if (j % 2 == 0) {
            out.radii_um_[j] = radii_um_[j / 2];
            for (std::size_t i = 0; i < wavelengths_nm_.size(); ++i) {
                out.k_um2_[i * n2 + j] = k_um2_[i * n + j / 2];
            }
        } else {
            out.radii_um_[j] = std::exp(log_r0 + out.log_step_ * static_cast<double>(j));
            fresh.push_back(j);
        }
    }
    out.ComputeColumns(particle, host, fresh);
    out.FoldWeights();
    return out;
}

}  // namespace microscatter::mie
