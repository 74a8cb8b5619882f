// The RGL tensor file: what WriteRglFile writes is what RglFile::Read finds
// (fields, dtypes, shapes, offsets, version); the file evaluated the way
// pbrt-v4's MeasuredBxDF::f does reproduces TabulatedBsdf::Eval — exactly
// (to float32 rounding) at the nodes of the VNDF warp, and between them
// within the bilinear-interpolation bound of the stored values — on an
// analytic GGX table and on a small bsdfgen table; bad files and tables the
// format cannot hold get clear errors.
#include "microscatter/bsdf/rgl.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "microscatter/bsdf/file.h"
#include "microscatter/bsdf/material.h"
#include "microscatter/bsdf/simulate.h"
#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "test_meshes.h"

namespace microscatter::bsdf {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFloatEpsilon = 5.96e-8;  // 2^-24, float32's relative rounding

Direction FromAngles(double theta_deg, double phi_deg) {
    const double t = theta_deg * kPi / 180.0, p = phi_deg * kPi / 180.0;
    return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

// GGX (Trowbridge–Reitz) with the height-correlated Smith masking, anisotropic
// roughness αx, αy, and a constant Fresnel factor: Walter et al. 2007 Eq 20
// with Heitz 2014 Eq 99.
double GgxBrdf(const Direction& wi, const Direction& wo, double ax, double ay, double fresnel) {
    if (wi.z <= 0.0 || wo.z <= 1e-9) return 0.0;
    Direction h{wi.x + wo.x, wi.y + wo.y, wi.z + wo.z};
    const double len = std::sqrt(h.x * h.x + h.y * h.y + h.z * h.z);
    h = {h.x / len, h.y / len, h.z / len};
    const double e = (h.x * h.x) / (ax * ax) + (h.y * h.y) / (ay * ay) + h.z * h.z;
    const double d = 1.0 / (kPi * ax * ay * e * e);
    auto lambda = [&](const Direction& w) {
        const double t2 = (ax * ax * w.x * w.x + ay * ay * w.y * w.y) / (w.z * w.z);
        return 0.5 * (-1.0 + std::sqrt(1.0 + t2));
    };
    const double g2 = 1.0 / (1.0 + lambda(wi) + lambda(wo));
    return fresnel * d * g2 / (4.0 * wi.z * wo.z);
}

// A table holding brdf(wi, wo, wavelength index) at every bin centre of the
// upper hemisphere (C5 Eq 11), nothing in the lower.
BsdfTable AnalyticTable(
    int resolution, std::vector<IncidentDirection> incident, std::vector<double> wavelengths,
    const std::function<double(const Direction&, const Direction&, std::size_t)>& brdf) {
    BsdfTable t;
    t.grid.width = t.grid.height = resolution;
    t.incident = std::move(incident);
    t.wavelengths_nm = std::move(wavelengths);
    t.metadata.geometry_source = "analytic GGX";
    for (const IncidentDirection& d : t.incident) {
        const Direction wi = d.ToDirection();
        for (std::size_t w = 0; w < t.wavelengths_nm.size(); ++w) {
            Slice s;
            s.incident = d;
            s.wavelength_nm = t.wavelengths_nm[w];
            s.direct.assign(t.grid.bin_count(), 0.0f);
            s.indirect.assign(t.grid.bin_count(), 0.0f);
            s.standard_error.assign(t.grid.bin_count(), 0.0f);
            for (std::size_t bin = 0; bin < t.grid.bins_per_hemisphere(); ++bin) {
                if (!t.grid.CentreInside(bin)) continue;
                s.direct[bin] = float(brdf(wi, t.grid.Centre(bin), w));
            }
            t.slices.push_back(std::move(s));
        }
    }
    return t;
}

std::vector<IncidentDirection> ThetaList(const std::vector<double>& theta_deg, double phi = 0.0) {
    std::vector<IncidentDirection> out;
    for (double t : theta_deg) out.push_back({t, phi, false});
    return out;
}

std::string TempPath(const std::string& name) {
    const auto dir = std::filesystem::temp_directory_path() / "microscatter_rgl_test";
    std::filesystem::create_directories(dir);
    return (dir / name).string();
}

Direction RandomUpper(std::mt19937_64& rng, double max_theta_deg) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    // Uniform in solid angle over the cap θ <= max.
    const double cmin = std::cos(max_theta_deg * kPi / 180.0);
    const double z = cmin + (1.0 - cmin) * u(rng);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z)), p = 2.0 * kPi * u(rng);
    return {r * std::cos(p), r * std::sin(p), z};
}

