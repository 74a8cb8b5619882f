// Tests of size distributions, bulk properties and the precomputed kernel
// (libs/mie/distribution.cpp).
#include "microscatter/mie/distribution.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "microscatter/core/error.h"
#include "microscatter/mie/sphere.h"

namespace microscatter::mie {
namespace {

constexpr double kPi = 3.14159265358979323846;
namespace sp = microscatter::spectral;

std::shared_ptr<const sp::IorModel> Constant(double n, double k = 0.0) {
    return std::make_shared<sp::ConstantIor>(n, k);
}

LognormalMode Mode(const char* name, double n, double v, double mean, double std) {
    LognormalMode m;
    m.name = name;
    m.index = Constant(n);
    m.volume_fraction = v;
    m.mean_um = mean;
    m.std_um = std;
    return m;
}

// C2 §4: whole milk casein, µ = 0.096 µm, σ = 0.038 µm, "β-value 0.38 by
// insertion in Eq. (4)".
TEST(DistributionTest, Eq4GivesTheThesisBetaForWholeMilkCasein) {
    const LognormalShape s = ShapeFromMeanStd(0.096, 0.038);
    EXPECT_NEAR(s.beta, 0.38, 0.005);
    EXPECT_NEAR(s.alpha, std::log(0.096) - 0.5 * s.beta * s.beta, 1e-15);
}

// Eq. 3 with Eq. 4: the volume frequency integrates to v and its mean and
// standard deviation are µ and σ (midpoint rule in ln r, exact to 1e-10).
TEST(DistributionTest, VolumeFrequencyHasTheGivenMoments) {
    const LognormalMode m = Mode("fat", 1.462, 0.012, 0.82, 0.49);
    double total = 0.0, mean = 0.0, second = 0.0;
    const int n = 20000;
    const double lo = std::log(1e-4), hi = std::log(1e3);
    for (int i = 0; i < n; ++i) {
        const double lr = lo + (hi - lo) * (i + 0.5) / n, r = std::exp(lr);
        const double w = VolumeFrequency(m, r) * r * (hi - lo) / n;
        total += w;
        mean += w * r;
        second += w * r * r;
    }
    EXPECT_NEAR(total, 0.012, 1e-12);
    EXPECT_NEAR(mean / total, 0.82, 1e-9);
    EXPECT_NEAR(std::sqrt(second / total - (mean / total) * (mean / total)), 0.49, 1e-9);
    // Eq. 2: v = (4π/3) ∫ r³ N(r) dr.
    double v = 0.0, count = 0.0;
    for (int i = 0; i < n; ++i) {
        const double lr = lo + (hi - lo) * (i + 0.5) / n, r = std::exp(lr);
        v += 4.0 * kPi / 3.0 * r * r * r * NumberDensity(m, r) * r * (hi - lo) / n;
        count += NumberDensity(m, r) * r * (hi - lo) / n;
    }
    EXPECT_NEAR(v, 0.012, 1e-12);
    EXPECT_NEAR(count, TotalNumberDensity(m), 1e-9 * count);
}

TEST(DistributionTest, NumberDistributionRoundTrip) {
    const auto mode = ModeFromNumberDistribution("casein", Constant(1.503), 50.0, 0.05, 0.02);
    const NumberMoments nm = NumberMeanStd(mode);
    EXPECT_NEAR(nm.mean_um, 0.05, 1e-12);
    EXPECT_NEAR(nm.std_um, 0.02, 1e-12);
    EXPECT_NEAR(TotalNumberDensity(mode), 50.0, 1e-9);
    EXPECT_GT(mode.mean_um, 0.05);  // volume weighting favours large particles
}

// A very narrow distribution behaves like monodisperse spheres of radius µ:
// µs = N Cs(µ) with N = v / (4/3 π µ³).
TEST(DistributionTest, NarrowDistributionIsMonodisperse) {
    const double mean = 0.5, wl = 600.0, v = 0.01;
    const LognormalMode m = Mode("oil", 1.5, v, mean, 1e-4 * mean);
    const sp::ConstantIor host(1.33);
    const BulkResult r = ComputeBulkProperties({m}, host, {wl});
    const auto q = SphereEfficiencies({1.5 / 1.33, 0.0}, 2.0 * kPi * mean * 1.33 / (wl * 1e-3));
    const double number = v / (4.0 / 3.0 * kPi * mean * mean * mean);
    const double mus = number * q.qsca * kPi * mean * mean * 1e4;
    EXPECT_NEAR(r.spectrum[0].mus_per_cm, mus, 1e-5 * mus);
    EXPECT_NEAR(r.spectrum[0].g, q.g, 1e-6);
    EXPECT_NEAR(r.spectrum[0].mus_prime_per_cm, (1.0 - q.g) * mus, 1e-5 * mus);
    EXPECT_NEAR(r.spectrum[0].mua_per_cm, 0.0, 1e-12);
}

// The adaptive quadrature meets its tolerance against a brute-force 16000-
// point midpoint rule (reduced fat milk of C2 Table 3 in water-like n = 1.33).
TEST(DistributionTest, AdaptiveQuadratureMeetsItsTolerance) {
    const std::vector<LognormalMode> modes = {Mode("casein", 1.503, 0.025, 0.057, 0.043),
                                              Mode("fat", 1.462, 0.012, 0.82, 0.49)};
    const sp::ConstantIor host(1.33);
    const std::vector<double> wl = {465.0, 700.0, 945.0};
    BulkOptions opt;
    opt.relative_tolerance = 1e-6;
    const BulkResult r = ComputeBulkProperties(modes, host, wl, opt);
    EXPECT_TRUE(r.converged);
    for (std::size_t i = 0; i < wl.size(); ++i) {
        double ref = 0.0;
        for (const auto& m : modes) {
            const LognormalShape s = ShapeFromMeanStd(m.mean_um, m.std_um);
            const int n = 16000;
            const double lo = s.alpha - 9 * s.beta, hi = s.alpha + 9 * s.beta;
            for (int j = 0; j < n; ++j) {
                const double rr = std::exp(lo + (hi - lo) * (j + 0.5) / n);
                const auto c =
                    SphereCrossSections({m.index->RealIndex(wl[i]), 0.0}, {1.33, 0.0}, rr, wl[i]);
                ref += (1.0 - c.g) * c.sca_um2 * NumberDensity(m, rr) * rr * (hi - lo) / n * 1e4;
            }
        }
        EXPECT_NEAR(r.spectrum[i].mus_prime_per_cm, ref, 2e-6 * ref) << wl[i];
        EXPECT_LT(r.spectrum[i].quadrature_error, 1e-6);
        // The parts add up.
        EXPECT_NEAR(r.spectrum[i].mode_mus_prime_per_cm[0] + r.spectrum[i].mode_mus_prime_per_cm[1],
                    r.spectrum[i].mus_prime_per_cm, 1e-12 * ref);
    }
}

TEST(DistributionTest, HostAbsorptionAddsToMua) {
    const sp::ConstantIor host(1.33, 1e-6);
    const double wl = 500.0;
    const BulkResult r = ComputeBulkProperties({Mode("oil", 1.5, 0.1, 0.3, 0.1)}, host, {wl});
    const double host_mua = 4.0 * kPi * 1e-6 / (wl * 1e-7);  // per cm
    EXPECT_GT(r.spectrum[0].mua_per_cm, 0.85 * host_mua);
    EXPECT_LT(r.spectrum[0].mua_per_cm, 0.95 * host_mua);  // 10% of the volume is oil
}

TEST(DistributionTest, KernelMatchesTheAdaptiveForwardModel) {
    const sp::ConstantIor host(1.33), fat(1.462);
    std::vector<double> wl;
    for (double w = 465; w <= 945; w += 40) wl.push_back(w);
    const ReducedScatteringKernel k(fat, host, wl, 0.01, 30.0, 401);
    std::vector<double> mp(wl.size());
    k.MusPrime(0.012, 0.82, 0.49, mp.data());
    BulkOptions opt;
    opt.relative_tolerance = 1e-7;
    const auto ref = ComputeBulkProperties({Mode("fat", 1.462, 0.012, 0.82, 0.49)}, host, wl, opt);
    for (std::size_t i = 0; i < wl.size(); ++i) {
        EXPECT_NEAR(mp[i], ref.spectrum[i].mus_prime_per_cm,
                    1e-4 * ref.spectrum[i].mus_prime_per_cm)
            << wl[i];
    }
    EXPECT_LT(k.QuadratureError(0.012, 0.82, 0.49), 1e-3);
    EXPECT_LT(k.TruncatedVolume(0.82, 0.49), 1e-6);
}

TEST(DistributionTest, KernelDerivativesMatchFiniteDifferences) {
    const sp::ConstantIor host(1.33), casein(1.503);
    const std::vector<double> wl = {465.0, 600.0, 945.0};
    const ReducedScatteringKernel k(casein, host, wl, 0.002, 2.0, 301);
    const double p[3] = {std::log(0.025), std::log(0.057), std::log(0.043 / 0.057)};
    auto eval = [&](const double* q, double* out, double* d) {
        k.MusPrime(std::exp(q[0]), std::exp(q[1]), std::exp(q[1] + q[2]), out, d);
    };
    double f[3], d[9];
    eval(p, f, d);
    for (int c = 0; c < 3; ++c) {
        const double h = 1e-6;
        double qp[3] = {p[0], p[1], p[2]}, qm[3] = {p[0], p[1], p[2]};
        qp[c] += h;
        qm[c] -= h;
        double fp[3], fm[3];
        eval(qp, fp, nullptr);
        eval(qm, fm, nullptr);
        for (int i = 0; i < 3; ++i) {
            const double fd = (fp[i] - fm[i]) / (2 * h);
            EXPECT_NEAR(d[3 * i + c], fd, 1e-6 * std::abs(f[i])) << "param " << c << " wl " << i;
        }
    }
}

TEST(DistributionTest, RefinedKernelEqualsAFreshOne) {
    const sp::ConstantIor host(1.33), oil(1.5);
    const std::vector<double> wl = {500.0, 800.0};
    const ReducedScatteringKernel coarse(oil, host, wl, 0.05, 5.0, 21);
    const ReducedScatteringKernel refined = coarse.Refined(oil, host);
    const ReducedScatteringKernel fresh(oil, host, wl, 0.05, 5.0, 41);
    ASSERT_EQ(refined.points(), 41);
    for (std::size_t i = 0; i < wl.size(); ++i) {
        for (std::size_t j = 0; j < 41; ++j) {
            EXPECT_NEAR(refined.K(i, j), fresh.K(i, j), 1e-12 * fresh.K(i, j));
        }
    }
}

TEST(DistributionTest, RejectsBadInput) {
    const sp::ConstantIor host(1.33);
    EXPECT_THROW(ComputeBulkProperties({Mode("a", 1.5, -0.1, 0.3, 0.1)}, host, {500}),
                 InvalidArgument);
    EXPECT_THROW(ComputeBulkProperties({Mode("a", 1.5, 0.1, 0.0, 0.1)}, host, {500}),
                 InvalidArgument);
    EXPECT_THROW(ComputeBulkProperties({Mode("a", 1.5, 0.1, 0.3, -1)}, host, {500}),
                 InvalidArgument);
    EXPECT_THROW(ComputeBulkProperties(
                     {Mode("a", 1.5, 0.6, 0.3, 0.1), Mode("b", 1.5, 0.6, 0.3, 0.1)}, host, {500}),
                 InvalidArgument);
    EXPECT_THROW(ComputeBulkProperties({Mode("a", 1.5, 0.1, 0.3, 0.1)}, host, {}), InvalidArgument);
    // Quan & Fry water is valid for 400–700 nm only: the message names the host.
    const sp::WaterIor water;
    try {
        ComputeBulkProperties({Mode("a", 1.5, 0.1, 0.3, 0.1)}, water, {945.0});
        FAIL() << "no error for 945 nm in water";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("host"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace microscatter::mie
