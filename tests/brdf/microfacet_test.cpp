// Tests of libs/brdf/microfacet.cpp: χ² of every sampler against its pdf,
// ∫ pdf = 1 − lost mass, D normalisation, Smith Λ against the projected-area
// identity and closed forms, reciprocity, non-negativity, white furnace.
#include "microscatter/brdf/microfacet.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "brdf_test_util.h"
#include "microscatter/core/error.h"
#include "microscatter/spectral/fresnel.h"
#include "microscatter/spectral/ior.h"

namespace microscatter::brdf {
namespace {

namespace bt = test_util;
using bt::kPi;

constexpr double kDeg = kPi / 180.0;

struct Alphas {
    double u, v;
};
const MicrofacetModel kModels[] = {MicrofacetModel::kBeckmann, MicrofacetModel::kGgx};
const Alphas kAlphas[] = {{0.2, 0.2}, {0.6, 0.6}, {0.15, 0.5}};
const double kThetaDeg[] = {0.0, 30.0, 60.0, 80.0};
// φi off the anisotropy axes, so that a swapped alpha_u/alpha_v shows.
constexpr double kPhiI = 0.7;

Vec3 Incident(double theta_deg) { return bt::SphericalDirection(theta_deg * kDeg, kPhiI); }

double Dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// Uniform directions on the sphere (fixed seed), some in the lower hemisphere.
std::vector<Vec3> RandomDirections(int n, std::uint64_t seed, bool upper_only) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Vec3> out;
    while (static_cast<int>(out.size()) < n) {
        const double z = upper_only ? u(rng) : 2.0 * u(rng) - 1.0;
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z)), phi = 2.0 * kPi * u(rng);
        if (upper_only && z <= 1e-6) continue;
        out.push_back({r * std::cos(phi), r * std::sin(phi), z});
    }
    return out;
}

TEST(ChiSquare, IncompleteGammaMatchesTables) {
    // 95th percentiles of χ²(k) (NIST/SEMATECH e-Handbook, Table 1.3.6.7.4).
    EXPECT_NEAR(bt::ChiSquarePValue(3.841458820694124, 1), 0.05, 1e-9);
    EXPECT_NEAR(bt::ChiSquarePValue(18.307038053275146, 10), 0.05, 1e-9);
    EXPECT_NEAR(bt::ChiSquarePValue(124.34211340400407, 100), 0.05, 1e-9);
    EXPECT_NEAR(bt::RegularizedGammaQ(1.0, 2.5), std::exp(-2.5), 1e-13);
    // Integer a: Q(n, x) = exp(−x) Σ_{k<n} x^k/k! (Poisson tail); these take the
    // series branch (x < a + 1), the tables above the continued fraction.
    for (const auto& [n, x] : {std::pair{3, 1.5}, std::pair{10, 5.0}, std::pair{40, 30.0}}) {
        double term = 1.0, sum = 0.0;
        for (int k = 0; k < n; ++k) {
            sum += term;
            term *= x / (k + 1);
        }
        EXPECT_NEAR(bt::RegularizedGammaQ(n, x), std::exp(-x) * sum, 1e-13) << n << " " << x;
    }
    EXPECT_NEAR(bt::SidakLevel(0.01, 24), 1.0 - std::pow(0.99, 1.0 / 24.0), 1e-15);
}

// pbrt-v4 bsdfs_test.cpp style: one fixed seed per configuration, Šidák over
// all of them, so a correct sampler fails with probability 1% in total.
TEST(MicrofacetSampling, ChiSquareAgainstPdf) {
    const int configurations = 2 * 3 * 4;
    int index = 0;
    for (MicrofacetModel model : kModels) {
        for (const Alphas& a : kAlphas) {
            const MicrofacetBrdf brdf(MicrofacetDistribution(model, a.u, a.v),
                                      SmithMasking::kHeightCorrelated);
            for (double theta_deg : kThetaDeg) {
                bt::ChiSquareOptions options;
                options.test_count = configurations;
                options.seed = 1000 + static_cast<std::uint64_t>(index++);
                const bt::ChiSquareResult r = bt::ChiSquareTest(brdf, Incident(theta_deg), options);
                EXPECT_TRUE(r.passed) << r.message;
                EXPECT_LT(r.max_pdf_mismatch, 1e-9) << r.message;
                EXPECT_LT(r.max_weight_mismatch, 1e-9) << r.message;
            }
        }
    }
}

