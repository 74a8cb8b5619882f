// TabulatedBsdf: Eval reproduces and interpolates the bins by the rules of
// docs/formats/bsdf.md; Sample draws from the density Pdf reports (χ² test
// against Pdf integrated over cells, ∫ Pdf dω = 1 by quadrature) and its
// weight is f·|cos θo|/pdf.
#include "microscatter/bsdf/tabulated.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "microscatter/core/error.h"

namespace microscatter::bsdf {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Bin centres in direction cosines, as directions.h defines them (column i,
// row j, row 0 at y = +1).
double CentreX(const OutgoingGrid& g, int i) { return -1.0 + (2.0 * i + 1.0) / g.width; }
double CentreY(const OutgoingGrid& g, int j) { return 1.0 - (2.0 * j + 1.0) / g.height; }

Direction FromXy(double x, double y, bool lower) {
    const double z = std::sqrt(std::max(0.0, 1.0 - x * x - y * y));
    return {x, y, lower ? -z : z};
}

Direction FromAngles(double theta_deg, double phi_deg, bool below = false) {
    const double t = theta_deg * kPi / 180.0, p = phi_deg * kPi / 180.0;
    return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p),
            below ? -std::cos(t) : std::cos(t)};
}

Direction RotateZ(const Direction& d, double deg) {
    const double a = deg * kPi / 180.0;
    return {std::cos(a) * d.x - std::sin(a) * d.y, std::sin(a) * d.x + std::cos(a) * d.y, d.z};
}

// value(hemisphere, x, y, incident index, wavelength index) at each bin centre.
using BinFunction = std::function<double(int, double, double, std::size_t, std::size_t)>;

BsdfTable MakeTable(int width, int height, std::vector<IncidentDirection> incident,
                    std::vector<double> wavelengths, const BinFunction& value) {
    BsdfTable t;
    t.grid.width = width;
    t.grid.height = height;
    t.incident = std::move(incident);
    t.wavelengths_nm = std::move(wavelengths);
    t.metadata.achromatic = t.wavelengths_nm.size() == 1;
    for (std::size_t k = 0; k < t.incident.size(); ++k) {
        for (std::size_t w = 0; w < t.wavelengths_nm.size(); ++w) {
            Slice s;
            s.incident = t.incident[k];
            s.wavelength_nm = t.wavelengths_nm[w];
            s.direct.assign(t.grid.bin_count(), 0.0f);
            s.indirect.assign(t.grid.bin_count(), 0.0f);
            s.standard_error.assign(t.grid.bin_count(), 0.0f);
            for (int h = 0; h < 2; ++h) {
                for (int j = 0; j < height; ++j) {
                    for (int i = 0; i < width; ++i) {
                        const std::size_t bin =
                            static_cast<std::size_t>(h) * t.grid.bins_per_hemisphere() +
                            static_cast<std::size_t>(j) * width + i;
                        const double v = value(h, CentreX(t.grid, i), CentreY(t.grid, j), k, w);
                        // Split between the terms to check that Eval adds them.
                        s.direct[bin] = static_cast<float>(0.75 * v);
                        s.indirect[bin] = static_cast<float>(v - double(s.direct[bin]));
                    }
                }
            }
            t.slices.push_back(std::move(s));
        }
    }
    return t;
}

const Direction kNormal{0.0, 0.0, 1.0};