// The stored spectra of one incident node and wavelength: an n × n grid.
struct StoredSlice {
    std::vector<float> values;
    std::size_t n = 0;
    double at(long i, long j) const {
        const long m = long(n) - 1;
        i = std::clamp(i, 0L, m);
        j = std::clamp(j, 0L, m);
        return values[std::size_t(j) * n + std::size_t(i)];
    }
};
StoredSlice Stored(const RglFile& file, std::size_t phi, std::size_t theta, std::size_t lambda) {
    const RglFile::Field& f = file.field("spectra");
    const std::vector<float> all = f.AsFloats();
    StoredSlice s;
    s.n = std::size_t(f.shape[3]);
    const std::size_t offset =
        ((phi * f.shape[1] + theta) * f.shape[2] + lambda) * f.shape[3] * f.shape[4];
    s.values.assign(all.begin() + std::ptrdiff_t(offset),
                    all.begin() + std::ptrdiff_t(offset + s.n * s.n));
    return s;
}

// The error bound of bilinear interpolation, |g − I g| <= (hx² max|g_xx| +
// hy² max|g_yy|)/8 on a cell, with h²·g'' taken from the second differences
// of the stored nodes around the cell (the cell's two columns/rows and their
// neighbours), and the relative value of the interpolant; returns both as
// fractions of the interpolated stored value's scale: (bound, interpolant).
struct CellBound {
    double spread = 0.0;     // max − min of the cell's four nodes
    double curvature = 0.0;  // (|Δ²x| + |Δ²y|)/8 around the cell
    double interpolant = 0.0;
};
CellBound BilinearBound(const StoredSlice& g, const std::array<double, 2>& s) {
    const double x = s[0] * double(g.n - 1), y = s[1] * double(g.n - 1);
    const long i = std::min(long(x), long(g.n) - 2), j = std::min(long(y), long(g.n) - 2);
    const double fx = x - double(i), fy = y - double(j);
    double dxx = 0.0, dyy = 0.0;
    for (long b = j - 1; b <= j + 2; ++b) {
        for (long a = i - 1; a <= i + 2; ++a) {
            if (a >= 1 && a + 1 < long(g.n) && b >= 0 && b < long(g.n)) {
                dxx = std::max(dxx, std::abs(g.at(a + 1, b) - 2 * g.at(a, b) + g.at(a - 1, b)));
            }
            if (b >= 1 && b + 1 < long(g.n) && a >= 0 && a < long(g.n)) {
                dyy = std::max(dyy, std::abs(g.at(a, b + 1) - 2 * g.at(a, b) + g.at(a, b - 1)));
            }
        }
    }
    const double interp = (1 - fy) * ((1 - fx) * g.at(i, j) + fx * g.at(i + 1, j)) +
                          fy * ((1 - fx) * g.at(i, j + 1) + fx * g.at(i + 1, j + 1));
    const double c[4] = {g.at(i, j), g.at(i + 1, j), g.at(i, j + 1), g.at(i + 1, j + 1)};
    return {*std::max_element(c, c + 4) - *std::min_element(c, c + 4), (dxx + dyy) / 8.0, interp};
}

// error / bound per point: the bounds estimate the curvature from the stored
// nodes, which miss the kinks of the table's own bilinear bins (a bin is
// 2/96 wide in direction cosines, a few per warp cell), so a point next to
// one may exceed its bound: at most 1 % of the points, by at most
// `max_ratio` (2 for a smooth table; none for a Monte Carlo one, whose bins'
// noise is not Gaussian where few paths fell).
void ExpectWithinBound(std::vector<double> ratios, double max_ratio = 2.0) {
    std::sort(ratios.begin(), ratios.end());
    const double p99 = ratios[ratios.size() * 99 / 100];
    EXPECT_LE(p99, 1.0) << "more than 1 % of the points exceed the bound";
    EXPECT_LE(ratios.back(), max_ratio) << "a point exceeds the bound " << max_ratio << "×";
    std::printf("error / bound: median %.3g, 99 %% %.3g, max %.3g\n", ratios[ratios.size() / 2],
                p99, ratios.back());
}

// ---------------------------------------------------------------------------