// ∫ Pdf dωo over the upper hemisphere equals the fraction of samples that are
// not lost below the horizon (binomial error, 5σ), and is 1 where nothing can
// be lost to quadrature accuracy. The lost mass is up to a few per cent for
// rough surfaces at 80°: mirrored normals that point below the horizon.
TEST(MicrofacetSampling, PdfIntegratesToOneMinusLostMass) {
    for (MicrofacetModel model : kModels) {
        for (const Alphas& a : kAlphas) {
            const MicrofacetBrdf brdf(MicrofacetDistribution(model, a.u, a.v),
                                      SmithMasking::kHeightCorrelated);
            for (double theta_deg : kThetaDeg) {
                const Vec3 wi = Incident(theta_deg);
                const double integral = bt::IntegratePdf(brdf, wi);
                std::mt19937_64 rng(77);
                std::uniform_real_distribution<double> u(0.0, 1.0);
                const int n = 200000;
                int kept = 0;
                for (int s = 0; s < n; ++s)
                    kept += brdf.Sample(wi, {u(rng), u(rng), u(rng)}) ? 1 : 0;
                const double p = static_cast<double>(kept) / n;
                const double sigma = std::sqrt(std::max(p * (1.0 - p), 1.0 / n) / n);
                SCOPED_TRACE(brdf.Describe() + " theta_i=" + std::to_string(theta_deg));
                EXPECT_LE(integral, 1.0 + 1e-4);
                EXPECT_NEAR(integral, p, 5.0 * sigma + 1e-4);
                if (theta_deg == 0.0 && a.u == a.v) {
                    // At normal incidence m is drawn from D cos θm for both
                    // models and lost when θm > 45°: P(tan² θm > 1) is
                    // α²/(1 + α²) for GGX, exp(−1/α²) for Beckmann.
                    const double alpha2 = a.u * a.u;
                    const double lost = model == MicrofacetModel::kGgx ? alpha2 / (1.0 + alpha2)
                                                                       : std::exp(-1.0 / alpha2);
                    EXPECT_NEAR(integral, 1.0 - lost, 1e-5);
                }
            }
        }
    }
}

// Both samplers draw visible normals: no sample is lost to a normal facing
// away from wi, only to mirror directions below the horizon. At α = 0.6,
// θi = 80° that is 1.9 % of the samples for Beckmann (D·cos θm sampling lost
// 43 % there); the lost mass equals 1 − ∫ Pdf, and Pdf is G1(wi) D(h)/(4 cos θi).
TEST(MicrofacetSampling, BeckmannDrawsVisibleNormals) {
    const MicrofacetDistribution d(MicrofacetModel::kBeckmann, 0.6, 0.6);
    const MicrofacetBrdf brdf(d, SmithMasking::kHeightCorrelated);
    const Vec3 wi = Incident(80.0);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const int n = 200000;
    int lost = 0, back_facing = 0;
    for (int s = 0; s < n; ++s) {
        const Vec3 m = d.SampleNormal(wi, {u(rng), u(rng)});
        back_facing += m.x * wi.x + m.y * wi.y + m.z * wi.z <= 0.0 ? 1 : 0;
        lost += brdf.Sample(wi, {u(rng), u(rng), 0.5}) ? 0 : 1;
    }
    EXPECT_EQ(back_facing, 0);
    const double p_lost = double(lost) / n;
    const double sigma = std::sqrt(p_lost * (1.0 - p_lost) / n);
    EXPECT_NEAR(p_lost, 1.0 - bt::IntegratePdf(brdf, wi), 5.0 * sigma + 1e-4);
    EXPECT_LT(p_lost, 0.05);
    const Vec3 wo = Incident(35.0);
    const Vec3 s{wi.x + wo.x, wi.y + wo.y, wi.z + wo.z};
    const double len = std::sqrt(s.x * s.x + s.y * s.y + s.z * s.z);
    const Vec3 h{s.x / len, s.y / len, s.z / len};
    EXPECT_NEAR(brdf.Pdf(wi, wo), d.G1(wi) * d.D(h) / (4.0 * wi.z), 1e-12 * brdf.Pdf(wi, wo));
}

// ∫ D(m) cos θm dm = 1 (Heitz 2014, Eq 4).
TEST(MicrofacetDistribution, ProjectedAreaIsOne) {
    const Alphas alphas[] = {{0.1, 0.1}, {0.3, 0.3}, {1.0, 1.0}, {0.1, 0.4}, {0.8, 0.25}};
    for (MicrofacetModel model : kModels) {
        for (const Alphas& a : alphas) {
            const MicrofacetDistribution d(model, a.u, a.v);
            const double integral =
                bt::IntegrateHemisphere([&](const Vec3& m) { return d.D(m) * m.z; });
            EXPECT_NEAR(integral, 1.0, 1e-5) << ToString(model) << " " << a.u << " " << a.v;
        }
    }
}