TEST(TabulatedBsdf, EvalAtBinCentresIsTheBin) {
    const BsdfTable table =
        MakeTable(8, 6, {IncidentDirection{}}, {550.0},
                  [](int h, double x, double y, std::size_t, std::size_t) {
                      return 1.0 + 3.0 * h + std::sin(5 * x) * std::cos(3 * y) + x * x;
                  });
    const TabulatedBsdf bsdf(table);
    int checked = 0;
    for (int h = 0; h < 2; ++h) {
        for (int j = 0; j < 6; ++j) {
            for (int i = 0; i < 8; ++i) {
                const double x = CentreX(table.grid, i), y = CentreY(table.grid, j);
                if (x * x + y * y >= 1.0) continue;
                const std::size_t bin = h * table.grid.bins_per_hemisphere() + j * 8 + i;
                EXPECT_NEAR(bsdf.Eval(kNormal, FromXy(x, y, h == 1), 550.0),
                            table.slices[0].Value(bin), 1e-9)
                    << "bin " << bin;
                ++checked;
            }
        }
    }
    EXPECT_GT(checked, 40);
}

TEST(TabulatedBsdf, EvalIsBilinearBetweenCentres) {
    // A linear function of the centres is reproduced exactly between them.
    const BsdfTable table = MakeTable(10, 7, {IncidentDirection{}}, {550.0},
                                      [](int h, double x, double y, std::size_t, std::size_t) {
                                          return h == 0 ? 4.0 + 1.5 * x - 2.0 * y : 2.0 + x * 0.5;
                                      });
    const TabulatedBsdf bsdf(table);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> xs(-0.9, 0.9), ys(-1.0 + 1.0 / 7, 1.0 - 1.0 / 7);
    for (int n = 0; n < 200; ++n) {
        const double x = xs(rng), y = ys(rng);
        if (x * x + y * y >= 1.0) continue;
        EXPECT_NEAR(bsdf.Eval(kNormal, FromXy(x, y, false), 550.0), 4.0 + 1.5 * x - 2.0 * y, 1e-5);
        EXPECT_NEAR(bsdf.Eval(kNormal, FromXy(x, y, true), 550.0), 2.0 + 0.5 * x, 1e-5);
    }
    // And the midpoint of two centres is their mean, for any values.
    const BsdfTable bumpy = MakeTable(4, 4, {IncidentDirection{}}, {550.0},
                                      [](int, double x, double y, std::size_t, std::size_t) {
                                          return x > 0 ? (y > 0 ? 8.0 : 2.0) : (y > 0 ? 1.0 : 0.5);
                                      });
    EXPECT_NEAR(TabulatedBsdf(bumpy).Eval(kNormal, FromXy(0.0, 0.25, false), 550.0), 4.5, 1e-6);
    EXPECT_NEAR(TabulatedBsdf(bumpy).Eval(kNormal, FromXy(0.0, 0.0, false), 550.0), 2.875, 1e-6);
}

TEST(TabulatedBsdf, WavelengthIsLinearAndClamped) {
    const double level[3] = {1.0, 2.0, 4.0};
    const BsdfTable table =
        MakeTable(4, 4, {IncidentDirection{}}, {400.0, 500.0, 700.0},
                  [&](int, double, double, std::size_t, std::size_t w) { return level[w]; });
    const TabulatedBsdf bsdf(table);
    const Direction wo = FromXy(0.1, 0.2, false);
    EXPECT_NEAR(bsdf.Eval(kNormal, wo, 400.0), 1.0, 1e-6);
    EXPECT_NEAR(bsdf.Eval(kNormal, wo, 450.0), 1.5, 1e-6);
    EXPECT_NEAR(bsdf.Eval(kNormal, wo, 600.0), 3.0, 1e-6);
    EXPECT_NEAR(bsdf.Eval(kNormal, wo, 300.0), 1.0, 1e-6);
    EXPECT_NEAR(bsdf.Eval(kNormal, wo, 900.0), 4.0, 1e-6);

    BsdfTable achromatic =
        MakeTable(4, 4, {IncidentDirection{}}, {550.0},
                  [](int, double, double, std::size_t, std::size_t) { return 3.0; });
    const TabulatedBsdf grey(achromatic);
    EXPECT_NEAR(grey.Eval(kNormal, wo, 380.0), 3.0, 1e-6);
    EXPECT_NEAR(grey.Eval(kNormal, wo, 780.0), 3.0, 1e-6);
}

