// Tests of the ridged BRDF of C3 (libs/brdf/ridged.cpp).
#include "microscatter/brdf/ridged.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "brdf_test_util.h"
#include "microscatter/core/error.h"
#include "microscatter/spectral/ior.h"

namespace microscatter::brdf {
namespace {

namespace bt = microscatter::brdf::test_util;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

Vec3 Dir(double theta_deg, double phi_deg) {
    return bt::SphericalDirection(theta_deg * kDeg, phi_deg * kDeg);
}

// Brute-force visibility of the pitch facet of one period of the right-angled
// sawtooth of C3 App. A (pitch length p = 1 along the facet, ridge wall of
// length r = tan θr perpendicular to it at its low end), in the (v, n) plane.
// The facet runs from the peak (0, sin θr) down to the valley (cos θr, 0); the
// wall climbs from there along m to the next peak (1/cos θr, sin θr). N rays
// leave points spaced evenly along the facet towards the projection of ω; a
// ray is blocked iff some profile vertex ahead of it lies above it (exact for
// a polyline: profile minus ray is piecewise linear with kinks at vertices).
// By reversibility this is the lit fraction of parallel rays arriving from ω.
double BruteForceRidgedG1(const Vec3& w, double theta_r) {
    const double wy = w.y, wz = w.z;  // projection onto the n–v plane
    const double sr = std::sin(theta_r), cr = std::cos(theta_r);
    const double period = 1.0 / cr, peak = sr;
    const double my = sr, mz = cr;
    if (wy * my + wz * mz <= 0.0) return 0.0;  // leaves into the material
    if (wy == 0.0) return 1.0;                 // straight up: nothing above the peaks
    const int n = 20000;
    int lit = 0;
    for (int j = 0; j < n; ++j) {
        const double t = (j + 0.5) / n;
        const double qy = t * cr, qz = peak - t * sr;
        const double slope = wz / wy;  // dz/dy of the ray
        const double sign = wy > 0.0 ? 1.0 : -1.0;
        // Beyond this horizontal reach the ray is above every peak.
        const double reach = (peak - qz) / std::abs(slope) + period;
        bool blocked = false;
        const int kmax = static_cast<int>(std::ceil(reach / period)) + 1;
        for (int k = -kmax; k <= kmax && !blocked; ++k) {
            const double vy[2] = {k * period, k * period + cr};  // peak, valley
            const double vz[2] = {peak, 0.0};
            for (int c = 0; c < 2; ++c) {
                const double dy = (vy[c] - qy) * sign;
                if (dy <= 1e-12 || dy > reach) continue;
                const double ray_z = qz + (vy[c] - qy) * slope;
                if (vz[c] > ray_z + 1e-12) blocked = true;
            }
        }
        lit += blocked ? 0 : 1;
    }
    return static_cast<double>(lit) / n;
}

TEST(RidgedG1, TendsToOneAsRidgeAngleVanishes) {
    for (double theta_r : {1e-2, 1e-3, 1e-4}) {
        for (double theta : {0.0, 20.0, 45.0, 70.0, 80.0}) {
            for (double phi : {0.0, 45.0, 90.0, 135.0, 180.0, 270.0}) {
                const Vec3 w = Dir(theta, phi);
                // 1 − G1 = tan θr tan θp ≤ tan θr · tan 80° at most, so O(θr).
                EXPECT_NEAR(RidgedG1(w, theta_r), 1.0, 6.0 * theta_r)
                    << "theta_r=" << theta_r << " theta=" << theta << " phi=" << phi;
            }
        }
    }
}

TEST(RidgedG1, MatchesRayCastingOfTheSawtooth) {
    for (double theta_r_deg : {5.0, 10.0, 20.0, 35.0}) {
        const double theta_r = theta_r_deg * kDeg;
        for (double theta : {0.0, 10.0, 25.0, 40.0, 55.0, 70.0, 85.0}) {
            for (double phi : {90.0, 270.0, 60.0, 240.0, 0.0, 120.0, 300.0}) {
                const Vec3 w = Dir(theta, phi);
                const double expected = BruteForceRidgedG1(w, theta_r);
                EXPECT_NEAR(RidgedG1(w, theta_r), expected, 0.01)
                    << "theta_r=" << theta_r_deg << " theta=" << theta << " phi=" << phi;
            }
        }
    }
}

RidgedBrdf MakeBrdf(double theta_r_deg = 15.0, double au = 0.15, double av = 0.3) {
    RidgedParams p;
    p.theta_r_deg = theta_r_deg;
    p.alpha_u = au;
    p.alpha_v = av;
    p.eta = 1.5;
    p.rho_d = 0.6;
    return RidgedBrdf(p);
}

const std::vector<Vec3>& IncidentDirections() {
    static const std::vector<Vec3> dirs = {Dir(0.0, 0.0), Dir(30.0, 90.0), Dir(50.0, 200.0),
                                           Dir(75.0, 300.0), Dir(85.0, 45.0)};
    return dirs;
}

// ∫ Pdf dω = 1 − P(lost): Sample's empty results (lobe directions below the
// horizon) are the only missing mass; 0.3 % to 4 % for these ωi.
TEST(RidgedBrdf, PdfIntegratesToOne) {
    const RidgedBrdf brdf = MakeBrdf();
    bt::HemisphereQuadrature q;
    q.theta_cells = 180;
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
        const double p_lost = static_cast<double>(lost) / n;
        // 4 binomial standard errors of the lost fraction plus the quadrature's error.
        const double tol = 4.0 * std::sqrt(std::max(p_lost, 1.0 / n) / n) + 1e-3;
        EXPECT_NEAR(bt::IntegratePdf(brdf, wi, q), 1.0 - p_lost, tol)
            << "wi=(" << wi.x << ", " << wi.y << ", " << wi.z << ") lost=" << p_lost;
    }
}

TEST(RidgedBrdf, SampleMatchesPdf) {
    const std::vector<RidgedBrdf> brdfs = {MakeBrdf(15.0, 0.15, 0.3), MakeBrdf(30.0, 0.4, 0.1)};
    bt::ChiSquareOptions o;
    o.sample_count = 200000;
    o.test_count = static_cast<int>(brdfs.size() * IncidentDirections().size());
    for (const RidgedBrdf& brdf : brdfs) {
        for (const Vec3& wi : IncidentDirections()) {
            const bt::ChiSquareResult r = bt::ChiSquareTest(brdf, wi, o);
            EXPECT_TRUE(r.passed) << r.message;
        }
    }
}

TEST(RidgedBrdf, EvalIsNonNegativeAndZeroBelowTheHorizon) {
    const RidgedBrdf brdf = MakeBrdf();
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> cos_dist(-1.0, 1.0), phi_dist(0.0, 2.0 * kPi);
    auto random_dir = [&] {
        const double z = cos_dist(rng), phi = phi_dist(rng), s = std::sqrt(1.0 - z * z);
        return Vec3{s * std::cos(phi), s * std::sin(phi), z};
    };
    for (int i = 0; i < 20000; ++i) {
        const Vec3 wi = random_dir(), wo = random_dir();
        const double f = brdf.Eval(wi, wo);
        ASSERT_TRUE(std::isfinite(f));
        ASSERT_GE(f, 0.0);
        if (wi.z <= 0.0 || wo.z <= 0.0) {
            ASSERT_EQ(f, 0.0);
        }
    }
}

// Every factor of Eq 6 is symmetric in (ωi, ωo), so the model is reciprocal.
TEST(RidgedBrdf, IsReciprocal) {
    const RidgedBrdf brdf = MakeBrdf(20.0, 0.2, 0.35);
    int nonzero = 0;
    for (double ti : {5.0, 30.0, 60.0, 80.0}) {
        for (double pi : {0.0, 80.0, 170.0, 260.0}) {
            for (double to : {10.0, 35.0, 55.0, 75.0}) {
                for (double po : {20.0, 95.0, 190.0, 280.0}) {
                    const Vec3 wi = Dir(ti, pi), wo = Dir(to, po);
                    const double a = brdf.Eval(wi, wo), b = brdf.Eval(wo, wi);
                    EXPECT_NEAR(a, b, 1e-12 * std::max(1.0, a));
                    nonzero += a > 1e-3 ? 1 : 0;
                }
            }
        }
    }
    EXPECT_GT(nonzero, 20);  // the check saw the lobe, not only zeros
}

// A dispersive index: at each wavelength the model is the one with the
// constant index of that wavelength (N-BK7: 1.525 at 450 nm, 1.515 at 650 nm),
// so blue reflects more than red; absorbing indices are refused.
TEST(RidgedBrdf, UsesADispersiveIndexPerWavelength) {
    RidgedParams p;
    p.theta_r_deg = 10.0;
    p.rho_d = 0.3;
    p.ior = spectral::ParseIorSpec("bk7");
    const RidgedBrdf dispersive(p);
    const Vec3 wi = Dir(40.0, 90.0), wo = Dir(25.0, 250.0);
    for (double nm : {450.0, 650.0}) {
        RidgedParams c = p;
        c.ior = nullptr;
        c.eta = p.ior->RealIndex(nm);
        const double expected = RidgedBrdf(c).Eval(wi, wo);
        EXPECT_NEAR(dispersive.Eval(wi, wo, nm), expected, 1e-14 * expected) << nm;
        EXPECT_GT(expected, 0.0);
    }
    const double f450 = dispersive.Eval(wi, wo, 450.0), f650 = dispersive.Eval(wi, wo, 650.0);
    EXPECT_GT(f450, f650 * 1.001);
    EXPECT_NE(dispersive.Describe().find("BK7"), std::string::npos);
    RidgedParams metal = p;
    metal.ior = spectral::ParseIorSpec("gold");
    try {
        RidgedBrdf brdf(metal);
        ADD_FAILURE() << "gold accepted";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("dielectric"), std::string::npos) << e.what();
    }
}