// Smith Λ is the one that makes the visible projected area equal cos θ:
// ∫ max(0, ω·m) D(m) dm = cos θ (1 + Λ(ω)) (Heitz 2014, Eqs 2 and 43).
TEST(MicrofacetDistribution, SmithLambdaMatchesProjectedArea) {
    const Alphas alphas[] = {{0.3, 0.3}, {1.0, 1.0}, {0.15, 0.6}};
    const double thetas_deg[] = {20.0, 60.0, 85.0};
    for (MicrofacetModel model : kModels) {
        for (const Alphas& a : alphas) {
            const MicrofacetDistribution d(model, a.u, a.v);
            for (double theta_deg : thetas_deg) {
                const Vec3 w = Incident(theta_deg);
                const double area = bt::IntegrateHemisphere(
                    [&](const Vec3& m) { return std::max(0.0, Dot(w, m)) * d.D(m); });
                EXPECT_NEAR(area, w.z * (1.0 + d.Lambda(w)), 2e-5 * (1.0 + d.Lambda(w)))
                    << ToString(model) << " " << a.u << " " << a.v << " " << theta_deg;
                // The visible-normal density is then normalised.
                const double visible =
                    bt::IntegrateHemisphere([&](const Vec3& m) { return d.VisibleD(w, m); });
                EXPECT_NEAR(visible, 1.0, 2e-5);
            }
        }
    }
}

// GGX: G1 = 2 / (1 + sqrt(1 + α² tan² θ)) (Walter et al. 2007, Eq 34), with
// α² = α_u² cos² φ + α_v² sin² φ. Beckmann at a = 1/(α tan θ) = 1:
// Λ = (erf(1) − 1)/2 + e⁻¹/(2√π).
TEST(MicrofacetDistribution, SmithG1ClosedForms) {
    const MicrofacetDistribution ggx(MicrofacetModel::kGgx, 0.3, 0.7);
    for (double theta_deg : {10.0, 45.0, 70.0, 89.0}) {
        const Vec3 w = Incident(theta_deg);
        const double c = std::cos(kPhiI), s = std::sin(kPhiI);
        const double alpha2 = 0.09 * c * c + 0.49 * s * s;
        const double tan2 = std::pow(std::tan(theta_deg * kDeg), 2);
        EXPECT_NEAR(ggx.G1(w), 2.0 / (1.0 + std::sqrt(1.0 + alpha2 * tan2)), 1e-12);
    }
    const double alpha = 0.5;
    const MicrofacetDistribution beckmann(MicrofacetModel::kBeckmann, alpha, alpha);
    const double theta = std::atan(1.0 / alpha);  // a = 1
    const double expected = 0.5 * (std::erf(1.0) - 1.0) + std::exp(-1.0) / (2.0 * std::sqrt(kPi));
    EXPECT_NEAR(beckmann.Lambda(bt::SphericalDirection(theta, 0.3)), expected, 1e-11);
    // Over the whole range, against the exact erfc form (Heitz 2014, Eq 72),
    // which the library replaces by a table for speed.
    for (double a = 0.01; a < 8.0; a *= 1.01) {
        const double exact = 0.5 * (std::exp(-a * a) / (a * std::sqrt(kPi)) - std::erfc(a));
        const Vec3 w = bt::SphericalDirection(std::atan(1.0 / (alpha * a)), 1.1);
        ASSERT_NEAR(beckmann.Lambda(w), exact, 1e-10 * (1.0 + exact)) << "a=" << a;
    }
    EXPECT_DOUBLE_EQ(beckmann.G1({0.0, 0.0, 1.0}), 1.0);
    EXPECT_DOUBLE_EQ(ggx.G1({0.0, 0.0, 1.0}), 1.0);
}

// 1/(1 + Λi + Λo) >= 1/((1 + Λi)(1 + Λo)): the separable form counts the
// correlated masking and shadowing twice (Heitz 2014, §6.2); equal when one
// direction is the normal.
TEST(MicrofacetDistribution, HeightCorrelatedAtLeastSeparable) {
    const auto dirs = RandomDirections(2000, 5, true);
    for (MicrofacetModel model : kModels) {
        const MicrofacetDistribution d(model, 0.4, 0.2);
        for (std::size_t k = 0; k + 1 < dirs.size(); k += 2) {
            const double sep = d.G2(dirs[k], dirs[k + 1], SmithMasking::kSeparable);
            const double cor = d.G2(dirs[k], dirs[k + 1], SmithMasking::kHeightCorrelated);
            EXPECT_GE(cor, sep);
            EXPECT_LE(cor, 1.0);
        }
        const Vec3 n{0.0, 0.0, 1.0};
        EXPECT_DOUBLE_EQ(d.G2(n, dirs[0], SmithMasking::kSeparable),
                         d.G2(n, dirs[0], SmithMasking::kHeightCorrelated));
    }
}

