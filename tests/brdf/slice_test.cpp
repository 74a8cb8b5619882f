// Tests of slices in bsdfgen's layout and the slice metrics (libs/brdf/slice.cpp).
#include "microscatter/brdf/slice.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "brdf_test_util.h"
#include "microscatter/brdf/model.h"
#include "microscatter/brdf/ridged.h"
#include "microscatter/bsdf/directions.h"
#include "microscatter/core/error.h"

namespace microscatter::brdf {
namespace {

namespace bt = microscatter::brdf::test_util;
constexpr double kPi = 3.14159265358979323846;

// f = 1/π everywhere above the horizon: a white Lambertian surface (albedo 1).
class Lambertian final : public Brdf {
  public:
    std::string Describe() const override { return "lambertian"; }
    double Eval(const Vec3& wi, const Vec3& wo, double) const override {
        return wi.z > 0.0 && wo.z > 0.0 ? 1.0 / kPi : 0.0;
    }
    std::optional<BrdfSample> Sample(const Vec3&, const std::array<double, 3>&,
                                     double) const override {
        return std::nullopt;
    }
    double Pdf(const Vec3&, const Vec3&, double) const override { return 0.0; }
};

TEST(SliceGrid, HasTheLayoutOfBsdfgensOutgoingGrid) {
    for (const auto& [w, h] : {std::pair{7, 5}, std::pair{16, 16}, std::pair{1, 3}}) {
        const SliceGrid grid{w, h};
        const bsdf::OutgoingGrid out{w, h};
        ASSERT_EQ(grid.bin_count(), out.bins_per_hemisphere());
        EXPECT_DOUBLE_EQ(grid.projected_solid_angle(), out.projected_solid_angle());
        for (std::size_t k = 0; k < grid.bin_count(); ++k) {
            const Vec3 a = grid.Centre(k);
            const bsdf::Direction b = out.Centre(k);
            EXPECT_DOUBLE_EQ(a.x, b.x) << k;
            EXPECT_DOUBLE_EQ(a.y, b.y) << k;
            EXPECT_DOUBLE_EQ(a.z, b.z) << k;
            EXPECT_EQ(grid.CentreInside(k), out.CentreInside(k)) << k;
            if (b.z > 0.0) {
                EXPECT_EQ(out.Bin(b), k);  // the centre falls in its own bin
            }
        }
    }
}

// A bin is (WH/4)·∫_{bin ∩ disk} f dx dy: full bins of a Lambertian are 1/π,
// bins straddling the horizon less, and Σ f·4/(WH) is the albedo 1 (to the
// disk's discretisation by supersample² points per bin).
TEST(EvaluateSlice, AveragesEachBinOverItsPartInsideTheDisk) {
    const Lambertian white;
    const SliceGrid grid{32, 32};
    SliceSpec spec;
    spec.supersample = 16;
    const std::vector<double> f = EvaluateSlice(white, spec, grid);
    double energy = 0.0;
    int partial = 0;
    for (std::size_t k = 0; k < f.size(); ++k) {
        energy += f[k] * grid.projected_solid_angle();
        ASSERT_LE(f[k], 1.0 / kPi + 1e-12);
        partial += f[k] > 0.0 && f[k] < 1.0 / kPi - 1e-12 ? 1 : 0;
    }
    EXPECT_NEAR(f[16 * 32 + 16], 1.0 / kPi, 1e-12);  // centre bin
    EXPECT_EQ(f[0], 0.0);                            // corner bin, outside the disk
    EXPECT_GT(partial, 50);
    // Disk area by 512² points: error O(perimeter · spacing²) ≈ 1e-4.
    EXPECT_NEAR(energy, 1.0, 2e-4);
}

// The slice's energy is the ridged model's albedo (hemisphere quadrature).
TEST(EvaluateSlice, EnergyIsTheAlbedo) {
    RidgedParams p;
    p.theta_r_deg = 15.0;
    p.alpha_u = 0.2;
    p.alpha_v = 0.3;
    p.rho_d = 0.5;
    const RidgedBrdf brdf(p);
    SliceSpec spec;
    spec.theta_i_deg = 40.0;
    spec.phi_i_deg = 90.0;
    spec.supersample = 8;
    const SliceGrid grid{64, 64};
    const std::vector<double> f = EvaluateSlice(brdf, spec, grid);
    double energy = 0.0;
    for (double v : f) energy += v * grid.projected_solid_angle();
    const double albedo = bt::Albedo(brdf, bt::SphericalDirection(40.0 * kPi / 180.0, kPi / 2));
    EXPECT_NEAR(energy, albedo, 2e-3 * albedo) << "albedo " << albedo;
    EXPECT_GT(albedo, 0.05);
}

// Rotating the sample by 90° and the light with it rotates the slice by 90°:
// on a square grid bin (i, j) of phi_s = 0 is bin (j, W−1−i) of phi_s = 90.
TEST(EvaluateSlice, RotatesWithTheSample) {
    RidgedParams p;
    p.theta_r_deg = 10.0;
    p.alpha_u = 0.15;
    p.alpha_v = 0.25;
    const RidgedBrdf brdf(p);
    const SliceGrid grid{24, 24};
    SliceSpec a;
    a.theta_i_deg = 30.0;
    a.phi_i_deg = 20.0;
    SliceSpec b = a;
    b.phi_i_deg += 90.0;
    b.phi_s_deg += 90.0;
    const auto fa = EvaluateSlice(brdf, a, grid), fb = EvaluateSlice(brdf, b, grid);
    double max = 0.0;
    for (int j = 0; j < 24; ++j) {
        for (int i = 0; i < 24; ++i) {
            const double va = fa[static_cast<std::size_t>(j * 24 + i)];
            const double vb = fb[static_cast<std::size_t>((23 - i) * 24 + j)];
            EXPECT_NEAR(va, vb, 1e-9 * (1.0 + va)) << i << "," << j;
            max = std::max(max, va);
        }
    }
    EXPECT_GT(max, 0.3);  // the lobe is in the slice
}

// Sampling estimates the same bins as the quadrature: per bin within 5
// standard errors (plus the quadrature's own 0.5 % error), and the energies
// within 4 standard errors of the sum.
TEST(SampleSlice, AgreesWithTheQuadratureWithinItsStandardErrors) {
    RidgedParams p;
    p.theta_r_deg = 15.0;
    p.alpha_u = 0.2;
    p.alpha_v = 0.3;
    p.rho_d = 0.5;
    const RidgedBrdf brdf(p);
    SliceSpec spec;
    spec.theta_i_deg = 35.0;
    spec.phi_i_deg = 60.0;
    spec.phi_s_deg = 30.0;
    spec.supersample = 8;
    const SliceGrid grid{16, 16};
    const std::vector<double> q = EvaluateSlice(brdf, spec, grid);
    std::vector<double> sigma;
    const std::vector<double> s = SampleSlice(brdf, spec, grid, 400000, 5, &sigma);
    double eq = 0.0, es = 0.0, var = 0.0;
    int checked = 0;
    for (std::size_t k = 0; k < q.size(); ++k) {
        eq += q[k];
        es += s[k];
        var += sigma[k] * sigma[k];
        if (sigma[k] > 0.0) {
            EXPECT_NEAR(s[k], q[k], 5.0 * sigma[k] + 0.005 * q[k]) << k;
            ++checked;
        } else {
            EXPECT_LT(q[k], 1e-3) << k;  // no sample: the bin is (nearly) empty
        }
    }
    EXPECT_GT(checked, 150);
    // Bins are not independent (the counts sum to N), so this is conservative.
    EXPECT_NEAR(es, eq, 4.0 * std::sqrt(var) + 0.002 * eq);
    EXPECT_THROW(SampleSlice(brdf, spec, grid, 0, 1), InvalidArgument);
}

TEST(ValidateSliceSpec, NamesTheField) {
    auto expect = [](SliceSpec s, const std::string& needle) {
        try {
            ValidateSliceSpec(s);
            ADD_FAILURE() << needle;
        } catch (const InvalidArgument& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    SliceSpec s;
    s.theta_i_deg = 90.0;
    expect(s, "theta_i = 90");
    s = {};
    s.supersample = 0;
    expect(s, "supersample = 0");
    s = {};
    s.wavelength_nm = -1.0;
    expect(s, "wavelength");
    s = {};
    s.phi_s_deg = std::nan("");
    expect(s, "phi_s");
    EXPECT_THROW(EvaluateSlice(Lambertian{}, SliceSpec{}, SliceGrid{0, 4}), InvalidArgument);
}

TEST(CompareSlices, ComputesEachMetric) {
    const SliceGrid grid{4, 4};
    SliceData a{grid, std::vector<double>(16, 0.0), {}, "a"};
    SliceData b{grid, std::vector<double>(16, 0.0), {}, "b"};
    // Bins 5 and 6 (row 1, columns 1 and 2, centres (∓0.25, 0.25)) lie inside the disk.
    b.values[5] = 2.0;
    b.values[6] = 1.0;
    a.values[5] = 1.0;
    a.values[6] = 3.0;
    b.standard_error.assign(16, 0.0);
    b.standard_error[5] = 0.3;
    const SliceComparison c = CompareSlices(a, b);
    EXPECT_DOUBLE_EQ(c.relative_l1, 3.0 / 3.0);
    // Bins of a 4x4 grid with centres inside the disk: all but the 4 corners.
    EXPECT_DOUBLE_EQ(c.rms, std::sqrt((1.0 + 4.0) / 12.0));
    EXPECT_DOUBLE_EQ(c.relative_rms, std::sqrt(5.0 / 5.0));
    EXPECT_DOUBLE_EQ(c.energy_a, 4.0 * 0.25);
    EXPECT_DOUBLE_EQ(c.energy_b, 3.0 * 0.25);
    EXPECT_DOUBLE_EQ(c.energy_difference, 0.25);
    EXPECT_DOUBLE_EQ(c.relative_energy_difference, 1.0 / 3.0);
    EXPECT_DOUBLE_EQ(c.peak_a, 3.0);
    EXPECT_DOUBLE_EQ(c.peak_b, 2.0);
    const Vec3 pa = grid.Centre(6), pb = grid.Centre(5);
    EXPECT_NEAR(c.peak_shift_deg, std::acos(pa.x * pb.x + pa.y * pb.y + pa.z * pb.z) * 180.0 / kPi,
                1e-12);
    EXPECT_GT(c.peak_shift_deg, 20.0);
    EXPECT_DOUBLE_EQ(c.noise_l1, std::sqrt(2.0 / kPi) * 0.3 / 3.0);

    const SliceComparison same = CompareSlices(b, b);
    EXPECT_EQ(same.relative_l1, 0.0);
    EXPECT_EQ(same.peak_shift_deg, 0.0);

    SliceData other{SliceGrid{8, 4}, std::vector<double>(32, 0.0), {}, "other.csv"};
    try {
        CompareSlices(a, other);
        ADD_FAILURE();
    } catch (const DataError& e) {
        EXPECT_NE(std::string(e.what()).find("other.csv"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("8x4"), std::string::npos) << e.what();
    }
    a.values[3] = std::nan("");
    EXPECT_THROW(CompareSlices(a, b), DataError);
}

TEST(SliceCsv, RoundTripsAndRejectsMalformedFiles) {
    const SliceGrid grid{6, 5};
    std::vector<double> v(grid.bin_count());
    for (std::size_t k = 0; k < v.size(); ++k) v[k] = 0.125 * double(k) + 1e-7;
    const std::string csv = SliceToCsv(v, grid, "test");
    const SliceData d = ParseSliceCsv(csv, "t.csv");
    EXPECT_EQ(d.grid.width, 6);
    EXPECT_EQ(d.grid.height, 5);
    ASSERT_EQ(d.values.size(), v.size());
    for (std::size_t k = 0; k < v.size(); ++k) EXPECT_NEAR(d.values[k], v[k], 1e-9 * v[k]);
    // The row of bin 8 (i = 2, j = 1) holds its centre's direction.
    EXPECT_NE(csv.find("\n8,2,1,-0.166666667,0.4,"), std::string::npos) << csv.substr(0, 300);

    auto expect = [](const std::string& text, const std::string& needle) {
        try {
            ParseSliceCsv(text, "bad.csv");
            ADD_FAILURE() << needle;
        } catch (const DataError& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    expect("x,y\n", "not a brdf slice");
    expect(csv.substr(0, csv.rfind('\n', csv.size() - 2) + 1), "29 rows");
    std::string bad = csv;
    bad.replace(bad.rfind(',') + 1, std::string::npos, "abc\n");
    expect(bad, "not a number");
}

TEST(MakeModel, BuildsByNameAndRejectsUnknownNames) {
    ModelOptions o;
    EXPECT_NE(MakeModel(o)->Describe().find("ridged"), std::string::npos);
    o.model = "ggx";
    EXPECT_NE(MakeModel(o)->Describe().find("ggx"), std::string::npos);
    o.model = "sinusoid";
    o.profile = "1d";
    o.amplitude_um = 3.0;
    EXPECT_NE(MakeModel(o)->Describe().find("sinusoid(profile=1d, A_um=3"), std::string::npos);
    o.profile = "2d";
    EXPECT_THROW(MakeModel(o), InvalidArgument);
    o.model = "phong";
    try {
        MakeModel(o);
        ADD_FAILURE();
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("allowed ridged, sinusoid, beckmann, ggx"),
                  std::string::npos);
    }
    const Vec3 w{0.3, -0.4, std::sqrt(0.75)};
    const Vec3 r = LocalToWorld(WorldToLocal(w, 37.0), 37.0);
    EXPECT_NEAR(r.x, w.x, 1e-15);
    EXPECT_NEAR(r.y, w.y, 1e-15);
    // phi_s = 90: the model's u axis is the world's +y.
    const Vec3 u = LocalToWorld({1.0, 0.0, 0.0}, 90.0);
    EXPECT_NEAR(u.x, 0.0, 1e-15);
    EXPECT_NEAR(u.y, 1.0, 1e-15);
}

}  // namespace
}  // namespace microscatter::brdf
