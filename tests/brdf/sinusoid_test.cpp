// Tests of the sinusoid masking and BRDF of C4 App. B (libs/brdf/sinusoid.cpp).
#include "microscatter/brdf/sinusoid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "brdf_test_util.h"
#include "microscatter/brdf/slice.h"
#include "microscatter/core/error.h"
#include "microscatter/spectral/fresnel.h"

namespace microscatter::brdf {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Brute force: the profile h(x) = A sin(2πx/Λ) as a polyline of `vertices`
// points per period; rays leave n points spaced evenly in x over one period
// towards a direction at angle θ from n (towards +x when `towards_plus_x`); a
// ray is blocked iff a vertex ahead of it lies above it. Returns the lit
// fraction in horizontal measure (the measure of C4's |x1 − x0|/Λ); by
// reversibility, the lit fraction of parallel rays arriving from that direction.
double BruteForceSinusoidG1(double theta, double amplitude, double wavelength,
                            bool towards_plus_x) {
    const int vertices = 2048, n = 4000;
    const double k = 2.0 * kPi / wavelength;
    const double dx = wavelength / vertices;
    const double sign = towards_plus_x ? 1.0 : -1.0;
    if (theta == 0.0) return 1.0;
    const double slope = std::cos(theta) / std::sin(theta);  // dz per unit x travelled
    int lit = 0;
    for (int j = 0; j < n; ++j) {
        const double x = (j + 0.5) * wavelength / n;
        const double z = amplitude * std::sin(k * x);
        // Past this reach the ray is above every crest.
        const double reach = slope > 0.0 ? (amplitude - z) / slope : 1e9;
        const int first = static_cast<int>(std::floor(x / dx));
        bool blocked = false;
        for (int i = 1; !blocked; ++i) {
            const double vx = (towards_plus_x ? first + i : first + 1 - i) * dx;
            const double d = (vx - x) * sign;
            if (d <= 0.0) continue;
            if (d > reach) break;
            if (amplitude * std::sin(k * vx) > z + d * slope + 1e-13) blocked = true;
        }
        lit += blocked ? 0 : 1;
    }
    return static_cast<double>(lit) / n;
}

TEST(SinusoidG1, MatchesRayCastingOfTheProfile) {
    const double wavelength = 3.0;
    // Slope amplitudes 2πA/Λ from gentle to steep.
    for (double slope_amplitude : {0.3, 1.0, 2.5}) {
        const double amplitude = slope_amplitude * wavelength / (2.0 * kPi);
        for (double theta_deg : {0.0, 30.0, 50.0, 65.0, 75.0, 85.0}) {
            const double theta = theta_deg * kDeg;
            const double g1 = SinusoidG1(theta, amplitude, wavelength);
            for (bool plus : {true, false}) {
                EXPECT_NEAR(g1, BruteForceSinusoidG1(theta, amplitude, wavelength, plus), 0.01)
                    << "slope_amplitude=" << slope_amplitude << " theta=" << theta_deg
                    << " plus_x=" << plus;
            }
        }
    }
}

TEST(SinusoidG1, LimitsAndMonotonicity) {
    const double wavelength = 1.0, amplitude = 0.2;  // slope amplitude 2πA/Λ ≈ 1.257
    const double onset = std::atan(1.0 / (2.0 * kPi * amplitude / wavelength));
    EXPECT_DOUBLE_EQ(SinusoidG1(0.0, amplitude, wavelength), 1.0);
    EXPECT_DOUBLE_EQ(SinusoidG1(onset - 1e-6, amplitude, wavelength), 1.0);
    EXPECT_NEAR(SinusoidG1(onset + 1e-6, amplitude, wavelength), 1.0, 1e-3);  // continuous
    // cos(π/2) rounds to 6e-17, a ray slope that leaves a sliver of ~4e-9 lit.
    EXPECT_NEAR(SinusoidG1(0.5 * kPi, amplitude, wavelength), 0.0, 1e-7);
    EXPECT_DOUBLE_EQ(SinusoidG1(1.2, 0.0, wavelength), 1.0);  // flat
    double previous = 1.0;
    for (double theta = onset; theta <= 0.5 * kPi; theta += 0.01) {
        const double g1 = SinusoidG1(theta, amplitude, wavelength);
        EXPECT_LE(g1, previous + 1e-12);
        previous = g1;
    }
}

TEST(SinusoidG1, TwoDimensionalIsTheProductOfProjections) {
    const double amplitude = 0.3, lu = 1.0, lv = 2.0;
    for (double theta_deg : {20.0, 60.0, 80.0}) {
        for (double phi_deg : {0.0, 30.0, 135.0, 250.0}) {
            const double t = theta_deg * kDeg, p = phi_deg * kDeg;
            const Vec3 w{std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
            const double gx = SinusoidG1(std::atan2(std::abs(w.x), w.z), amplitude, lu);
            const double gy = SinusoidG1(std::atan2(std::abs(w.y), w.z), amplitude, lv);
            EXPECT_NEAR(SinusoidG1_2D(w, amplitude, lu, lv), gx * gy, 1e-12);
        }
    }
}

void ExpectRejected(double theta, double amplitude, double wavelength, const std::string& field) {
    try {
        SinusoidG1(theta, amplitude, wavelength);
        ADD_FAILURE() << field << ": no exception";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("range"), std::string::npos) << e.what();
    }
}

TEST(SinusoidG1, ValidatesParameters) {
    ExpectRejected(0.3, -0.1, 1.0, "amplitude");
    ExpectRejected(0.3, std::nan(""), 1.0, "amplitude");
    ExpectRejected(0.3, 0.1, 0.0, "wavelength");
    ExpectRejected(0.3, 0.1, -2.0, "wavelength");
    ExpectRejected(-0.1, 0.1, 1.0, "theta_rad");
    ExpectRejected(2.0, 0.1, 1.0, "theta_rad");
    EXPECT_THROW(SinusoidG1_2D(Vec3{0.0, 0.0, 1.0}, -1.0, 1.0, 1.0), InvalidArgument);
    EXPECT_THROW(SinusoidG1_2D(Vec3{0.0, 0.0, 1.0}, 1.0, 1.0, 0.0), InvalidArgument);
}

// ---------------------------------------------------------------------------
// SinusoidBrdf

namespace bt = microscatter::brdf::test_util;

SinusoidParams Smiley(double alpha = 0.0) {
    SinusoidParams p;  // A = 9 µm, λu = 150 µm, λv = 50 µm
    p.alpha_u = p.alpha_v = alpha;
    p.rho_d = 0.4;
    return p;
}

SinusoidParams OneD(double alpha_u, double alpha_v) {
    SinusoidParams p;
    p.profile = SinusoidProfile::kOneD;
    p.amplitude_um = 4.0;
    p.wavelength_u_um = 60.0;
    p.alpha_u = alpha_u;
    p.alpha_v = alpha_v;
    p.rho_d = 0.4;
    return p;
}

// The profile's slopes at phase (ξ, η), straight from the height field's
// gradient, independently of the library.
std::pair<double, double> GradientAt(double amplitude, double lu, double lv, double x, double y) {
    const double ku = 2.0 * kPi / lu, kv = 2.0 * kPi / lv;
    return {amplitude * ku * std::cos(ku * x) * std::sin(kv * y),
            amplitude * kv * std::sin(ku * x) * std::cos(kv * y)};
}

// The closed form of the product's slope density against the slopes of random
// points of the height field: the probability of rectangles of slope space
// (inside the square |p ± q| < 1 where the density is smooth, so a product
// Gauss-Legendre rule integrates it), within 4 binomial standard errors.
TEST(SinusoidBrdf, SlopeDensityMatchesTheHeightFieldsGradients) {
    const SinusoidParams params = Smiley();
    const SinusoidBrdf brdf(params);
    const double au = 2.0 * kPi * 9.0 / 150.0, av = 2.0 * kPi * 9.0 / 50.0;
    struct Box {
        double p0, p1, q0, q1;  // in units of (au, av)
    };
    const std::vector<Box> boxes = {{-0.1, 0.1, -0.1, 0.1}, {0.2, 0.45, 0.1, 0.3},
                                    {-0.6, -0.4, 0.0, 0.3}, {0.05, 0.3, -0.65, -0.5},
                                    {-0.2, 0.1, 0.5, 0.75}, {0.7, 0.9, -0.1, 0.05}};
    const int n = 2000000;
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> ux(0.0, 150.0), uy(0.0, 50.0);
    std::vector<int> counts(boxes.size(), 0);
    for (int i = 0; i < n; ++i) {
        const auto [sx, sy] = GradientAt(9.0, 150.0, 50.0, ux(rng), uy(rng));
        for (std::size_t b = 0; b < boxes.size(); ++b) {
            const Box& x = boxes[b];
            if (sx >= x.p0 * au && sx < x.p1 * au && sy >= x.q0 * av && sy < x.q1 * av) {
                ++counts[b];
            }
        }
    }
    const auto rule = bt::GaussLegendre(24);
    for (std::size_t b = 0; b < boxes.size(); ++b) {
        const Box& x = boxes[b];
        double prob = 0.0;
        const double hx = 0.5 * (x.p1 - x.p0) * au, hy = 0.5 * (x.q1 - x.q0) * av;
        for (const auto& [tx, wx] : rule) {
            for (const auto& [ty, wy] : rule) {
                prob += wx * wy * hx * hy *
                        brdf.SlopeDensity(0.5 * (x.p0 + x.p1) * au + hx * tx,
                                          0.5 * (x.q0 + x.q1) * av + hy * ty);
            }
        }
        const double observed = double(counts[b]) / n;
        EXPECT_NEAR(observed, prob, 4.0 * std::sqrt(prob * (1.0 - prob) / n) + 1e-5) << "box " << b;
        EXPECT_GT(prob, 1e-3);
    }
    // Outside the square |p ± q| < 1 there are no slopes.
    EXPECT_EQ(brdf.SlopeDensity(0.6 * au, 0.5 * av), 0.0);
    EXPECT_EQ(brdf.SlopeDensity(-1.01 * au, 0.0), 0.0);
}

// The roughness table against the convolution evaluated directly: the mean
// over a fine phase grid (the periodic trapezoid rule, spectrally accurate) of
// the Gaussian slope density about each of the profile's slopes.
double ConvolvedDensity(const SinusoidParams& p, double sx, double sy) {
    const double au = 2.0 * kPi * p.amplitude_um / p.wavelength_u_um;
    const double av = 2.0 * kPi * p.amplitude_um / p.wavelength_v_um;
    const double vx = 0.5 * p.alpha_u * p.alpha_u, vy = 0.5 * p.alpha_v * p.alpha_v;
    const int m = 512;
    const bool one_d = p.profile == SinusoidProfile::kOneD;
    double sum = 0.0;
    for (int j = 0; j < (one_d ? 1 : m); ++j) {
        const double eta = 2.0 * kPi * (j + 0.5) / m;
        for (int i = 0; i < m; ++i) {
            const double xi = 2.0 * kPi * (i + 0.5) / m;
            const double px = one_d ? au * std::cos(xi) : au * std::cos(xi) * std::sin(eta);
            const double py = one_d ? 0.0 : av * std::sin(xi) * std::cos(eta);
            sum += std::exp(-0.5 * (sx - px) * (sx - px) / vx - 0.5 * (sy - py) * (sy - py) / vy);
        }
    }
    return sum / (double(m) * (one_d ? 1.0 : m)) / (2.0 * kPi * std::sqrt(vx * vy));
}

TEST(SinusoidBrdf, RoughnessTableMatchesTheConvolution) {
    for (const SinusoidParams& p : {Smiley(0.1), Smiley(0.03), OneD(0.05, 0.2)}) {
        const SinusoidBrdf brdf(p);
        double peak = 0.0;
        for (double sx : {0.0, 0.11, 0.3, 0.37, 0.45}) {
            for (double sy : {0.0, 0.21, 0.6, 1.1, 1.2}) {
                peak = std::max(peak, ConvolvedDensity(p, sx, sy));
            }
        }
        for (double sx : {0.0, 0.11, 0.3, 0.37, 0.45}) {
            for (double sy : {0.0, 0.21, 0.6, 1.1, 1.2}) {
                const double expected = ConvolvedDensity(p, sx, sy);
                EXPECT_NEAR(brdf.SlopeDensity(sx, sy), expected, 2e-3 * expected + 1e-4 * peak)
                    << brdf.Describe() << " at (" << sx << ", " << sy << ")";
            }
        }
    }
}

// A height field's normals: ∫ D(ωm)(ωm·ω) dωm = ω·n for every ω (the
// projected areas of the facets add up to the macro-surface's), so in
// particular ∫ D(ωm)(ωm·n) dωm = 1.
TEST(SinusoidBrdf, NormalDistributionProjectsToTheMacroSurface) {
    bt::HemisphereQuadrature q;
    q.theta_cells = 120;
    q.phi_cells = 240;
    q.order = 4;
    for (const SinusoidParams& p : {Smiley(0.1), OneD(0.1, 0.1)}) {
        const SinusoidBrdf brdf(p);
        for (const Vec3& w : {Vec3{0, 0, 1}, Vec3{0.6, 0, 0.8}, Vec3{0, 0.6, 0.8},
                              Vec3{-0.5, 0.5, std::sqrt(0.5)}}) {
            const double integral = bt::IntegrateHemisphere(
                [&](const Vec3& m) { return brdf.D(m) * (m.x * w.x + m.y * w.y + m.z * w.z); }, q);
            EXPECT_NEAR(integral, w.z, 2e-3)
                << brdf.Describe() << " w=(" << w.x << ", " << w.y << ", " << w.z << ")";
        }
    }
}

const std::vector<Vec3>& IncidentDirections() {
    static const std::vector<Vec3> dirs = {bt::SphericalDirection(0.0, 0.0),
                                           bt::SphericalDirection(30.0 * kDeg, 90.0 * kDeg),
                                           bt::SphericalDirection(50.0 * kDeg, 200.0 * kDeg),
                                           bt::SphericalDirection(75.0 * kDeg, 300.0 * kDeg)};
    return dirs;
}

TEST(SinusoidBrdf, SampleMatchesPdf) {
    const std::vector<SinusoidBrdf> brdfs = {SinusoidBrdf(Smiley(0.1)),
                                             SinusoidBrdf(OneD(0.08, 0.15))};
    bt::ChiSquareOptions o;
    o.sample_count = 200000;
    o.test_count = static_cast<int>(brdfs.size() * IncidentDirections().size());
    for (const SinusoidBrdf& brdf : brdfs) {
        for (const Vec3& wi : IncidentDirections()) {
            const bt::ChiSquareResult r = bt::ChiSquareTest(brdf, wi, o);
            EXPECT_TRUE(r.passed) << r.message;
            EXPECT_LT(r.max_pdf_mismatch, 1e-9) << r.message;
            EXPECT_LT(r.max_weight_mismatch, 1e-9) << r.message;
        }
    }
}

// ∫ Pdf dω = 1 − P(lost), as RidgedBrdf.
TEST(SinusoidBrdf, PdfIntegratesToOneLessTheLostSamples) {
    const SinusoidBrdf brdf(Smiley(0.1));
    bt::HemisphereQuadrature q;
    q.theta_cells = 120;
    q.phi_cells = 240;
    q.order = 3;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    for (const Vec3& wi : IncidentDirections()) {
        const int n = 200000;
        int lost = 0;
        for (int i = 0; i < n; ++i) {
            lost += brdf.Sample(wi, {uniform(rng), uniform(rng), uniform(rng)}) ? 0 : 1;
        }
        const double p_lost = double(lost) / n;
        const double tol = 4.0 * std::sqrt(std::max(p_lost, 1.0 / n) / n) + 2e-3;
        EXPECT_NEAR(bt::IntegratePdf(brdf, wi, q), 1.0 - p_lost, tol) << "lost " << p_lost;
    }
}

// Energy: the directional albedo by quadrature of Eval·cos θo equals its
// expectation over facet normals drawn from D(ωm)(ωm·n) (SampleNormal, which
// the χ² test ties to the slope density): with ωo = reflect(ωi, ωm),
//   E = G1(ωi)/cos θi · E[(ωi·ωm)/(ωm·n) (F + ρd/π Ft²) G1(ωo); ωi·ωm > 0, ωo·n > 0],
// within 4 standard errors of the mean plus the quadrature's error. And
// E <= 1 with ρd = 1 (no energy made).
TEST(SinusoidBrdf, AlbedoMatchesTheFacetsExpectation) {
    SinusoidParams p = Smiley(0.1);
    p.rho_d = 1.0;
    const SinusoidBrdf brdf(p);
    bt::HemisphereQuadrature q;
    q.theta_cells = 120;
    q.phi_cells = 240;
    q.order = 4;
    std::mt19937_64 rng(29);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    for (const Vec3& wi : IncidentDirections()) {
        const int n = 400000;
        double sum = 0.0, sum2 = 0.0;
        for (int i = 0; i < n; ++i) {
            const Vec3 m = brdf.SampleNormal({uniform(rng), uniform(rng), 0.0});
            const double c = wi.x * m.x + wi.y * m.y + wi.z * m.z;
            double v = 0.0;
            if (c > 0.0) {
                const Vec3 wo{2 * c * m.x - wi.x, 2 * c * m.y - wi.y, 2 * c * m.z - wi.z};
                if (wo.z > 0.0) {
                    const double fr = spectral::FresnelDielectric(c, p.eta);
                    v = c / m.z * (fr + p.rho_d / kPi * (1 - fr) * (1 - fr)) * brdf.G1(wo);
                }
            }
            sum += v;
            sum2 += v * v;
        }
        const double g = brdf.G1(wi) / wi.z;
        const double mean = sum / n, sigma = std::sqrt((sum2 / n - mean * mean) / n);
        const double albedo = bt::Albedo(brdf, wi, q);
        EXPECT_NEAR(albedo, g * mean, g * 4.0 * sigma + 2e-3 * albedo) << "wi.z " << wi.z;
        EXPECT_LE(albedo, 1.0);
        EXPECT_GT(albedo, 0.05);
    }
}

// Eval against Sample, bin by bin: the slice by quadrature of Eval (D from
// the table, G, Fresnel, the Jacobian) against the slice by the model's own
// sampler (exact normals; its weights are Eval/Pdf, so D cancels and what is
// left is G, Fresnel and the Jacobian), which tests/brdf/simulated_test.cpp
// holds against bsdfgen. χ² over the bins with the sampler's standard errors
// (bins of fewer than 20 samples pooled), at a family-wise level of 1 %.
TEST(SinusoidBrdf, EvalAgreesWithItsSamplerBinByBin) {
    const SinusoidBrdf brdf(Smiley(0.05));
    const SliceGrid grid{33, 33};
    const std::vector<std::pair<double, double>> incidences = {{0, 0}, {30, 0}, {50, 90}};
    for (const auto& [theta_i, phi_i] : incidences) {
        SliceSpec spec;
        spec.theta_i_deg = theta_i;
        spec.phi_i_deg = phi_i;
        spec.supersample = 16;
        const std::vector<double> quadrature = EvaluateSlice(brdf, spec, grid);
        std::vector<double> sigma;
        const std::vector<double> sampled = SampleSlice(brdf, spec, grid, 1u << 21, 3, &sigma);
        double chi2 = 0.0, pooled_a = 0.0, pooled_b = 0.0, pooled_var = 0.0;
        int dof = 0;
        for (std::size_t k = 0; k < grid.bin_count(); ++k) {
            const double relative = sampled[k] > 0.0 ? sigma[k] / sampled[k] : 1.0;
            if (relative < 1.0 / std::sqrt(20.0)) {
                chi2 += (quadrature[k] - sampled[k]) * (quadrature[k] - sampled[k]) /
                        (sigma[k] * sigma[k]);
                ++dof;
            } else {
                pooled_a += quadrature[k];
                pooled_b += sampled[k];
                pooled_var += sigma[k] * sigma[k];
            }
        }
        if (pooled_var > 0.0) {
            chi2 += (pooled_a - pooled_b) * (pooled_a - pooled_b) / pooled_var;
            ++dof;
        }
        const double p = bt::ChiSquarePValue(chi2, dof);
        EXPECT_GE(p, bt::SidakLevel(0.01, static_cast<int>(incidences.size())))
            << "theta_i " << theta_i << ": chi2 " << chi2 << " dof " << dof;
        EXPECT_GT(dof, 100);
    }
}

// The model's tabulated G1 against the bisection of SinusoidG1_2D.
TEST(SinusoidBrdf, TabulatedMaskingMatchesAppendixB) {
    const SinusoidBrdf smiley(Smiley()), one_d(OneD(0.1, 0.1));
    double worst = 0.0;
    for (double theta = 0.0; theta < 89.9; theta += 0.7) {
        for (double phi = 0.0; phi < 360.0; phi += 13.0) {
            const Vec3 w = bt::SphericalDirection(theta * kDeg, phi * kDeg);
            const double expected = SinusoidG1_2D(w, 9.0, 150.0, 50.0);
            worst = std::max(worst, std::abs(smiley.G1(w) - expected));
            EXPECT_NEAR(smiley.G1(w), expected, 1e-5) << theta << " " << phi;
            EXPECT_NEAR(one_d.G1(w), SinusoidG1Projected(w, true, 4.0, 60.0), 1e-5)
                << theta << " " << phi;
        }
    }
    EXPECT_GT(worst, 0.0);  // the table is not the bisection itself
}

TEST(SinusoidBrdf, IsReciprocalAndNonNegative) {
    for (const SinusoidParams& p : {Smiley(0.0), Smiley(0.1), OneD(0.1, 0.2)}) {
        const SinusoidBrdf brdf(p);
        int nonzero = 0;
        for (double ti : {5.0, 30.0, 60.0, 80.0}) {
            for (double pi : {0.0, 80.0, 170.0, 260.0}) {
                for (double to : {10.0, 35.0, 55.0, 75.0}) {
                    for (double po : {20.0, 95.0, 190.0, 280.0}) {
                        const Vec3 wi = bt::SphericalDirection(ti * kDeg, pi * kDeg);
                        const Vec3 wo = bt::SphericalDirection(to * kDeg, po * kDeg);
                        const double a = brdf.Eval(wi, wo), b = brdf.Eval(wo, wi);
                        ASSERT_TRUE(std::isfinite(a));
                        ASSERT_GE(a, 0.0);
                        EXPECT_NEAR(a, b, 1e-12 * std::max(1.0, a));
                        nonzero += a > 1e-3 ? 1 : 0;
                    }
                }
            }
        }
        EXPECT_GT(nonzero, 20) << brdf.Describe();
        EXPECT_EQ(brdf.Eval({0, 0, 1}, {0.6, 0.0, -0.8}), 0.0);
    }
}

void ExpectBrdfRejected(const SinusoidParams& p, const std::string& needle) {
    try {
        SinusoidBrdf brdf(p);
        ADD_FAILURE() << needle << ": no exception";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
}

TEST(SinusoidBrdf, ValidatesParameters) {
    EXPECT_NO_THROW(SinusoidBrdf{Smiley()});
    SinusoidParams p = Smiley();
    p.amplitude_um = 0.0;
    ExpectBrdfRejected(p, "amplitude_um = 0 is outside the allowed range (0, inf)");
    p = Smiley();
    p.wavelength_v_um = -1.0;
    ExpectBrdfRejected(p, "wavelength_v_um = -1");
    p = Smiley();
    p.alpha_u = 0.1;
    ExpectBrdfRejected(p, "conflict");
    p = Smiley(-0.1);
    ExpectBrdfRejected(p, "alpha_u = -0.1");
    ExpectBrdfRejected(OneD(0.0, 0.0), "needs roughness");
    ExpectBrdfRejected(Smiley(1e-4), "slope table");
    p = Smiley();
    p.rho_d = 1.5;
    ExpectBrdfRejected(p, "rho_d = 1.5");
    p = Smiley();
    p.eta = 0.0;
    ExpectBrdfRejected(p, "eta = 0");
    EXPECT_EQ(ParseSinusoidProfile("1d"), SinusoidProfile::kOneD);
    EXPECT_THROW(ParseSinusoidProfile("2d"), InvalidArgument);
}

}  // namespace
}  // namespace microscatter::brdf
