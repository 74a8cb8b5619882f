// Tests of the inverse fit (libs/mie/fit.cpp): synthetic spectra from C2
// Table 3 recovered from C2 Table 2's initial guesses, the Nelder–Mead
// baseline, the cost function's derivatives, input validation.
#include "microscatter/mie/fit.h"

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "fit_internal.h"
#include "microscatter/core/error.h"
#include "microscatter/core/text_table.h"
#include "microscatter/mie/presets.h"

namespace microscatter::mie {
namespace {

namespace sp = microscatter::spectral;

// C2 measures 465–945 nm; Quan & Fry water is fitted on 400–700 nm and, as in
// C2 and Frisvad et al. 2007, extrapolated beyond.
std::unique_ptr<sp::WaterIor> ExtrapolatedWater() {
    auto w = std::make_unique<sp::WaterIor>();
    w->set_extrapolation_allowed(true);
    return w;
}

std::vector<double> C2Wavelengths(double step = 10.0) {
    std::vector<double> wl;
    for (double w = 465.0; w <= 945.0 + 1e-9; w += step) wl.push_back(w);
    return wl;
}

LognormalMode With(LognormalMode m, double v, double mean, double std) {
    m.volume_fraction = v;
    m.mean_um = mean;
    m.std_um = std;
    return m;
}

// C2 Table 3, reduced fat milk: casein v = 0.025, µ = 0.057 µm, σ = 0.043 µm;
// fat 0.012, 0.82, 0.49; guesses from Table 2 (dairy, fat 1.5 wt.%).
struct MilkCase {
    std::vector<LognormalMode> truth, guess;
    MeasuredSpectrum clean;
};

MilkCase ReducedFatMilk(const sp::IorModel& host, double tolerance = 1e-5) {
    MilkCase c;
    c.guess = FindPreset("reduced-fat-milk").modes;
    c.truth = {With(c.guess[0], 0.025, 0.057, 0.043), With(c.guess[1], 0.012, 0.82, 0.49)};
    BulkOptions opt;
    opt.relative_tolerance = tolerance;
    const auto wl = C2Wavelengths();
    const BulkResult bulk = ComputeBulkProperties(c.truth, host, wl, opt);
    c.clean.source = "synthetic reduced fat milk";
    c.clean.wavelength_nm = wl;
    for (const auto& b : bulk.spectrum) c.clean.mus_prime_per_cm.push_back(b.mus_prime_per_cm);
    return c;
}

// Multiplicative Gaussian noise of relative standard deviation `level`
// (fixed seed), with σ given to the fit.
MeasuredSpectrum WithNoise(const MeasuredSpectrum& clean, double level, std::uint64_t seed) {
    MeasuredSpectrum s = clean;
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    s.sigma_per_cm.clear();
    for (double& v : s.mus_prime_per_cm) {
        s.sigma_per_cm.push_back(level * v);
        v *= 1.0 + level * n(rng);
    }
    return s;
}

// ½ χ² of the true parameters against the noisy data (the model error of
// the synthetic spectrum, 1e-5, is negligible against 1% noise).
double CostOfTruth(const MeasuredSpectrum& clean, const MeasuredSpectrum& noisy) {
    double c = 0.0;
    for (std::size_t i = 0; i < clean.size(); ++i) {
        const double r =
            (clean.mus_prime_per_cm[i] - noisy.mus_prime_per_cm[i]) / noisy.sigma_per_cm[i];
        c += 0.5 * r * r;
    }
    return c;
}

// Noise-free: the truth is the only zero of the cost, and a quadrature 100×
// tighter than the default leaves it little room to slide along the valley.
TEST(FitTest, ReducedFatMilkWithoutNoiseIsRecovered) {
    const auto water = ExtrapolatedWater();
    const MilkCase c = ReducedFatMilk(*water, 1e-7);
    FitOptions opt;
    opt.starts = 8;
    opt.quadrature_tolerance = 1e-5;
    const FitResult r = FitSpectrum(c.clean, c.guess, *water, opt);
    EXPECT_TRUE(r.converged) << r.solver_message;
    EXPECT_LT(r.rms_relative, 1e-4);
    for (std::size_t k = 0; k < 2; ++k) {
        EXPECT_NEAR(r.modes[k].v, c.truth[k].volume_fraction, 0.03 * c.truth[k].volume_fraction)
            << k;
        EXPECT_NEAR(r.modes[k].mean_um, c.truth[k].mean_um, 0.05 * c.truth[k].mean_um) << k;
        EXPECT_NEAR(r.modes[k].std_um, c.truth[k].std_um, 0.05 * c.truth[k].std_um) << k;
    }
    EXPECT_FALSE(r.minima.empty());
    EXPECT_EQ(r.minima.front().cost, r.cost);
}

// With noise of relative level ε and σ = ε·µ′s given, and C2's recipe for a
// unique answer (known volume fractions, σ/µ >= 0.3): the truth lies within
// 4 reported standard errors (a Gaussian estimator misses that with
// probability 6e-5 per parameter; the seed is fixed), the residual matches the
// noise (χ²/dof = 1 ± 0.5, its standard deviation being √(2/45) = 0.21).
void ExpectRecoveredWithinErrors(double level, std::uint64_t seed) {
    const auto water = ExtrapolatedWater();
    const MilkCase c = ReducedFatMilk(*water);
    const MeasuredSpectrum noisy = WithNoise(c.clean, level, seed);
    FitOptions opt;
    opt.starts = 16;
    opt.min_cv = 0.3;
    opt.fix_volume_fractions = true;
    std::vector<LognormalMode> guess = c.guess;
    guess[0].volume_fraction = c.truth[0].volume_fraction;
    guess[1].volume_fraction = c.truth[1].volume_fraction;
    const FitResult r = FitSpectrum(noisy, guess, *water, opt);
    ASSERT_TRUE(r.covariance_available);
    EXPECT_NEAR(r.rms_relative, level, 0.35 * level);
    EXPECT_NEAR(r.reduced_chi2, 1.0, 0.5);
    for (std::size_t k = 0; k < 2; ++k) {
        const auto& m = r.modes[k];
        const auto& t = c.truth[k];
        EXPECT_NEAR(m.v, t.volume_fraction, 1e-12);  // held
        EXPECT_NEAR(m.mean_um, t.mean_um, 4.0 * m.mean_se) << level << " mode " << k;
        EXPECT_NEAR(m.std_um, t.std_um, 4.0 * m.std_se) << level << " mode " << k;
    }
    // Casein, the mode that dominates µ′s, is pinned to better than 30%.
    EXPECT_NEAR(r.modes[0].mean_um, 0.057, 0.3 * 0.057) << level;

    // All six free from C2 Table 2's guesses: the multi-start finds a fit at
    // least as good as the truth, and says the answer is not unique.
    FitOptions free_opt;
    free_opt.starts = 16;
    const FitResult f = FitSpectrum(noisy, c.guess, *water, free_opt);
    EXPECT_LE(f.cost, CostOfTruth(c.clean, noisy) + 0.5) << level;
    EXPECT_TRUE(f.ill_conditioned) << level;
}

TEST(FitTest, ReducedFatMilkWithOnePercentNoiseIsRecoveredWithinItsErrors) {
    ExpectRecoveredWithinErrors(0.01, 11);
}

TEST(FitTest, ReducedFatMilkWithFivePercentNoiseIsRecoveredWithinItsErrors) {
    ExpectRecoveredWithinErrors(0.05, 12);
}

TEST(FitTest, CostFunctionPassesCeresGradientChecker) {
    const auto water = ExtrapolatedWater();
    const auto wl = C2Wavelengths(40.0);
    const ReducedScatteringKernel casein(*sp::ParseIorSpec("casein"), *water, wl, 0.002, 3.0, 201);
    const ReducedScatteringKernel fat(*sp::ParseIorSpec("milk-fat"), *water, wl, 0.01, 30.0, 201);
    MeasuredSpectrum s;
    s.wavelength_nm = wl;
    s.mus_prime_per_cm.assign(wl.size(), 20.0);
    const internal::SpectrumModel model(s, {&casein, &fat});
    std::unique_ptr<ceres::CostFunction> cost(internal::NewSpectrumCost(&model));
    double a[3] = {std::log(0.03), std::log(0.08), std::log(0.5)};
    double b[3] = {std::log(0.01), std::log(0.7), std::log(0.6)};
    std::vector<double*> params = {a, b};
    ceres::NumericDiffOptions numeric;
    const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
    ceres::GradientChecker checker(cost.get(), no_manifolds, numeric);
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(params.data(), 1e-7, &results)) << results.error_log;
}

TEST(FitTest, NelderMeadFindsTheRosenbrockMinimum) {
    auto rosenbrock = [](const std::vector<double>& x) {
        return 100.0 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1.0 - x[0], 2);
    };
    const NelderMeadResult r = NelderMead(rosenbrock, {-1.2, 1.0}, 1e-8, 1e-12, 2000);
    EXPECT_TRUE(r.converged);
    EXPECT_NEAR(r.x[0], 1.0, 1e-5);
    EXPECT_NEAR(r.x[1], 1.0, 1e-5);
}