TEST(TabulatedBsdf, NormalisationIsAppliedUnlessAskedNotTo) {
    BsdfTable table = MakeTable(4, 4, {IncidentDirection{}}, {550.0},
                                [](int, double, double, std::size_t, std::size_t) { return 3.0; });
    table.slices[0].normalisation_factor = 0.5;
    const Direction wo = FromXy(0.1, 0.2, false);
    EXPECT_NEAR(TabulatedBsdf(table).Eval(kNormal, wo, 550.0), 1.5, 1e-6);
    EXPECT_NEAR(TabulatedBsdf(table, false).Eval(kNormal, wo, 550.0), 3.0, 1e-6);
}

TEST(TabulatedBsdf, SingleAzimuthIsLinearInThetaAndRotatesWo) {
    const double level[3] = {1.0, 2.0, 4.0};
    // Slice k: level[k] + x (not rotationally symmetric, so rotation shows).
    const BsdfTable table = MakeTable(
        16, 16,
        {IncidentDirection{0.0, 0.0, false}, IncidentDirection{30.0, 0.0, false},
         IncidentDirection{60.0, 0.0, false}},
        {550.0}, [&](int, double x, double, std::size_t k, std::size_t) { return level[k] + x; });
    const TabulatedBsdf bsdf(table);
    EXPECT_EQ(bsdf.layout(false), TabulatedBsdf::IncidentLayout::kSinglePhi);
    EXPECT_EQ(bsdf.layout(true), TabulatedBsdf::IncidentLayout::kNone);
    const Direction wo = FromXy(0.25, -0.125, false);  // between centres: exact for linear
    EXPECT_NEAR(bsdf.Eval(FromAngles(15.0, 0.0), wo, 550.0), 1.5 + 0.25, 1e-6);
    EXPECT_NEAR(bsdf.Eval(FromAngles(45.0, 0.0), wo, 550.0), 3.0 + 0.25, 1e-6);
    EXPECT_NEAR(bsdf.Eval(FromAngles(80.0, 0.0), wo, 550.0), 4.0 + 0.25, 1e-6);  // clamped
    // Light from φ = 90°: wo is turned by -90° into the table's frame, so
    // its y becomes the table's -x... (x, y) → (y, -x).
    EXPECT_NEAR(bsdf.Eval(FromAngles(30.0, 90.0), wo, 550.0), 2.0 + (-0.125), 1e-6);
    // Isotropy: turning wi and wo together changes nothing.
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> angle(0.0, 360.0), theta(0.0, 70.0);
    for (int n = 0; n < 50; ++n) {
        const double phi = angle(rng), th = theta(rng);
        const Direction w = FromXy(0.3, 0.2, n % 2 == 1);
        EXPECT_NEAR(bsdf.Eval(FromAngles(th, phi), RotateZ(w, phi), 550.0),
                    bsdf.Eval(FromAngles(th, 0.0), w, 550.0), 1e-9);
    }
    // Light from below: no slice.
    EXPECT_EQ(bsdf.Eval(FromAngles(30.0, 0.0, true), wo, 550.0), 0.0);
    EXPECT_FALSE(bsdf.Sample(FromAngles(30.0, 0.0, true), 550.0, {0.5, 0.5, 0.5}).has_value());
    EXPECT_EQ(bsdf.Pdf(FromAngles(30.0, 0.0, true), wo, 550.0), 0.0);
}