class RglGgx : public ::testing::Test {
  protected:
    static constexpr double kAlpha = 0.3;
    static void SetUpTestSuite() {
        const std::vector<double> thetas = {0, 10, 20, 30, 40, 50, 60, 70, 80};
        table_ = new BsdfTable(
            AnalyticTable(96, ThetaList(thetas), {450.0, 650.0},
                          [](const Direction& wi, const Direction& wo, std::size_t w) {
                              return GgxBrdf(wi, wo, kAlpha, kAlpha, w == 0 ? 0.9 : 0.5);
                          }));
        bsdf_ = new TabulatedBsdf(*table_);
        path_ = new std::string(TempPath("ggx.bsdf"));
        WriteRglFile(*path_, *bsdf_, RglOptions{});
        file_ = new RglFile(RglFile::Read(*path_));
    }
    static void TearDownTestSuite() {
        delete file_;
        delete bsdf_;
        delete table_;
        std::remove(path_->c_str());
        delete path_;
    }
    static BsdfTable* table_;
    static TabulatedBsdf* bsdf_;
    static RglFile* file_;
    static std::string* path_;
};
BsdfTable* RglGgx::table_ = nullptr;
TabulatedBsdf* RglGgx::bsdf_ = nullptr;
RglFile* RglGgx::file_ = nullptr;
std::string* RglGgx::path_ = nullptr;

TEST_F(RglGgx, RoundTripFieldsShapesDtypesOffsets) {
    const RglFile& f = *file_;
    EXPECT_TRUE(LooksLikeRglFile(*path_));
    EXPECT_EQ(f.version_major(), 1);
    EXPECT_EQ(f.version_minor(), 0);
    const std::vector<std::string> names = {"description", "jacobian", "theta_i", "phi_i",
                                            "wavelengths", "ndf",      "sigma",   "vndf",
                                            "luminance",   "spectra"};
    ASSERT_EQ(f.fields().size(), names.size());
    const std::size_t n = 32;
    const std::vector<std::vector<std::uint64_t>> shapes = {
        {f.description().size()}, {1}, {9}, {1}, {2}, {n, n}, {n, n}, {1, 9, n, n}, {1, 9, n, n},
        {1, 9, 2, n, n}};
    const auto size = std::filesystem::file_size(*path_);
    std::uint64_t end = 0;
    for (std::size_t k = 0; k < names.size(); ++k) {
        const RglFile::Field& field = f.fields()[k];
        EXPECT_EQ(field.name, names[k]);
        EXPECT_EQ(field.shape, shapes[k]) << field.name;
        EXPECT_EQ(field.dtype, k < 2 ? TensorDtype::kUInt8 : TensorDtype::kFloat32) << field.name;
        EXPECT_EQ(field.offset % 8, 0u) << field.name << " not 8-byte aligned";
        EXPECT_GE(field.offset, end) << field.name << " overlaps the previous field";
        end = field.offset + field.element_count() * TensorDtypeSize(field.dtype);
        EXPECT_EQ(field.data.size(), field.element_count() * TensorDtypeSize(field.dtype));
    }
    EXPECT_EQ(end, size);
    EXPECT_EQ(f.field("jacobian").data[0], 1);
    EXPECT_TRUE(f.isotropic());
    EXPECT_EQ(f.phi_i_rad(), std::vector<float>{0.0f});
    for (std::size_t t = 0; t < 9; ++t) {
        EXPECT_FLOAT_EQ(f.theta_i_rad()[t], float(10.0 * double(t) * kPi / 180.0));
    }
    EXPECT_EQ(f.wavelengths_nm(), (std::vector<float>{450.0f, 650.0f}));
    EXPECT_NE(f.description().find("analytic GGX"), std::string::npos);
    const std::string summary = f.Summary();
    EXPECT_NE(summary.find("spectra"), std::string::npos);
    EXPECT_NE(summary.find("isotropic: yes"), std::string::npos);
    std::printf("%s", summary.c_str());
}

// At the nodes of the warp the stored value is the table's, divided by the
// file's own D/(4σ cos θo): Eval returns the table's value up to the float32
// rounding of spectra, ndf and sigma (3·2^-24) and of the node's position.
TEST_F(RglGgx, NodesReproduceTheTable) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const std::size_t n = std::size_t(file_->field("spectra").shape[3]);
    double worst = 0.0;
    int count = 0;
    for (float theta : file_->theta_i_rad()) {
        // Isotropic: any azimuth of wi gives the same nodes, rotated.
        const Direction wi = FromAngles(theta * 180.0 / kPi, 360.0 * u(rng));
        for (std::size_t j = 1; j + 1 < n; j += 3) {
            for (std::size_t i = 1; i + 1 < n; i += 2) {
                const auto wo = file_->WarpPointToOutgoing(wi, double(i) / double(n - 1),
                                                           double(j) / double(n - 1));
                if (!wo || wo->z < 0.02) continue;
                for (double lambda : {450.0, 650.0}) {
                    const double expected = bsdf_->Eval(wi, *wo, lambda);
                    const double got = file_->Eval(wi, *wo, lambda);
                    const double rel = std::abs(got - expected) / std::max(expected, 1e-3);
                    worst = std::max(worst, rel);
                    ++count;
                    ASSERT_LE(rel, 20 * kFloatEpsilon)
                        << "theta_i " << theta << " node " << i << "," << j << " λ " << lambda
                        << ": " << got << " vs " << expected;
                }
            }
        }
    }
    EXPECT_GT(count, 1000);
    std::printf("GGX nodes: %d checked, worst relative error %.3g\n", count, worst);
}