std::vector<MicrofacetFresnel> AllFresnels() {
    return {MicrofacetFresnel::None(), MicrofacetFresnel::Dielectric(1.5),
            MicrofacetFresnel::Conductor({0.2, 3.0}),
            MicrofacetFresnel::FromIor(std::make_shared<spectral::TabulatedIor>(
                spectral::MetalIor(spectral::Metal::kGold)))};
}

TEST(MicrofacetBrdf, ReciprocalAndNonNegative) {
    const auto upper = RandomDirections(400, 11, true);
    const auto any = RandomDirections(400, 12, false);
    for (MicrofacetModel model : kModels) {
        for (SmithMasking masking : {SmithMasking::kSeparable, SmithMasking::kHeightCorrelated}) {
            for (const MicrofacetFresnel& fresnel : AllFresnels()) {
                const MicrofacetBrdf brdf(MicrofacetDistribution(model, 0.25, 0.6), masking,
                                          fresnel);
                SCOPED_TRACE(brdf.Describe());
                for (std::size_t k = 0; k + 1 < upper.size(); k += 2) {
                    const double ab = brdf.Eval(upper[k], upper[k + 1], 600.0);
                    const double ba = brdf.Eval(upper[k + 1], upper[k], 600.0);
                    ASSERT_NEAR(ab, ba, 1e-12 * std::max(1.0, ab));
                }
                for (std::size_t k = 0; k + 1 < any.size(); k += 2) {
                    const Vec3 &wi = any[k], &wo = any[k + 1];
                    const double f = brdf.Eval(wi, wo, 600.0), p = brdf.Pdf(wi, wo);
                    ASSERT_TRUE(std::isfinite(f) && f >= 0.0);
                    ASSERT_TRUE(std::isfinite(p) && p >= 0.0);
                    if (wi.z <= 0.0 || wo.z <= 0.0) {
                        ASSERT_EQ(f, 0.0);
                        ASSERT_EQ(p, 0.0);
                    } else {
                        ASSERT_GT(f, 0.0);
                        ASSERT_GT(p, 0.0);
                    }
                }
            }
        }
    }
}

// F = 1: ∫ f cos θo dωo <= 1 (single scattering of a non-absorbing surface),
// by quadrature and by the mean sample weight (independent of Eval's
// quadrature: it checks Sample's weight too). Nearly 1 for a smooth surface,
// where multiple scattering is negligible (here >= 0.9927 up to 60°; at 80°
// 0.9935 Beckmann, 0.952 GGX, whose long tail loses more). For α = 1 the
// albedo is far below 1 (0.31–0.67 GGX, 0.46–0.92 Beckmann, rising with θi:
// fewer visible normals mirror below the horizon at grazing incidence); the exact GGX value at
// normal incidence is checked in GgxAlphaOneAlbedoClosedForm.
TEST(MicrofacetBrdf, WhiteFurnace) {
    for (MicrofacetModel model : kModels) {
        for (SmithMasking masking : {SmithMasking::kSeparable, SmithMasking::kHeightCorrelated}) {
            for (const Alphas a : {Alphas{0.05, 0.05}, Alphas{0.3, 0.1}, Alphas{1.0, 1.0}}) {
                const MicrofacetBrdf brdf(MicrofacetDistribution(model, a.u, a.v), masking);
                for (double theta_deg : {0.0, 30.0, 60.0, 80.0}) {
                    const Vec3 wi = Incident(theta_deg);
                    const double albedo = bt::Albedo(brdf, wi);
                    std::mt19937_64 rng(99);
                    std::uniform_real_distribution<double> u(0.0, 1.0);
                    const int n = 100000;
                    double sum = 0.0, sum2 = 0.0;
                    for (int s = 0; s < n; ++s) {
                        const auto sample = brdf.Sample(wi, {u(rng), u(rng), u(rng)});
                        const double w = sample ? sample->weight : 0.0;
                        sum += w;
                        sum2 += w * w;
                    }
                    const double mean = sum / n;
                    const double sigma = std::sqrt(std::max(sum2 / n - mean * mean, 0.0) / n);
                    SCOPED_TRACE(brdf.Describe() + " theta_i=" + std::to_string(theta_deg));
                    EXPECT_LE(albedo, 1.0 + 1e-4);
                    EXPECT_NEAR(mean, albedo, 5.0 * sigma + 1e-4);
                    if (a.u == 0.05 && theta_deg <= 60.0) {
                        EXPECT_GT(albedo, 0.99);
                    }
                }
            }
        }
    }
}