TEST(TabulatedBsdf, GridIsBilinearInThetaAndPeriodicPhi) {
    std::vector<IncidentDirection> incident;
    for (double th : {20.0, 50.0}) {
        for (double ph : {0.0, 90.0, 180.0, 270.0}) incident.push_back({th, ph, true});
    }
    const BsdfTable table =
        MakeTable(4, 4, incident, {550.0}, [&](int, double, double, std::size_t k, std::size_t) {
            return 1.0 + incident[k].theta_deg / 10.0 + incident[k].phi_deg / 90.0;
        });
    const TabulatedBsdf bsdf(table);
    EXPECT_EQ(bsdf.layout(true), TabulatedBsdf::IncidentLayout::kGrid);
    const Direction wo = FromXy(0.1, 0.1, true);
    EXPECT_NEAR(bsdf.Eval(FromAngles(35.0, 45.0, true), wo, 550.0), 1.0 + 3.5 + 0.5, 1e-9);
    EXPECT_NEAR(bsdf.Eval(FromAngles(20.0, 120.0, true), wo, 550.0), 1.0 + 2.0 + 4.0 / 3.0, 1e-9);
    // Between φ = 270° (3) and φ = 0° (0), across the seam.
    EXPECT_NEAR(bsdf.Eval(FromAngles(50.0, 315.0, true), wo, 550.0), 1.0 + 5.0 + 1.5, 1e-9);
    EXPECT_NEAR(bsdf.Eval(FromAngles(50.0, 337.5, true), wo, 550.0), 1.0 + 5.0 + 0.75, 1e-9);
    // θ clamped.
    EXPECT_NEAR(bsdf.Eval(FromAngles(5.0, 90.0, true), wo, 550.0), 1.0 + 2.0 + 1.0, 1e-9);

    // One normal-incidence direction stands for the whole θ = 0 row.
    const std::vector<IncidentDirection> with_normal = {
        {0.0, 0.0, false}, {40.0, 0.0, false}, {40.0, 180.0, false}};
    EXPECT_EQ(TabulatedBsdf(MakeTable(2, 2, with_normal, {550.0},
                                      [](int, double, double, std::size_t k, std::size_t) {
                                          return double(k);
                                      }))
                  .layout(false),
              TabulatedBsdf::IncidentLayout::kGrid);
}

TEST(TabulatedBsdf, ScatteredDirectionsUseTheNearest) {
    const std::vector<IncidentDirection> incident = {
        {10.0, 0.0, false}, {50.0, 120.0, false}, {70.0, 250.0, false}, {40.0, 30.0, false}};
    const BsdfTable table =
        MakeTable(4, 4, incident, {550.0},
                  [](int, double, double, std::size_t k, std::size_t) { return 1.0 + double(k); });
    const TabulatedBsdf bsdf(table);
    EXPECT_EQ(bsdf.layout(false), TabulatedBsdf::IncidentLayout::kScattered);
    const Direction wo = FromXy(0.1, 0.1, false);
    EXPECT_NEAR(bsdf.Eval(FromAngles(48.0, 118.0), wo, 550.0), 2.0, 1e-9);
    EXPECT_NEAR(bsdf.Eval(FromAngles(65.0, 260.0), wo, 550.0), 3.0, 1e-9);
    EXPECT_NEAR(bsdf.Eval(FromAngles(2.0, 200.0), wo, 550.0), 1.0, 1e-9);
    EXPECT_NEAR(bsdf.Eval(FromAngles(38.0, 35.0), wo, 550.0), 4.0, 1e-9);
}

TEST(TabulatedBsdf, EachIncidentDirectionReadsItsOwnSliceUnturned) {
    // Agrees with IncidentDirection::ToDirection on θ, φ and the side.
    const std::vector<IncidentDirection> incident = {{30.0, 45.0, false}, {50.0, 200.0, true}};
    const BsdfTable table = MakeTable(16, 16, incident, {550.0},
                                      [](int h, double x, double y, std::size_t k, std::size_t) {
                                          return 3.0 + x + 2.0 * y + 0.5 * h + 4.0 * double(k);
                                      });
    const TabulatedBsdf bsdf(table);
    for (std::size_t k = 0; k < incident.size(); ++k) {
        for (bool lower : {false, true}) {
            const Direction wo = FromXy(0.25, -0.375, lower);
            EXPECT_NEAR(bsdf.Eval(incident[k].ToDirection(), wo, 550.0),
                        3.0 + 0.25 - 0.75 + (lower ? 0.5 : 0.0) + 4.0 * double(k), 1e-6)
                << "incident " << k;
        }
    }
}

