// Tests of the single-sphere Lorenz–Mie code (libs/mie/sphere.cpp) against
// published reference values.
#include "microscatter/mie/sphere.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <string>
#include <vector>

#include "microscatter/core/error.h"

namespace microscatter::mie {
namespace {

using cd = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;

// Six significant digits: the references are printed to 6–7 digits.
void ExpectSixDigits(double expected, double actual, const std::string& what) {
    EXPECT_NEAR(actual, expected, 0.5e-6 * std::abs(expected) + 1e-12) << what;
}

struct DuCase {
    double x;
    cd m;  // as printed (n + ik, k >= 0 absorbing)
    double qext, qsca;
    char id;
};

// H. Du, "Mie-scattering calculation", Appl. Opt. 43, 1951–1956 (2004),
// Table 1, as quoted in scattnlay's tests/test_bulk_sphere.cc
// (github.com/ovidiopr/scattnlay).
const DuCase kDuTable1[] = {
    {0.099, {0.75, 0}, 7.417859e-06, 7.417859e-06, 'a'},
    {0.101, {0.75, 0}, 8.033538e-06, 8.033538e-06, 'b'},
    {10, {0.75, 0}, 2.232265, 2.232265, 'c'},
    {1000, {0.75, 0}, 1.997908, 1.997908, 'd'},
    {100, {1.33, 1e-5}, 2.101321, 2.096594, 'e'},
    {10000, {1.33, 1e-5}, 2.004089, 1.723857, 'f'},
    {0.055, {1.5, 1}, 0.10149104, 1.131687e-05, 'g'},
    {0.056, {1.5, 1}, 0.1033467, 1.216311e-05, 'h'},
    {100, {1.5, 1}, 2.097502, 1.283697, 'i'},
    {10000, {1.5, 1}, 2.004368, 1.236574, 'j'},
    {1, {10, 10}, 2.532993, 2.049405, 'k'},
    {100, {10, 10}, 2.071124, 1.836785, 'l'},
    {10000, {10, 10}, 2.005914, 1.795393, 'm'},
};

TEST(SphereTest, DuTable1QextQscaToSixDigits) {
    for (const DuCase& c : kDuTable1) {
        const auto q = SphereEfficiencies(c.m, c.x);
        const std::string what = std::string("Du case ") + c.id;
        ExpectSixDigits(c.qext, q.qext, what + " Qext");
        ExpectSixDigits(c.qsca, q.qsca, what + " Qsca");
    }
}

struct WiscombeGCase {
    double x;
    cd m;
    double qsca, g;
};

// Wiscombe's MIEV0 test cases (NCAR TN-140, 1979/1996 edition), asymmetry
// parameters as quoted in miepython's tests/test_mie.py (Test Cases 5–19).
const WiscombeGCase kMiev0[] = {
    {10.0, {0.75, 0}, 2.232265, 0.896473},       {1000.0, {0.75, 0}, 1.997908, 0.844944},
    {1.0, {1.33, 1e-5}, 0.093923, 0.184517},     {100.0, {1.33, 1e-5}, 2.096594, 0.868959},
    {10000.0, {1.33, 1e-5}, 1.723857, 0.907840}, {1.0, {1.5, 1.0}, 0.6634538, 0.192136},
    {10000, {1.5, 1.0}, 1.236575, 0.846309},     {1.0, {10, 10}, 2.049405, -0.110664},
    {100.0, {10, 10}, 1.836785, 0.556215},       {10000.0, {10, 10}, 1.795393, 0.548194},
};

TEST(SphereTest, Miev0AsymmetryToSixDigits) {
    for (const auto& c : kMiev0) {
        const auto q = SphereEfficiencies(c.m, c.x);
        const std::string what = "MIEV0 x=" + std::to_string(c.x) +
                                 " m=" + std::to_string(c.m.real()) + "+" +
                                 std::to_string(c.m.imag()) + "i";
        // 6 decimals as printed by MIEV0.
        EXPECT_NEAR(q.qsca, c.qsca, 1.5e-6) << what;
        EXPECT_NEAR(q.g, c.g, 1.5e-6) << what;
    }
    // Small spheres printed with 6 decimals only (MIEV0 cases 5, 6, 12, 13).
    EXPECT_NEAR(SphereEfficiencies({0.75, 0}, 0.099).g, 0.001448, 1e-6);
    EXPECT_NEAR(SphereEfficiencies({0.75, 0}, 0.101).g, 0.001507, 1e-6);
    EXPECT_NEAR(SphereEfficiencies({1.5, 1}, 0.055).g, 0.000491, 1e-6);
    EXPECT_NEAR(SphereEfficiencies({1.5, 1}, 0.056).g, 0.000509, 1e-6);
}

TEST(SphereTest, EitherSignOfTheImaginaryPartMeansAbsorption) {
    const auto plus = SphereEfficiencies({1.5, 0.1}, 5.0);
    const auto minus = SphereEfficiencies({1.5, -0.1}, 5.0);
    EXPECT_EQ(plus.qext, minus.qext);
    EXPECT_EQ(plus.g, minus.g);
    EXPECT_GT(plus.qabs, 0.0);
}

// Bohren & Huffman (1983) Appendix A, BHMIE run: m = 1.55, x = 2π·0.525/0.6328
// (as quoted by miepython test_03): Qext = Qsca = 3.10543, Qback = 2.92534,
// g = 0.63314; and m = 1.55 + 0.1i (miepython test_04, agreed with BHMIE).
TEST(SphereTest, BohrenHuffmanAppendixA) {
    const double x = 2.0 * kPi * 0.525 / 0.6328;
    const auto q = SphereEfficiencies({1.55, 0}, x);
    EXPECT_NEAR(q.qext, 3.10543, 1e-5);
    EXPECT_NEAR(q.qsca, 3.10543, 1e-5);
    EXPECT_NEAR(q.qback, 2.92534, 1e-5);
    EXPECT_NEAR(q.g, 0.63314, 1e-5);
    const auto a = SphereEfficiencies({1.55, 0.1}, x);
    EXPECT_NEAR(a.qext, 2.86165188243, 1e-7);
    EXPECT_NEAR(a.qsca, 1.66424911991, 1e-7);
    EXPECT_NEAR(a.qback, 0.20599534080, 1e-7);
    EXPECT_NEAR(a.g, 0.80128972639, 1e-7);
}

// scattnlay 2.4 (independent code) for x = 2π, as quoted in miepython's
// tests/test_scattnlay_reference.py, to 1e-9 relative.
TEST(SphereTest, ScattnlayReferenceToNineDigits) {
    const double x = kPi * 2.0;
    const auto q = SphereEfficiencies({1.5, 0}, x);
    EXPECT_NEAR(q.qext, 2.351382357157882, 2.4e-9);
    EXPECT_NEAR(q.qback, 2.53277025110356, 2.5e-8);
    EXPECT_NEAR(q.g, 0.583423159613144, 1e-9);
    const auto a = SphereEfficiencies({1.5, 0.1}, x);
    EXPECT_NEAR(a.qext, 2.5837269073859774, 2.6e-9);
    EXPECT_NEAR(a.qsca, 1.3566707303067342, 1.4e-9);
    EXPECT_NEAR(a.qback, 0.1707308516638513, 1.7e-8);
    EXPECT_NEAR(a.g, 0.8266873213103347, 1e-9);
}

// MIEV0 Test Case 14 angular amplitudes, m = 1.5 − 1i (exp(+iωt)), x = 1, at
// θ = 0, 30, ..., 180° (miepython test_12). Ours are their conjugates.
TEST(SphereTest, Miev0AmplitudesCase14) {
    const double s1_re[] = {0.584080, 0.565702, 0.517525, 0.456340, 0.400212, 0.362157, 0.348844};
    const double s1_im[] = {0.190515, 0.187200, 0.178443, 0.167167, 0.156643, 0.149391, 0.146829};
    const double s2_re[] = {0.584080,  0.500161,  0.287964, 0.0362285,
                            -0.174875, -0.305682, -0.348844};
    const double s2_im[] = {0.190515,  0.145611,  0.041054, -0.0618265,
                            -0.122959, -0.143846, -0.146829};
    std::vector<double> mu;
    for (int i = 0; i <= 6; ++i) mu.push_back(std::cos(i * 30.0 * kPi / 180.0));
    const auto s = SphereAmplitudes({1.5, 1.0}, 1.0, mu);
    for (std::size_t i = 0; i < mu.size(); ++i) {
        EXPECT_NEAR(s[i].s1.real(), s1_re[i], 1e-6) << i;
        EXPECT_NEAR(-s[i].s1.imag(), s1_im[i], 1e-6) << i;
        EXPECT_NEAR(s[i].s2.real(), s2_re[i], 1e-6) << i;
        EXPECT_NEAR(-s[i].s2.imag(), s2_im[i], 1e-6) << i;
    }
    // Optical theorem: Qext = 4 Re S(0) / x².
    EXPECT_NEAR(SphereEfficiencies({1.5, 1.0}, 1.0).qext, 4.0 * s[0].s1.real(), 1e-12);
}

// MIEV0 Test Cases 5–8 (m = 0.75), S1 at θ = 180° as quoted in miepython's
// tests/test_mie.py (exp(+iωt): ours are the conjugates); the real-index path.
TEST(SphereTest, Miev0BackwardAmplitudesRealIndex) {
    struct Case {
        double x;
        cd s1;
    };
    const Case cases[] = {{0.099, {1.81756e-8, -1.64810e-4}},
                          {0.101, {2.04875e-08, -1.74965e-04}},
                          {10.0, {-1.07857e00, -3.60881e-02}},
                          {1000.0, {1.70578e01, 4.84251e02}}};
    for (const Case& c : cases) {
        const auto s = SphereAmplitudes({0.75, 0.0}, c.x, {-1.0});
        const cd expected = std::conj(c.s1);
        EXPECT_NEAR(s[0].s1.real(), expected.real(), 1e-5 * std::abs(expected)) << c.x;
        EXPECT_NEAR(s[0].s1.imag(), expected.imag(), 1e-5 * std::abs(expected)) << c.x;
    }
}

TEST(SphereTest, QscaEqualsQextForRealIndex) {
    for (double n : {0.75, 1.05, 1.33, 1.5, 2.0, 3.0}) {
        for (double x : {0.05, 0.3, 1.0, 7.0, 50.0, 400.0, 3000.0}) {
            const auto q = SphereEfficiencies({n, 0.0}, x);
            EXPECT_NEAR(q.qsca, q.qext, 1e-12 * std::max(1.0, q.qext)) << n << " " << x;
            EXPECT_GE(q.g, -1.0);
            EXPECT_LE(q.g, 1.0);
        }
    }
}

// Rayleigh: Qsca = 8/3 x⁴ |(m²−1)/(m²+2)|², Qabs = 4x Im((m²−1)/(m²+2)), g → 0.
TEST(SphereTest, RayleighLimit) {
    for (cd m : {cd(1.33, 0.0), cd(1.5, 0.01), cd(2.0, 1.0)}) {
        for (double x : {1e-3, 1e-2}) {
            const cd f = (m * m - 1.0) / (m * m + 2.0);
            const auto q = SphereEfficiencies(m, x);
            const double qsca = 8.0 / 3.0 * std::pow(x, 4) * std::norm(f);
            EXPECT_NEAR(q.qsca, qsca, 1e-3 * qsca + 1e-300) << m << " " << x;
            if (m.imag() > 0) {
                const double qabs = 4.0 * x * f.imag();
                EXPECT_NEAR(q.qabs, qabs, 1e-3 * qabs) << m << " " << x;
            }
            EXPECT_NEAR(q.g, 0.0, 2.0 * x * x);
        }
    }
}

// The series (max(1,|m|)x < 0.1) and the full recurrences agree across the
// switch (x differs by 2e-7 relative; the series' own error there is about
// x^6 ~ 1e-6 relative, more for the alternating backscattering sum).
TEST(SphereTest, SmallParticleSeriesMatchesFullAlgorithmAtTheSwitch) {
    for (cd m : {cd(0.75, 0.0), cd(1.33, 1e-5), cd(1.5, 1.0), cd(10.0, 10.0), cd(3.0, 0.0)}) {
        const double x_series = 0.09999999 / std::max(1.0, std::abs(m));
        const double x_full = 0.10000001 / std::max(1.0, std::abs(m));
        EXPECT_TRUE(ComputeMieCoefficients(m, x_series).small_particle_series);
        EXPECT_FALSE(ComputeMieCoefficients(m, x_full).small_particle_series);
        const auto a = SphereEfficiencies(m, x_series);
        const auto b = SphereEfficiencies(m, x_full);
        EXPECT_NEAR(b.qsca, a.qsca, 2e-6 * a.qsca) << m;
        EXPECT_NEAR(b.qext, a.qext, 2e-6 * a.qext) << m;
        EXPECT_NEAR(b.g, a.g, 1e-8) << m;
        EXPECT_NEAR(b.qback, a.qback, 3e-6 * a.qback) << m;
    }
}

TEST(SphereTest, ExtinctionParadoxQextTendsToTwo) {
    for (cd m : {cd(1.33, 0.0), cd(1.5, 0.001), cd(2.0, 1.0)}) {
        const auto q = SphereEfficiencies(m, 20000.0);
        EXPECT_NEAR(q.qext, 2.0, 0.01) << m;
    }
}

// REFERENCES.md: a "+15" start of D_n loses digits at m = 1.33 − 1e-5i,
// x = 1e4 (Qsca 1.718034 instead of 1.723857); ours does not.
TEST(SphereTest, NearlyRealLargeSphereKeepsItsDigits) {
    EXPECT_NEAR(SphereEfficiencies({1.33, 1e-5}, 1e4).qsca, 1.723857, 1e-6);
}

TEST(SphereTest, PhaseFunctionIsNormalisedAndItsMeanCosineIsG) {
    const cd m(1.4, 0.01);
    const double x = 6.0;
    const int n = 4000;  // Gauss–Legendre would do with fewer; midpoint is enough
    std::vector<double> mu(n);
    for (int i = 0; i < n; ++i) mu[i] = -1.0 + (i + 0.5) * 2.0 / n;
    const auto p = PhaseFunction(m, x, mu);
    double norm = 0.0, mean = 0.0;
    for (int i = 0; i < n; ++i) {
        norm += 2.0 * kPi * p[i] * 2.0 / n;
        mean += 2.0 * kPi * p[i] * mu[i] * 2.0 / n;
    }
    EXPECT_NEAR(norm, 1.0, 1e-5);
    EXPECT_NEAR(mean, SphereEfficiencies(m, x).g, 1e-5);
}

TEST(SphereTest, AbsorbingHostReducesToTheClearHostForVanishingAbsorption) {
    const double r = 0.8, wl = 550.0;
    const auto clear = SphereCrossSections({1.5, 0.0}, {1.33, 0.0}, r, wl);
    const auto weak = SphereCrossSections({1.5, 0.0}, {1.33, 1e-9}, r, wl);
    EXPECT_NEAR(weak.sca_um2, clear.sca_um2, 1e-6 * clear.sca_um2);
    EXPECT_NEAR(weak.g, clear.g, 1e-6);
    EXPECT_NEAR(weak.ext_um2, clear.ext_um2, 1e-6 * clear.ext_um2);
    // A clearly absorbing host attenuates the scattered field: Csca falls.
    const auto dark = SphereCrossSections({1.5, 0.0}, {1.33, 0.01}, r, wl);
    EXPECT_LT(dark.sca_um2, clear.sca_um2);
    EXPECT_GT(dark.sca_um2, 0.5 * clear.sca_um2);
}

TEST(SphereTest, RejectsInputOutsideTheDomain) {
    EXPECT_THROW(SphereEfficiencies({1.5, 0}, 0.0), InvalidArgument);
    EXPECT_THROW(SphereEfficiencies({1.5, 0}, -1.0), InvalidArgument);
    EXPECT_THROW(SphereEfficiencies({1.5, 0}, std::nan("")), InvalidArgument);
    EXPECT_THROW(SphereEfficiencies({-1.5, 0}, 1.0), InvalidArgument);
    EXPECT_THROW(SphereEfficiencies({0.0, 0.0}, 1.0), InvalidArgument);
    EXPECT_THROW(SphereAmplitudes({1.5, 0}, 1.0, {1.5}), InvalidArgument);
    EXPECT_THROW(SphereCrossSections({1.5, 0}, {1.33, 0}, -1.0, 500.0), InvalidArgument);
}

TEST(SphereTest, WiscombeTermCount) {
    EXPECT_EQ(WiscombeTermCount(1.0), 6);
    EXPECT_EQ(WiscombeTermCount(100.0), 120);  // 100 + 4.05·4.64 + 2 = 120.8
    EXPECT_EQ(WiscombeTermCount(1e4), 10088);  // 1e4 + 4·21.54 + 2
    EXPECT_EQ(WiscombeTermCount(0.01), 2);
}

}  // namespace
}  // namespace microscatter::mie