// Between the nodes (wi at a θ node, any azimuth; wo random), the loaders
// interpolate the stored values bilinearly in the warp's sample space: the
// interpolant, with non-negative weights, lies within the range of the cell's
// four stored values g, and g itself within that range up to its curvature
// (the bilinear bound (hx² g_xx + hy² g_yy)/8, g'' from the second
// differences around the cell, doubled); plus the float32 floor. Outgoing
// θ <= 75°: nearer the horizon the table's own bins span 12° of θ.
TEST_F(RglGgx, BetweenNodesWithinTheBilinearBound) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const auto& thetas = file_->theta_i_rad();
    std::vector<double> rel_errors, ratios;
    double worst_analytic = 0.0;
    for (int k = 0; k < 4000; ++k) {
        const std::size_t t = std::size_t(u(rng) * double(thetas.size())) % thetas.size();
        const Direction wi = FromAngles(thetas[t] * 180.0 / kPi, 360.0 * u(rng));
        const Direction wo = RandomUpper(rng, 75.0);
        const std::size_t l = k % 2;
        const double lambda = l == 0 ? 450.0 : 650.0;
        const double expected = bsdf_->Eval(wi, wo, lambda);
        const double got = file_->Eval(wi, wo, lambda);
        const CellBound b =
            BilinearBound(Stored(*file_, 0, t, l), file_->OutgoingToWarpPoint(wi, wo));
        // Eval = interpolated g · D/(4σ cos θo): the same factor takes the
        // bound from g to f.
        const double scale = b.interpolant > 0.0 ? got / b.interpolant : 0.0;
        const double tolerance =
            (b.spread + 2.0 * b.curvature) * scale + 4 * kFloatEpsilon * expected + 1e-9;
        ratios.push_back(std::abs(got - expected) / tolerance);
        if (expected > 1e-2) rel_errors.push_back(std::abs(got - expected) / expected);
        const double analytic = GgxBrdf(wi, wo, kAlpha, kAlpha, l == 0 ? 0.9 : 0.5);
        if (analytic > 0.1) {
            worst_analytic = std::max(worst_analytic, std::abs(got - analytic) / analytic);
        }
    }
    ExpectWithinBound(ratios);
    std::sort(rel_errors.begin(), rel_errors.end());
    std::printf(
        "GGX between nodes: relative error vs the table median %.3g, 99%% %.3g, max %.3g; "
        "vs analytic GGX max %.3g\n",
        rel_errors[rel_errors.size() / 2], rel_errors[rel_errors.size() * 99 / 100],
        rel_errors.back(), worst_analytic);
}

// Energy: the file's hemispherical reflectance (its own quadrature through
// the warp, 64² points) against the table's (a 256² midpoint grid of
// direction cosines, dω·cos θ = dx dy). They differ by the integral of the
// interpolation error, which the trapezoid rule's error bounds:
// (h²/12)·mean |g_xx + g_yy| over the sample space, from the stored g's second
// differences (doubled, as above), plus the two quadratures' own error (the
// grid's, 0.1 % against a 1024² grid here).
TEST_F(RglGgx, ReflectanceWithinTheTrapezoidBound) {
    for (std::size_t t : {std::size_t(0), std::size_t(4), std::size_t(8)}) {
        const double theta_deg = file_->theta_i_rad()[t] * 180.0 / kPi;
        const Direction wi = FromAngles(theta_deg, 0.0);
        const StoredSlice g = Stored(*file_, 0, t, 0);
        double curvature = 0.0;
        for (long j = 1; j + 1 < long(g.n); ++j) {
            for (long i = 1; i + 1 < long(g.n); ++i) {
                curvature += std::abs(g.at(i + 1, j) - 2 * g.at(i, j) + g.at(i - 1, j)) +
                             std::abs(g.at(i, j + 1) - 2 * g.at(i, j) + g.at(i, j - 1));
            }
        }
        curvature /= double((g.n - 2) * (g.n - 2)) * 12.0;
        const int m = 256;
        double sum = 0.0;
        for (int j = 0; j < m; ++j) {
            for (int i = 0; i < m; ++i) {
                const double x = -1.0 + (2.0 * i + 1.0) / m, y = -1.0 + (2.0 * j + 1.0) / m;
                if (x * x + y * y >= 1.0) continue;
                sum += bsdf_->Eval(wi, {x, y, std::sqrt(1.0 - x * x - y * y)}, 450.0);
            }
        }
        const double table_r = sum * 4.0 / (m * m);
        const double file_r = file_->HemisphericalReflectance(wi, 450.0);
        std::printf("GGX θi %.0f: reflectance file %.4f, table %.4f, bound %.4f\n", theta_deg,
                    file_r, table_r, 2.0 * curvature + 0.001 * table_r);
        EXPECT_NEAR(file_r, table_r, 2.0 * curvature + 0.001 * table_r) << "θi " << theta_deg;
    }
}