// GGX with α = 1 has D = 1/π (uniform normals) and, at normal incidence,
// f = 1/(2π(1 + cos θo)) for either G2, so the albedo is ∫₀¹ μ/(1+μ) dμ = 1 − ln 2.
TEST(MicrofacetBrdf, GgxAlphaOneAlbedoClosedForm) {
    for (SmithMasking masking : {SmithMasking::kSeparable, SmithMasking::kHeightCorrelated}) {
        const MicrofacetBrdf brdf(MicrofacetDistribution(MicrofacetModel::kGgx, 1.0, 1.0), masking);
        EXPECT_NEAR(bt::Albedo(brdf, {0.0, 0.0, 1.0}), 1.0 - std::log(2.0), 1e-6);
    }
}

TEST(MicrofacetBrdf, FresnelChoices) {
    const MicrofacetDistribution d(MicrofacetModel::kGgx, 0.3, 0.3);
    const MicrofacetBrdf plain(d, SmithMasking::kHeightCorrelated);
    const MicrofacetBrdf glass(d, SmithMasking::kHeightCorrelated,
                               MicrofacetFresnel::Dielectric(1.5));
    const MicrofacetBrdf lossless_conductor(d, SmithMasking::kHeightCorrelated,
                                            MicrofacetFresnel::Conductor({1.5, 0.0}));
    const MicrofacetBrdf ior_model(
        d, SmithMasking::kHeightCorrelated,
        MicrofacetFresnel::FromIor(std::make_shared<spectral::ConstantIor>(1.5)));
    const auto dirs = RandomDirections(200, 21, true);
    for (std::size_t k = 0; k + 1 < dirs.size(); k += 2) {
        const Vec3 &wi = dirs[k], &wo = dirs[k + 1];
        const Vec3 s{wi.x + wo.x, wi.y + wo.y, wi.z + wo.z};
        const double cos_h = Dot(wi, s) / std::sqrt(Dot(s, s));
        const double f = plain.Eval(wi, wo);
        EXPECT_NEAR(glass.Eval(wi, wo), f * spectral::FresnelDielectric(cos_h, 1.5), 1e-12 * f);
        EXPECT_NEAR(lossless_conductor.Eval(wi, wo), glass.Eval(wi, wo), 1e-9 * f);
        EXPECT_NEAR(ior_model.Eval(wi, wo), glass.Eval(wi, wo), 1e-12 * f);
    }
    EXPECT_NE(glass.Describe().find("dielectric(eta=1.5)"), std::string::npos) << glass.Describe();
}

TEST(MicrofacetValidation, RejectsBadParameters) {
    const double bad[] = {0.0, -0.1, std::nan(""), INFINITY};
    for (double v : bad) {
        EXPECT_THROW(MicrofacetDistribution(MicrofacetModel::kGgx, v, 0.1), InvalidArgument);
        EXPECT_THROW(MicrofacetDistribution(MicrofacetModel::kBeckmann, 0.1, v), InvalidArgument);
    }
    try {
        MicrofacetDistribution(MicrofacetModel::kGgx, 0.2, -0.5);
        FAIL() << "no exception";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("alpha_v = -0.5"), std::string::npos) << e.what();
    }
    EXPECT_THROW(MicrofacetFresnel::Dielectric(0.0), InvalidArgument);
    EXPECT_THROW(MicrofacetFresnel::Dielectric(std::nan("")), InvalidArgument);
    EXPECT_THROW(MicrofacetFresnel::Conductor({0.2, -1.0}), InvalidArgument);
    EXPECT_THROW(MicrofacetFresnel::FromIor(nullptr), InvalidArgument);
    const MicrofacetBrdf brdf(MicrofacetDistribution(MicrofacetModel::kGgx, 0.1, 0.2),
                              SmithMasking::kSeparable);
    EXPECT_EQ(brdf.Describe(), "ggx(alpha_u=0.1, alpha_v=0.2, masking=separable, fresnel=none)");
}

}  // namespace
}  // namespace microscatter::brdf
