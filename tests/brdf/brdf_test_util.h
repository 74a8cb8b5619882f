// Test helpers for any brdf::Brdf: hemisphere quadrature, ∫ pdf dω, the
// directional albedo ∫ f cos θo dωo (white furnace), and a χ² goodness-of-fit
// test of Sample against Pdf after pbrt-v4 (src/pbrt/bsdfs_test.cpp) and
// Mitsuba (python/mitsuba/chi2.py).
//
// Header-only, no dependency beyond brdf.h and the standard library.
//
// Typical use:
//   namespace bt = microscatter::brdf::test_util;
//   bt::ChiSquareOptions options;
//   options.test_count = kConfigurations;        // Šidák correction
//   const bt::ChiSquareResult r = bt::ChiSquareTest(brdf, wi, options);
//   EXPECT_TRUE(r.passed) << r.message;
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "microscatter/brdf/brdf.h"

namespace microscatter::brdf::test_util {

inline constexpr double kPi = 3.14159265358979323846;

inline Vec3 SphericalDirection(double theta, double phi) {
    const double s = std::sin(theta);
    return {s * std::cos(phi), s * std::sin(phi), std::cos(theta)};
}

// Gauss–Legendre nodes and weights on [-1, 1] (Newton on P_n; exact for
// polynomials of degree 2n − 1).
inline std::vector<std::pair<double, double>> GaussLegendre(int order) {
    std::vector<std::pair<double, double>> nodes(static_cast<std::size_t>(order));
    for (int i = 0; i < order; ++i) {
        double x = std::cos(kPi * (i + 0.75) / (order + 0.5));
        double dp = 1.0;
        for (int it = 0; it < 100; ++it) {
            double p0 = 1.0, p1 = x;
            for (int k = 2; k <= order; ++k) {
                const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = order * (x * p1 - p0) / (x * x - 1.0);
            const double dx = p1 / dp;
            x -= dx;
            if (std::abs(dx) < 1e-15) break;
        }
        nodes[static_cast<std::size_t>(i)] = {x, 2.0 / ((1.0 - x * x) * dp * dp)};
    }
    return nodes;
}

// A product rule over θ ∈ [0, π/2] × φ ∈ [0, 2π): theta_cells × phi_cells
// equal cells in (θ, φ), each with order × order Gauss–Legendre points, the
// Jacobian sin θ included. Refine the cells for peaked integrands (a lobe of
// angular width w wants cells well below w).
struct HemisphereQuadrature {
    int theta_cells = 180;
    int phi_cells = 180;
    int order = 4;
};

// ∫ over one (θ, φ) cell of g(ω) dω.
template <class Integrand>
double IntegrateCell(Integrand&& g, double theta0, double theta1, double phi0, double phi1,
                     const std::vector<std::pair<double, double>>& rule) {
    const double ht = 0.5 * (theta1 - theta0), hp = 0.5 * (phi1 - phi0);
    double sum = 0.0;
    for (const auto& [xt, wt] : rule) {
        const double theta = theta0 + ht * (xt + 1.0);
        const double st = std::sin(theta);
        for (const auto& [xp, wp] : rule) {
            const double phi = phi0 + hp * (xp + 1.0);
            sum += wt * wp * st * g(SphericalDirection(theta, phi));
        }
    }
    return sum * ht * hp;
}

// ∫ over the upper hemisphere of g(ω) dω.
template <class Integrand>
double IntegrateHemisphere(Integrand&& g, const HemisphereQuadrature& q = {}) {
    const auto rule = GaussLegendre(q.order);
    const double dt = 0.5 * kPi / q.theta_cells, dp = 2.0 * kPi / q.phi_cells;
    double sum = 0.0;
    for (int i = 0; i < q.theta_cells; ++i) {
        for (int j = 0; j < q.phi_cells; ++j) {
            sum += IntegrateCell(g, i * dt, (i + 1) * dt, j * dp, (j + 1) * dp, rule);
        }
    }
    return sum;
}

// ∫ Pdf(wi, wo) dωo: 1 minus the mass Sample loses below the horizon.
inline double IntegratePdf(const Brdf& brdf, const Vec3& wi, const HemisphereQuadrature& q = {},
                           double wavelength_nm = 550.0) {
    return IntegrateHemisphere([&](const Vec3& wo) { return brdf.Pdf(wi, wo, wavelength_nm); }, q);
}

// Directional albedo ∫ f(wi, wo) cos θo dωo; <= 1 for a non-absorbing model
// (white furnace).
inline double Albedo(const Brdf& brdf, const Vec3& wi, const HemisphereQuadrature& q = {},
                     double wavelength_nm = 550.0) {
    return IntegrateHemisphere(
        [&](const Vec3& wo) { return brdf.Eval(wi, wo, wavelength_nm) * wo.z; }, q);
}

// Regularised upper incomplete gamma Q(a, x) = Γ(a, x)/Γ(a), a > 0, x >= 0:
// series for P = 1 − Q when x < a + 1, else Lentz's continued fraction
// (Press et al., Numerical Recipes 3rd ed., §6.2).
inline double RegularizedGammaQ(double a, double x) {
    if (x <= 0.0) return 1.0;
    const double log_prefactor = -x + a * std::log(x) - std::lgamma(a);
    constexpr double kEps = 1e-15;
    if (x < a + 1.0) {
        double ap = a, del = 1.0 / a, sum = del;
        for (int n = 0; n < 10000; ++n) {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if (std::abs(del) < std::abs(sum) * kEps) break;
        }
        return std::max(0.0, 1.0 - sum * std::exp(log_prefactor));
    }
    constexpr double kTiny = 1e-300;
    double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
    for (int i = 1; i < 10000; ++i) {
        const double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (std::abs(d) < kTiny) d = kTiny;
        c = b + an / c;
        if (std::abs(c) < kTiny) c = kTiny;
        d = 1.0 / d;
        const double del = d * c;
        h *= del;
        if (std::abs(del - 1.0) < kEps) break;
    }
    return std::exp(log_prefactor) * h;
}

// P(X >= statistic) for X ~ χ²(dof).
inline double ChiSquarePValue(double statistic, int dof) {
    return RegularizedGammaQ(0.5 * dof, 0.5 * statistic);
}

// Per-test level that keeps the family-wise level at `significance` over
// `test_count` independent tests (Šidák 1967).
inline double SidakLevel(double significance, int test_count) {
    return 1.0 - std::pow(1.0 - significance, 1.0 / std::max(1, test_count));
}

struct ChiSquareOptions {
    int theta_cells = 32;  // over θo ∈ [0, π/2]
    int phi_cells = 64;    // over φo ∈ [0, 2π)
    int order = 5;         // Gauss–Legendre points per cell and dimension
    int sample_count = 500000;
    double min_expected = 5.0;   // cells expected below this are pooled
    double significance = 0.01;  // family-wise
    int test_count = 1;          // configurations tested, for the Šidák level
    std::uint64_t seed = 0x5eed;
    double wavelength_nm = 550.0;
};

struct ChiSquareResult {
    bool passed = false;
    double statistic = 0.0;
    int dof = 0;
    double p_value = 0.0;
    double level = 0.0;          // Šidák-corrected per-test level
    double lost_observed = 0.0;  // fraction of samples lost (empty Sample)
    double lost_expected = 0.0;  // 1 − ∫ Pdf dω by the cell quadrature
    // Largest relative mismatch between a sample's pdf and Pdf(wi, wo), and
    // between its weight and Eval·cos θo / Pdf.
    double max_pdf_mismatch = 0.0;
    double max_weight_mismatch = 0.0;
    std::string message;
};

// χ² test of Sample(wi, ·) against Pdf(wi, ·): samples histogrammed in θo × φo
// cells plus one "lost" cell (empty samples), expected counts from the cell
// quadrature of Pdf (the lost cell gets the remainder), cells expected below
// min_expected pooled in ascending order of expectation (as pbrt-v4), and the
// p-value compared with the Šidák-corrected level. Fails outright when a cell
// with (near) zero expectation receives samples, when a sample lies below the
// horizon or is not finite.
inline ChiSquareResult ChiSquareTest(const Brdf& brdf, const Vec3& wi,
                                     const ChiSquareOptions& o = {}) {
    ChiSquareResult result;
    std::ostringstream msg;
    msg << brdf.Describe() << " wi=(" << wi.x << ", " << wi.y << ", " << wi.z << "): ";
    const int cells = o.theta_cells * o.phi_cells;
    const int lost_cell = cells;
    std::vector<double> observed(static_cast<std::size_t>(cells) + 1, 0.0);
    std::vector<double> expected(static_cast<std::size_t>(cells) + 1, 0.0);
    const double dt = 0.5 * kPi / o.theta_cells, dp = 2.0 * kPi / o.phi_cells;

    std::mt19937_64 rng(o.seed);
    // 53 random bits: a double in [0, 1), never 1.
    auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
    int invalid = 0;
    for (int s = 0; s < o.sample_count; ++s) {
        const std::array<double, 3> u{uniform(), uniform(), uniform()};
        const auto sample = brdf.Sample(wi, u, o.wavelength_nm);
        if (!sample) {
            observed[lost_cell] += 1.0;
            continue;
        }
        const Vec3& wo = sample->wo;
        if (!(wo.z > 0.0) || !std::isfinite(wo.x) || !std::isfinite(wo.y) || !(sample->pdf > 0.0) ||
            !std::isfinite(sample->weight)) {
            ++invalid;
            continue;
        }
        const double pdf = brdf.Pdf(wi, wo, o.wavelength_nm);
        result.max_pdf_mismatch =
            std::max(result.max_pdf_mismatch, std::abs(sample->pdf - pdf) / pdf);
        const double weight = brdf.Eval(wi, wo, o.wavelength_nm) * wo.z / pdf;
        result.max_weight_mismatch =
            std::max(result.max_weight_mismatch,
                     std::abs(sample->weight - weight) / std::max(weight, 1e-300));
        const double theta = std::acos(std::min(1.0, wo.z));
        double phi = std::atan2(wo.y, wo.x);
        if (phi < 0.0) phi += 2.0 * kPi;
        const int i = std::min(o.theta_cells - 1, static_cast<int>(theta / dt));
        const int j = std::min(o.phi_cells - 1, static_cast<int>(phi / dp));
        observed[static_cast<std::size_t>(i * o.phi_cells + j)] += 1.0;
    }
    result.lost_observed = observed[lost_cell] / o.sample_count;
    if (invalid > 0) {
        msg << invalid << " samples below the horizon, non-finite or with pdf <= 0";
        result.message = msg.str();
        return result;
    }

    const auto rule = GaussLegendre(o.order);
    auto pdf = [&](const Vec3& wo) { return brdf.Pdf(wi, wo, o.wavelength_nm); };
    double total = 0.0;
    for (int i = 0; i < o.theta_cells; ++i) {
        for (int j = 0; j < o.phi_cells; ++j) {
            const double p = IntegrateCell(pdf, i * dt, (i + 1) * dt, j * dp, (j + 1) * dp, rule);
            expected[static_cast<std::size_t>(i * o.phi_cells + j)] = p * o.sample_count;
            total += p;
        }
    }
    // The quadrature may overshoot 1 by its error; the lost cell cannot be
    // negative.
    result.lost_expected = std::max(0.0, 1.0 - total);
    expected[lost_cell] = result.lost_expected * o.sample_count;

    std::vector<int> order(observed.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return expected[a] < expected[b]; });
    double pooled_obs = 0.0, pooled_exp = 0.0, chi2 = 0.0;
    int dof = 0, pooled_cells = 0;
    for (int k : order) {
        const double e = expected[static_cast<std::size_t>(k)];
        const double n = observed[static_cast<std::size_t>(k)];
        if (e <= 1e-9 * o.sample_count) {
            if (n > 1e-5 * o.sample_count) {
                msg << "cell " << k << " has " << n << " samples but expectation " << e;
                result.message = msg.str();
                return result;
            }
            pooled_obs += n;
            pooled_exp += e;
            ++pooled_cells;
        } else if (e < o.min_expected || (pooled_exp > 0.0 && pooled_exp < o.min_expected)) {
            pooled_obs += n;
            pooled_exp += e;
            ++pooled_cells;
        } else {
            chi2 += (n - e) * (n - e) / e;
            ++dof;
        }
    }
    if (pooled_exp > 0.0) {
        chi2 += (pooled_obs - pooled_exp) * (pooled_obs - pooled_exp) / pooled_exp;
        ++dof;
    }
    dof -= 1;  // the counts sum to sample_count
    result.statistic = chi2;
    result.dof = dof;
    result.level = SidakLevel(o.significance, o.test_count);
    result.p_value = dof > 0 ? ChiSquarePValue(chi2, dof) : 1.0;
    result.passed = result.p_value >= result.level;
    msg << "chi2=" << chi2 << " dof=" << dof << " (" << pooled_cells
        << " cells pooled) p=" << result.p_value << " level=" << result.level << " lost "
        << result.lost_observed << " observed, " << result.lost_expected << " expected";
    result.message = msg.str();
    return result;
}

}  // namespace microscatter::brdf::test_util