// Anywhere (wi between θ nodes too): the loaders interpolate in θ_i at a fixed
// point of the sample space, TabulatedBsdf at a fixed wo; both are linear
// between the same two slices, so they differ by at most the spread of the
// table between its two bracketing slices at wo, plus the bilinear error.
TEST_F(RglGgx, AnywhereWithinTheIncidentInterpolationSpread) {
    std::mt19937_64 rng(13);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<double> rel_errors, ratios;
    for (int k = 0; k < 4000; ++k) {
        const double theta = 80.0 * u(rng), phi = 360.0 * u(rng);
        const Direction wi = FromAngles(theta, phi);
        const Direction wo = RandomUpper(rng, 75.0);
        const double lambda = 450.0 + 200.0 * u(rng);
        const double expected = bsdf_->Eval(wi, wo, lambda);
        const double got = file_->Eval(wi, wo, lambda);
        const double lo = std::floor(theta / 10.0) * 10.0, hi = lo + 10.0;
        const double a = bsdf_->Eval(FromAngles(lo, phi), wo, lambda);
        const double b = bsdf_->Eval(FromAngles(hi, phi), wo, lambda);
        const double spread = std::max({a, b, expected}) - std::min({a, b, expected});
        // 5 %: the bilinear error at the θ nodes (99 % of the points within
        // 2.4 %, BetweenNodesWithinTheBilinearBound).
        ratios.push_back(std::abs(got - expected) / (spread + 0.05 * expected + 1e-6));
        if (expected > 1e-2) rel_errors.push_back(std::abs(got - expected) / expected);
    }
    ExpectWithinBound(ratios);
    std::sort(rel_errors.begin(), rel_errors.end());
    std::printf("GGX anywhere: relative error vs the table median %.3g, 90%% %.3g\n",
                rel_errors[rel_errors.size() / 2], rel_errors[rel_errors.size() * 9 / 10]);
}

// ---------------------------------------------------------------------------
// An anisotropic table on a θ × φ grid: the file's azimuths are the table's on
// [−180°, 180°] closed at both ends, and the nodes are exact there too.

TEST(RglAnisotropic, GridTableNodesAndAzimuths) {
    std::vector<IncidentDirection> incident;
    for (double theta : {0.0, 20.0, 40.0, 60.0, 80.0}) {
        for (double phi : {0.0, 90.0, 180.0, 270.0}) incident.push_back({theta, phi, false});
    }
    const TabulatedBsdf bsdf(AnalyticTable(
        64, incident, {550.0}, [](const Direction& wi, const Direction& wo, std::size_t) {
            return GgxBrdf(wi, wo, 0.2, 0.45, 0.8);
        }));
    ASSERT_EQ(bsdf.layout(false), TabulatedBsdf::IncidentLayout::kGrid);
    const std::string path = TempPath("aniso.bsdf");
    RglOptions options;
    options.warp_resolution = 16;
    WriteRglFile(path, bsdf, options);
    const RglFile file = RglFile::Read(path);
    EXPECT_FALSE(file.isotropic());
    // The ends just inside atan2's [−π, π].
    const float end = std::nextafter(float(kPi), 0.0f);
    const std::vector<float> phis = {-end, float(-kPi / 2), 0.0f, float(kPi / 2), end};
    EXPECT_EQ(file.phi_i_rad(), phis);
    EXPECT_EQ(file.field("spectra").shape, (std::vector<std::uint64_t>{5, 5, 1, 16, 16}));
    double worst = 0.0;
    for (float phi : phis) {
        for (float theta : file.theta_i_rad()) {
            const Direction wi = FromAngles(theta * 180.0 / kPi, phi * 180.0 / kPi);
            for (int j = 1; j < 15; ++j) {
                for (int i = 1; i < 15; ++i) {
                    const auto wo = file.WarpPointToOutgoing(wi, i / 15.0, j / 15.0);
                    if (!wo || wo->z < 0.02) continue;
                    const double expected = bsdf.Eval(wi, *wo, 550.0);
                    const double rel =
                        std::abs(file.Eval(wi, *wo, 550.0) - expected) / std::max(expected, 1e-3);
                    worst = std::max(worst, rel);
                }
            }
        }
    }
    EXPECT_LE(worst, 20 * kFloatEpsilon);
    // The azimuth matters: the lobe is wider along y than along x.
    const Direction wi = FromAngles(40.0, 0.0);
    const Direction along_x = FromAngles(55.0, 180.0), along_y = FromAngles(40.0, 160.0);
    EXPECT_NEAR(file.Eval(wi, along_x, 550.0), bsdf.Eval(wi, along_x, 550.0),
                0.05 * bsdf.Eval(wi, along_x, 550.0));
    EXPECT_NEAR(file.Eval(wi, along_y, 550.0), bsdf.Eval(wi, along_y, 550.0),
                0.05 * bsdf.Eval(wi, along_y, 550.0));
    std::remove(path.c_str());
}