TEST(TabulatedBsdf, RejectsAnInvalidTable) {
    BsdfTable table = MakeTable(4, 4, {IncidentDirection{}}, {550.0},
                                [](int, double, double, std::size_t, std::size_t) { return 1.0; });
    table.slices[0].direct.pop_back();
    EXPECT_THROW(TabulatedBsdf{table}, InvalidArgument);
}

// ---------------------------------------------------------------------------
// Sampling

// A lumpy slice on a non-square grid, with energy in both hemispheres and up
// to the rim (where the tents are cut by the disk).
BsdfTable LumpyTable(std::vector<IncidentDirection> incident = {
                         IncidentDirection{30.0, 0.0, false}}) {
    return MakeTable(12, 9, std::move(incident), {550.0},
                     [](int h, double x, double y, std::size_t, std::size_t) {
                         const double r2 = x * x + y * y;
                         if (h == 1) return 0.3 + 0.2 * x;  // transmission, smooth
                         // A peak toward the mirror direction plus a rim-heavy part.
                         const double dx = x + 0.5, dy = y - 0.2;
                         return 0.2 + 6.0 * std::exp(-(dx * dx + dy * dy) / 0.02) + 2.0 * r2 * r2 +
                                (std::fmod(std::abs(37.0 * x + 11.0 * y), 1.0) < 0.2 ? 0.0 : 0.1);
                     });
}

// ∫ g dω over the sphere by the midpoint rule in (θ, φ) with n_theta × n_phi points.
double IntegrateSphere(const std::function<double(const Direction&)>& g, int n_theta, int n_phi,
                       double theta_lo = 0.0, double theta_hi = kPi, double phi_lo = 0.0,
                       double phi_hi = 2.0 * kPi) {
    double sum = 0.0;
    const double dt = (theta_hi - theta_lo) / n_theta, dp = (phi_hi - phi_lo) / n_phi;
    for (int a = 0; a < n_theta; ++a) {
        const double t = theta_lo + (a + 0.5) * dt;
        const double st = std::sin(t), ct = std::cos(t);
        for (int b = 0; b < n_phi; ++b) {
            const double p = phi_lo + (b + 0.5) * dp;
            sum += g({st * std::cos(p), st * std::sin(p), ct}) * st;
        }
    }
    return sum * dt * dp;
}

TEST(TabulatedBsdfSampling, PdfIntegratesToOne) {
    const TabulatedBsdf bsdf(LumpyTable());
    const Direction wi = FromAngles(30.0, 0.0);
    const double integral =
        IntegrateSphere([&](const Direction& wo) { return bsdf.Pdf(wi, wo, 550.0); }, 2048, 2048);
    EXPECT_NEAR(integral, 1.0, 1e-4);
}

TEST(TabulatedBsdfSampling, PdfIsProportionalToEvalTimesCosine) {
    const TabulatedBsdf bsdf(LumpyTable());
    const Direction wi = FromAngles(30.0, 0.0);
    // The albedo ∫ f |cos θo| dω; Pdf = f |cos θo| / albedo for a single slice.
    const double albedo = IntegrateSphere(
        [&](const Direction& wo) { return bsdf.Eval(wi, wo, 550.0) * std::abs(wo.z); }, 2048, 2048);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    for (int n = 0; n < 200; ++n) {
        const double z = 2.0 * uni(rng) - 1.0, p = 2.0 * kPi * uni(rng);
        const double s = std::sqrt(1.0 - z * z);
        const Direction wo{s * std::cos(p), s * std::sin(p), z};
        EXPECT_NEAR(bsdf.Pdf(wi, wo, 550.0), bsdf.Eval(wi, wo, 550.0) * std::abs(z) / albedo,
                    2e-3 * bsdf.Pdf(wi, wo, 550.0) + 1e-12);
    }
}