// A single Nelder–Mead start (C2's method) from a poor guess stops in a
// local minimum of emulsion B's two-mode spectrum; the multi-start finds a
// far lower one.
TEST(FitTest, MultiStartBeatsANelderMeadLocalMinimum) {
    const auto water = ExtrapolatedWater();
    const auto preset = FindPreset("emulsion-b");
    // C2 Table 3, sample B: oil 1 0.013, 0.14, 0.059; oil 2 0.0020, 0.93, 0.32.
    const std::vector<LognormalMode> truth = {With(preset.modes[0], 0.013, 0.14, 0.059),
                                              With(preset.modes[1], 0.0020, 0.93, 0.32)};
    const auto wl = C2Wavelengths();
    const BulkResult bulk = ComputeBulkProperties(truth, *water, wl);
    MeasuredSpectrum s;
    s.wavelength_nm = wl;
    for (const auto& b : bulk.spectrum) s.mus_prime_per_cm.push_back(b.mus_prime_per_cm);
    const std::vector<LognormalMode> poor = {With(preset.modes[0], 0.03, 0.4, 0.05),
                                             With(preset.modes[1], 0.002, 0.15, 0.1)};
    FitOptions nm;
    nm.method = FitMethod::kNelderMead;
    nm.starts = 1;
    const FitResult single = FitSpectrum(s, poor, *water, nm);
    FitOptions multi;
    multi.starts = 32;
    const FitResult best = FitSpectrum(s, poor, *water, multi);
    EXPECT_TRUE(single.converged) << "Nelder–Mead stops at a minimum of its own";
    EXPECT_GT(single.rms_relative, 10.0 * best.rms_relative);
    EXPECT_LT(best.rms_relative, 1e-3);
    EXPECT_LT(best.cost, 1e-3 * single.cost);
    EXPECT_GE(best.minima.size(), 2u) << "the multi-start should see more than one minimum";
}