// ---------------------------------------------------------------------------
// A small bsdfgen table: a mirror with sinusoidal bumps (slopes up to 27°),
// geometric optics with multiple scattering, a few thousand paths a slice.

TEST(RglBsdfgen, SimulatedTableNodesBoundsAndReflectance) {
    const double period = 10.0, amplitude = 0.8;
    const microgeom::Mesh mesh = test::Heightfield(
        [&](double x, double y) {
            return amplitude * (std::sin(2 * kPi * x / period) + std::sin(2 * kPi * y / period));
        },
        period, period, 24, 24, true);
    SimulationOptions o;
    o.mode = Mode::kGM;
    o.incident = ThetaList({0.0, 20.0, 40.0, 60.0, 80.0});
    o.grid = OutgoingGrid{32, 32};
    o.samples = 40000;
    o.backend = BackendKind::kEmbree;
    o.threads = 2;
    const BsdfTable table = Simulate(mesh, Material::Mirror(0.9), o);
    const TabulatedBsdf bsdf(table);
    const std::string path = TempPath("bsdfgen.bsdf");
    WriteRglFile(path, bsdf, RglOptions{});
    const RglFile file = RglFile::Read(path);
    ASSERT_TRUE(file.isotropic());
    const double lambda = table.wavelengths_nm.front();

    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const std::size_t n = std::size_t(file.field("spectra").shape[3]);
    double worst_node = 0.0;
    std::vector<double> ratios;
    for (std::size_t t = 0; t < file.theta_i_rad().size(); ++t) {
        const double theta_deg = file.theta_i_rad()[t] * 180.0 / kPi;
        const Direction wi = FromAngles(theta_deg, 360.0 * u(rng));
        for (std::size_t j = 1; j + 1 < n; j += 2) {
            for (std::size_t i = 1; i + 1 < n; i += 2) {
                const auto wo = file.WarpPointToOutgoing(wi, double(i) / double(n - 1),
                                                         double(j) / double(n - 1));
                if (!wo || wo->z < 0.02) continue;
                const double expected = bsdf.Eval(wi, *wo, lambda);
                worst_node = std::max(worst_node, std::abs(file.Eval(wi, *wo, lambda) - expected) /
                                                      std::max(expected, 1e-3));
            }
        }
        // Random directions: within the bilinear bound of the stored values
        // plus 3 standard errors of the table's bins around wo (the paths'
        // noise makes the table vary on scales finer than the warp's cells).
        const StoredSlice stored = Stored(file, 0, t, 0);
        const Slice& slice = table.At(t, 0);
        for (int k = 0; k < 400; ++k) {
            const Direction w = FromAngles(theta_deg, 360.0 * u(rng));
            const Direction wo = RandomUpper(rng, 75.0);
            const double expected = bsdf.Eval(w, wo, lambda);
            const double got = file.Eval(w, wo, lambda);
            const CellBound b = BilinearBound(stored, file.OutgoingToWarpPoint(w, wo));
            const double scale = b.interpolant > 0.0 ? got / b.interpolant : 0.0;
            // The bins around wo, in the table's frame (wi rotated to φ = 0).
            const double c = std::cos(-std::atan2(w.y, w.x)), sn = std::sin(-std::atan2(w.y, w.x));
            const Direction r{c * wo.x - sn * wo.y, sn * wo.x + c * wo.y, wo.z};
            const int W = table.grid.width;
            const long ci = std::clamp(long((r.x + 1.0) * 0.5 * W), 0L, long(W) - 1);
            const long cj = std::clamp(long((1.0 - r.y) * 0.5 * W), 0L, long(W) - 1);
            double se = 0.0;
            for (long dj = -1; dj <= 1; ++dj) {
                for (long di = -1; di <= 1; ++di) {
                    const long i = std::clamp(ci + di, 0L, long(W) - 1);
                    const long j = std::clamp(cj + dj, 0L, long(W) - 1);
                    se = std::max(se, double(slice.standard_error[std::size_t(j * W + i)]));
                }
            }
            ratios.push_back(std::abs(got - expected) /
                             ((b.spread + 2.0 * b.curvature) * scale + 3.0 * se +
                              4 * kFloatEpsilon * expected + 1e-9));
        }
        // Energy: the file and the table integrated by one quadrature (the
        // midpoints of a 256² grid of direction cosines, dω·cos θ = dx dy)
        // differ by the integral of the warp's interpolation error, which
        // the trapezoid rule's error bounds: (h²/12)·mean |g_xx + g_yy| in
        // the sample space, from the stored g's second differences, doubled
        // for the warp density's deviation from D/(4σ) (and the estimate).
        const StoredSlice g = Stored(file, 0, t, 0);
        double curvature = 0.0;
        for (long j = 1; j + 1 < long(n); ++j) {
            for (long i = 1; i + 1 < long(n); ++i) {
                curvature += std::abs(g.at(i + 1, j) - 2 * g.at(i, j) + g.at(i - 1, j)) +
                             std::abs(g.at(i, j + 1) - 2 * g.at(i, j) + g.at(i, j - 1));
            }
        }
        curvature /= double((n - 2) * (n - 2)) * 12.0;
        const Direction wi0 = FromAngles(theta_deg, 0.0);
        const int m = 256;
        double table_sum = 0.0, file_sum = 0.0;
        for (int j = 0; j < m; ++j) {
            for (int i = 0; i < m; ++i) {
                const double x = -1.0 + (2.0 * i + 1.0) / m, y = -1.0 + (2.0 * j + 1.0) / m;
                if (x * x + y * y >= 1.0) continue;
                const Direction wo{x, y, std::sqrt(1.0 - x * x - y * y)};
                table_sum += bsdf.Eval(wi0, wo, lambda);
                file_sum += file.Eval(wi0, wo, lambda);
            }
        }
        const double table_r = table_sum * 4.0 / (m * m), file_r = file_sum * 4.0 / (m * m);
        EXPECT_NEAR(file_r, table_r, 2.0 * curvature) << "θi " << theta_deg;
        // The file's own quadrature (through the warp) integrates the same.
        const double warp_r = file.HemisphericalReflectance(wi0, lambda);
        // (2 %: the 256² grid resolves the narrowest lobe here, normal
        // incidence, to about that.)
        EXPECT_NEAR(warp_r, file_r, 0.02 * file_r) << "θi " << theta_deg;
        std::printf(
            "bsdfgen θi %.0f: reflectance file %.4f (warp quadrature %.4f), table %.4f "
            "(bins %.4f), bound %.4f\n",
            theta_deg, file_r, warp_r, table_r, table.At(t, 0).energy.reflected(), 2.0 * curvature);
    }
    EXPECT_LE(worst_node, 20 * kFloatEpsilon);
    std::printf("bsdfgen nodes: worst relative error %.3g\n", worst_node);
    ExpectWithinBound(ratios, std::numeric_limits<double>::infinity());
    std::remove(path.c_str());
}

