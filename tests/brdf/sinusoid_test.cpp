// Tests of the sinusoid masking of C4 App. B (libs/brdf/sinusoid.cpp).
#include "microscatter/brdf/sinusoid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "microscatter/core/error.h"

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

}  // namespace
}  // namespace microscatter::brdf