void ExpectRejected(RidgedParams p, const std::string& field) {
    try {
        RidgedBrdf brdf(p);
        ADD_FAILURE() << field << ": no exception";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("range"), std::string::npos) << e.what();
    }
}

TEST(RidgedBrdf, ValidatesParameters) {
    const RidgedParams ok;
    EXPECT_NO_THROW(RidgedBrdf{ok});
    for (double v : {0.0, -5.0, 90.0, 120.0, std::nan("")}) {
        RidgedParams p = ok;
        p.theta_r_deg = v;
        ExpectRejected(p, "theta_r_deg");
    }
    for (double v : {0.0, -0.1}) {
        RidgedParams p = ok;
        p.alpha_u = v;
        ExpectRejected(p, "alpha_u");
        p = ok;
        p.alpha_v = v;
        ExpectRejected(p, "alpha_v");
        p = ok;
        p.eta = v;
        ExpectRejected(p, "eta");
    }
    for (double v : {-0.01, 1.01}) {
        RidgedParams p = ok;
        p.rho_d = v;
        ExpectRejected(p, "rho_d");
    }
    try {
        RidgedParams p = ok;
        p.theta_r_deg = 95.0;
        RidgedBrdf brdf(p);
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("95"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("(0, 90)"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace microscatter::brdf