// ---------------------------------------------------------------------------
// Bad input.

std::string ReadBytes(const std::string& path) { return ReadFileToString(path); }
void WriteBytes(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
}

// DataError whose message contains every one of `parts`.
void ExpectDataError(const std::string& path, const std::vector<std::string>& parts) {
    try {
        RglFile::Read(path);
        ADD_FAILURE() << "no error for " << path;
    } catch (const DataError& e) {
        const std::string what = e.what();
        for (const std::string& part : parts) {
            EXPECT_NE(what.find(part), std::string::npos) << "'" << part << "' not in: " << what;
        }
    }
}

TEST_F(RglGgx, TruncatedFileGivesDataError) {
    const std::string bytes = ReadBytes(*path_);
    const std::string cut = TempPath("cut.bsdf");
    // In the header, in the field table, in the data of the last field.
    for (std::size_t length : {std::size_t(10), std::size_t(60), bytes.size() - 100}) {
        WriteBytes(cut, bytes.substr(0, length));
        ExpectDataError(cut, {cut, "truncated"});
    }
    WriteBytes(cut, bytes.substr(0, bytes.size() - 100));
    ExpectDataError(cut, {"'spectra'", "offset"});
    std::remove(cut.c_str());
}

TEST_F(RglGgx, ForeignFileGivesDataError) {
    const std::string exr = TempPath("exr.bsdf");
    WriteBsdfFile(exr, *table_);
    EXPECT_FALSE(LooksLikeRglFile(exr));
    ExpectDataError(exr, {exr, "not an RGL tensor file", "OpenEXR", "bsdfgen info"});
    const std::string text = TempPath("text.bsdf");
    WriteBytes(text, "this is no tensor file, only some words long enough");
    EXPECT_FALSE(LooksLikeRglFile(text));
    ExpectDataError(text, {text, "not an RGL tensor file"});
    EXPECT_FALSE(LooksLikeRglFile(TempPath("does-not-exist.bsdf")));
    EXPECT_THROW(RglFile::Read(TempPath("does-not-exist.bsdf")), IoError);
    std::remove(exr.c_str());
    std::remove(text.c_str());
}