TEST(FitTest, NonConvergenceIsReported) {
    const auto water = ExtrapolatedWater();
    const MilkCase c = ReducedFatMilk(*water);
    FitOptions opt;
    opt.starts = 1;
    opt.max_iterations = 1;
    const FitResult r = FitSpectrum(c.clean, c.guess, *water, opt);
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.fitted_per_cm.size(), c.clean.size());  // still reports what it has
}

// A single fat mode over 400–1000 nm leaves the long (µ, σ) valley
// (REFERENCES.md, "Ill-posedness"): the fit says so.
TEST(FitTest, WarnsAboutTheFlatValley) {
    sp::ConstantIor water(1.333);
    LognormalMode fat = FindPreset("milk").modes[1];
    const std::vector<LognormalMode> truth = {With(fat, 0.02, 0.5, 0.3)};
    std::vector<double> wl;
    for (double w = 400; w <= 1000; w += 20) wl.push_back(w);
    const BulkResult bulk = ComputeBulkProperties(truth, water, wl);
    MeasuredSpectrum s;
    s.wavelength_nm = wl;
    for (const auto& b : bulk.spectrum) s.mus_prime_per_cm.push_back(b.mus_prime_per_cm);
    s = WithNoise(s, 0.01, 3);
    FitOptions opt;
    opt.starts = 8;
    const FitResult r = FitSpectrum(s, {With(fat, 0.015, 0.6, 0.4)}, water, opt);
    EXPECT_TRUE(r.ill_conditioned);
    EXPECT_FALSE(r.warnings.empty());
}