// Wilson & Hilferty (1931): (χ²/k)^(1/3) is nearly normal with mean
// 1 - 2/(9k) and variance 2/(9k); the z-score of a χ² value with k degrees of freedom.
double ChiSquareZ(double chi2, double k) {
    const double v = 2.0 / (9.0 * k);
    return (std::cbrt(chi2 / k) - (1.0 - v)) / std::sqrt(v);
}

// Samples `count` directions and compares their histogram over θ × φ cells
// with N·∫cell Pdf dω (cells with fewer than 5 expected are pooled), as
// pbrt-v4's bsdfs_test does. Returns the χ² z-score.
double ChiSquareAgainstPdf(const TabulatedBsdf& bsdf, const Direction& wi, int count,
                           std::uint32_t seed) {
    constexpr int kTheta = 40, kPhi = 80;
    std::vector<double> observed(kTheta * kPhi, 0.0);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    int failed = 0, mismatched = 0;
    for (int n = 0; n < count; ++n) {
        const auto s = bsdf.Sample(wi, 550.0, {uni(rng), uni(rng), uni(rng)});
        if (!s) {
            ++failed;
            continue;
        }
        const double pdf = bsdf.Pdf(wi, s->wo, 550.0);
        if (std::abs(pdf - s->pdf) > 1e-9 * pdf) ++mismatched;
        EXPECT_NEAR(s->weight, bsdf.Eval(wi, s->wo, 550.0) * std::abs(s->wo.z) / s->pdf,
                    1e-9 * s->weight);
        const double theta = std::acos(std::clamp(s->wo.z, -1.0, 1.0));
        double phi = std::atan2(s->wo.y, s->wo.x);
        if (phi < 0) phi += 2.0 * kPi;
        const int a = std::min(kTheta - 1, static_cast<int>(theta / kPi * kTheta));
        const int b = std::min(kPhi - 1, static_cast<int>(phi / (2.0 * kPi) * kPhi));
        observed[a * kPhi + b] += 1.0;
    }
    EXPECT_EQ(failed, 0);
    EXPECT_EQ(mismatched, 0);
    double chi2 = 0.0, pooled_expected = 0.0, pooled_observed = 0.0;
    int dof = -1;
    for (int a = 0; a < kTheta; ++a) {
        for (int b = 0; b < kPhi; ++b) {
            const double expected =
                count *
                IntegrateSphere([&](const Direction& wo) { return bsdf.Pdf(wi, wo, 550.0); }, 16,
                                16, a * kPi / kTheta, (a + 1) * kPi / kTheta, b * 2.0 * kPi / kPhi,
                                (b + 1) * 2.0 * kPi / kPhi);
            const double o = observed[a * kPhi + b];
            if (expected < 5.0) {
                pooled_expected += expected;
                pooled_observed += o;
                continue;
            }
            chi2 += (o - expected) * (o - expected) / expected;
            ++dof;
        }
    }
    if (pooled_expected >= 5.0) {
        chi2 += (pooled_observed - pooled_expected) * (pooled_observed - pooled_expected) /
                pooled_expected;
        ++dof;
    } else {
        EXPECT_LT(pooled_observed, 20.0) << "samples where Pdf says there are none";
    }
    return ChiSquareZ(chi2, dof);
}

// z > 4.26 has probability 1e-5 under the null hypothesis; the seed is fixed.
constexpr double kChiSquareZLimit = 4.26;

TEST(TabulatedBsdfSampling, SamplesFollowPdf) {
    const TabulatedBsdf bsdf(LumpyTable());
    EXPECT_LT(ChiSquareAgainstPdf(bsdf, FromAngles(30.0, 0.0), 1'000'000, 17), kChiSquareZLimit);
}