TEST_F(RglGgx, BadHeaderOrFieldTableGivesDataError) {
    const std::string bytes = ReadBytes(*path_);
    const std::string bad = TempPath("bad.bsdf");
    std::string b = bytes;
    b[12] = 2;  // version 2.0
    WriteBytes(bad, b);
    ExpectDataError(bad, {bad, "version 2.0"});
    // theta_i's dtype: int32 (same size) instead of float32. The entry is
    // name length (2), name, ndim (2), dtype (1).
    b = bytes;
    const std::size_t theta = b.find("theta_i");
    b[theta + 7 + 2] = char(TensorDtype::kInt32);
    WriteBytes(bad, b);
    ExpectDataError(bad, {"'theta_i'", "int32", "expected float32"});
    b = bytes;
    b[theta + 7 + 2] = 42;
    WriteBytes(bad, b);
    ExpectDataError(bad, {"'theta_i'", "unknown dtype"});
    // A missing field: 'sigma' renamed.
    b = bytes;
    b[b.find("sigma") + 4] = 'x';
    WriteBytes(bad, b);
    ExpectDataError(bad, {"'sigma'", "measured BSDF needs"});
    // vndf's φ dimension disagreeing with phi_i.
    b = bytes;
    const std::size_t vndf = b.find("vndf");
    b[vndf + 4 + 2 + 1 + 8] = 2;
    WriteBytes(bad, b);
    ExpectDataError(bad, {"'vndf'", "expected"});
    std::remove(bad.c_str());
}

// ---------------------------------------------------------------------------
// Tables the format cannot hold: refused before anything is written.

TEST(RglRefusals, NamesWhatToRunInstead) {
    auto ggx = [](const Direction& wi, const Direction& wo, std::size_t) {
        return GgxBrdf(wi, wo, 0.3, 0.3, 1.0);
    };
    const std::string path = TempPath("refused.bsdf");
    WriteBytes(path, "previous content");
    auto expect_refused = [&](const BsdfTable& table, const RglOptions& options,
                              const std::string& part) {
        try {
            CheckRglExportable(table, options);
            ADD_FAILURE() << "no refusal, expected one naming " << part;
        } catch (const InvalidArgument& e) {
            EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
        }
        if (!table.slices.empty()) {
            EXPECT_THROW(WriteRglFile(path, TabulatedBsdf(table), options), InvalidArgument);
            EXPECT_EQ(ReadBytes(path), "previous content");
        }
    };
    // Light from below only.
    std::vector<IncidentDirection> below = {{0.0, 0.0, true}, {30.0, 0.0, true}};
    expect_refused(AnalyticTable(16, below, {550.0}, ggx), RglOptions{}, "--side above");
    // A Klems basis: neither a θ list nor a grid.
    BsdfTable klems = AnalyticTable(8, KlemsBasis("klems-quarter"), {550.0}, ggx);
    expect_refused(klems, RglOptions{}, "--incident-grid");
    // On a summary (no bins) as well.
    klems.slices.clear();
    expect_refused(klems, RglOptions{}, "Klems");
    // Options that do not fit the table.
    const BsdfTable iso = AnalyticTable(16, ThetaList({0.0, 40.0}), {550.0}, ggx);
    RglOptions options;
    options.phi_i_count = 3;
    expect_refused(iso, options, "phi_i_count 3");
    options = RglOptions{};
    options.warp_resolution = 2;
    expect_refused(iso, options, "warp_resolution");
    std::vector<IncidentDirection> grid;
    for (double phi : {0.0, 120.0, 240.0}) grid.push_back({30.0, phi, false});
    options = RglOptions{};
    options.phi_i_count = 2;
    expect_refused(AnalyticTable(16, grid, {550.0}, ggx), options, "isotropic");
    EXPECT_NO_THROW(CheckRglExportable(iso, RglOptions{}));
    std::remove(path.c_str());
}

}  // namespace
}  // namespace microscatter::bsdf