TEST(FitTest, SpectrumValidationNamesTheLine) {
    auto parse = [](const char* text) {
        TextTableOptions o;
        o.min_columns = 1;
        return MeasuredSpectrum::FromTable(ParseTextTable(text, "s.csv", o));
    };
    auto message = [&](const char* text) {
        try {
            parse(text);
        } catch (const DataError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message("wavelength_nm,mus\n").find("s.csv"), std::string::npos);  // header only
    EXPECT_NE(message("500,10\n500,11\n").find("s.csv:2"), std::string::npos);
    EXPECT_NE(message("500,10\n500,11\n").find("duplicates"), std::string::npos);
    EXPECT_NE(message("500,10\n490,11\n").find("strictly increasing"), std::string::npos);
    EXPECT_NE(message("500,10\n510,-1\n").find("s.csv:2"), std::string::npos);
    EXPECT_NE(message("500\n510\n").find("columns"), std::string::npos);
    EXPECT_NE(message("500,10,0\n").find("sigma"), std::string::npos);
    EXPECT_THROW(ParseTextTable("500,abc\n", "s.csv"), DataError);
    const auto mm = MeasuredSpectrum::FromTable(ParseTextTable("500,1.5,0.1\n", "s.csv"), true);
    EXPECT_DOUBLE_EQ(mm.mus_prime_per_cm[0], 15.0);
    EXPECT_DOUBLE_EQ(mm.sigma_per_cm[0], 1.0);
}

TEST(FitTest, RejectsTooFewPointsAndBadOptions) {
    sp::ConstantIor water(1.333);
    const auto guess = FindPreset("milk").modes;
    MeasuredSpectrum s;
    for (int i = 0; i < 6; ++i) {
        s.wavelength_nm.push_back(500.0 + 10 * i);
        s.mus_prime_per_cm.push_back(10.0);
    }
    EXPECT_THROW(FitSpectrum(s, guess, water), InvalidArgument);  // 6 points, 6 parameters
    s.wavelength_nm.push_back(600.0);
    s.mus_prime_per_cm.push_back(10.0);
    FitOptions bad;
    bad.starts = 0;
    EXPECT_THROW(FitSpectrum(s, guess, water, bad), InvalidArgument);
    bad = {};
    bad.min_cv = 2.0;
    bad.max_cv = 1.0;
    EXPECT_THROW(FitSpectrum(s, guess, water, bad), InvalidArgument);
    // Outside the strict water model's domain: the message names the mode.
    sp::WaterIor strict;
    s.wavelength_nm.back() = 945.0;
    try {
        FitSpectrum(s, guess, strict);
        FAIL();
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("945"), std::string::npos) << e.what();
    }
}

TEST(FitTest, PresetsMatchC2Table2) {
    const auto milk = FindPreset("whole-milk");
    ASSERT_EQ(milk.modes.size(), 2u);
    EXPECT_DOUBLE_EQ(milk.modes[0].volume_fraction, 0.04);
    EXPECT_DOUBLE_EQ(milk.modes[0].mean_um, 0.1);
    EXPECT_DOUBLE_EQ(milk.modes[1].volume_fraction, 0.035);
    EXPECT_DOUBLE_EQ(milk.modes[1].index->RealIndex(600.0), 1.462);
    EXPECT_DOUBLE_EQ(milk.modes[0].index->RealIndex(600.0), 1.503);
    const auto b = FindPreset("Emulsion-B");
    EXPECT_DOUBLE_EQ(b.modes[1].mean_um, 0.8);
    EXPECT_DOUBLE_EQ(b.modes[1].index->RealIndex(600.0), 1.5);
    EXPECT_THROW(FindPreset("cheese"), InvalidArgument);
    EXPECT_DOUBLE_EQ(DefaultIndexForMode("oil2")->RealIndex(500.0), 1.5);
    EXPECT_THROW(DefaultIndexForMode("unobtainium"), InvalidArgument);
}

}  // namespace
}  // namespace microscatter::mie