TEST(TabulatedBsdfSampling, SamplesFollowPdfForARotatedIncidentDirection) {
    const TabulatedBsdf bsdf(LumpyTable());
    EXPECT_LT(ChiSquareAgainstPdf(bsdf, FromAngles(33.0, 100.0), 400'000, 23), kChiSquareZLimit);
    // The same u gives the same draw, turned with wi.
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    for (int n = 0; n < 100; ++n) {
        const std::array<double, 3> u = {uni(rng), uni(rng), uni(rng)};
        const auto a = bsdf.Sample(FromAngles(30.0, 0.0), 550.0, u);
        const auto b = bsdf.Sample(FromAngles(30.0, 100.0), 550.0, u);
        ASSERT_TRUE(a && b);
        const Direction turned = RotateZ(a->wo, 100.0);
        EXPECT_NEAR(b->wo.x, turned.x, 1e-12);
        EXPECT_NEAR(b->wo.y, turned.y, 1e-12);
        EXPECT_NEAR(b->wo.z, turned.z, 1e-12);
        EXPECT_NEAR(b->pdf, a->pdf, 1e-9 * a->pdf);
    }
}

TEST(TabulatedBsdfSampling, WeightIsTheAlbedoForOneSlice) {
    // With Pdf ∝ f·|cos θo| the weight is ∫ f |cos θo| dω for every sample:
    // the estimator of the reflected + transmitted fraction has no variance.
    const TabulatedBsdf bsdf(LumpyTable());
    const Direction wi = FromAngles(30.0, 0.0);
    const double albedo = IntegrateSphere(
        [&](const Direction& wo) { return bsdf.Eval(wi, wo, 550.0) * std::abs(wo.z); }, 2048, 2048);
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    for (int n = 0; n < 1000; ++n) {
        const auto s = bsdf.Sample(wi, 550.0, {uni(rng), uni(rng), uni(rng)});
        ASSERT_TRUE(s);
        EXPECT_NEAR(s->weight, albedo, 2e-3 * albedo);
    }
}

TEST(TabulatedBsdfSampling, NearestSliceAndWavelengthAreSampled) {
    // Two incident directions and two wavelengths with energy in different
    // hemispheres: every sample comes from the nearest slice's hemisphere.
    const BsdfTable table =
        MakeTable(6, 6, {IncidentDirection{10.0, 0.0, false}, IncidentDirection{60.0, 0.0, false}},
                  {450.0, 650.0}, [](int h, double, double, std::size_t k, std::size_t w) {
                      return h == static_cast<int>((k + w) % 2) ? 1.0 : 0.0;
                  });
    const TabulatedBsdf bsdf(table);
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    const struct {
        double theta;
        double nm;
        bool lower;
    } cases[] = {
        {20.0, 460.0, false}, {50.0, 460.0, true}, {20.0, 600.0, true}, {50.0, 600.0, false}};
    for (const auto& c : cases) {
        for (int n = 0; n < 50; ++n) {
            const auto s =
                bsdf.Sample(FromAngles(c.theta, 0.0), c.nm, {uni(rng), uni(rng), uni(rng)});
            ASSERT_TRUE(s);
            EXPECT_EQ(s->wo.z < 0.0, c.lower) << c.theta << " deg, " << c.nm << " nm";
        }
    }
}

TEST(TabulatedBsdfSampling, EmptySliceGivesNoSample) {
    const BsdfTable table =
        MakeTable(4, 4, {IncidentDirection{}}, {550.0},
                  [](int, double, double, std::size_t, std::size_t) { return 0.0; });
    const TabulatedBsdf bsdf(table);
    EXPECT_FALSE(bsdf.Sample(kNormal, 550.0, {0.5, 0.5, 0.5}).has_value());
    EXPECT_EQ(bsdf.Pdf(kNormal, FromXy(0.1, 0.1, false), 550.0), 0.0);
}

}  // namespace
}  // namespace microscatter::bsdf
