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
// one may exceed its bound: at most 1 % of the points, by at most 2×.
void ExpectWithinBound(std::vector<double> ratios) {
    std::sort(ratios.begin(), ratios.end());
    const double p99 = ratios[ratios.size() * 99 / 100];
    EXPECT_LE(p99, 1.0) << "more than 1 % of the points exceed the bound";
    EXPECT_LE(ratios.back(), 2.0) << "a point exceeds twice the bound";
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
        // 3.6 %, BetweenNodesWithinTheBilinearBound).
        ratios.push_back(std::abs(got - expected) / (spread + 0.05 * expected + 1e-6));
        if (expected > 1e-2) rel_errors.push_back(std::abs(got - expected) / expected);
    }
    ExpectWithinBound(ratios);
    std::sort(rel_errors.begin(), rel_errors.end());
    std::printf("GGX anywhere: relative error vs the table median %.3g, 90%% %.3g\n",
                rel_errors[rel_errors.size() / 2], rel_errors[rel_errors.size() * 9 / 10]);
}

}  // namespace
}  // namespace microscatter::bsdf
