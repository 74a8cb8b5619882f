// Wave optics (modes WS/WM) against closed-form references: the triangle
// phase integral against quadrature; flat mirror and dielectric (Fresnel R
// and T into the specular and refracted peaks); a sinusoidal grating's order
// efficiencies against the Kirchhoff result J_m²(kA(cosθi + cosθm)); the
// binary grating of phase depth π (η0 = 0, odd orders 4/(mπ)²); the coherent
// part and C5 Eq 20's masked light. (Large smooth features, where WS must
// approach GS: wave_limit_test.cpp.) The facet integral is deterministic:
// its tolerances are the model's own approximations, stated per test.
#include "microscatter/bsdf/wave.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>

#include "microscatter/bsdf/simulate.h"
#include "microscatter/core/error.h"
#include "microscatter/microgeom/mesh.h"
#include "microscatter/spectral/fresnel.h"
#include "test_meshes.h"

namespace bs = microscatter::bsdf;
namespace mg = microscatter::microgeom;
using cd = std::complex<double>;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Gauss–Legendre nodes and weights on [0, 1] (Newton on P_n).
void GaussLegendre(int n, std::vector<double>& x, std::vector<double>& w) {
    x.resize(std::size_t(n));
    w.resize(std::size_t(n));
    for (int i = 0; i < n; ++i) {
        double z = std::cos(kPi * (i + 0.75) / (n + 0.5));
        double dp = 0.0;
        for (int it = 0; it < 100; ++it) {
            double p0 = 1.0, p1 = z;
            for (int k = 2; k <= n; ++k) {
                const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (z * p1 - p0) / (z * z - 1.0);
            const double dz = p1 / dp;
            z -= dz;
            if (std::abs(dz) < 1e-15) break;
        }
        x[std::size_t(i)] = 0.5 * (1.0 - z);
        w[std::size_t(i)] = 1.0 / ((1.0 - z * z) * dp * dp);
    }
}

// ∫∫ over the unit right triangle by the collapsed (Duffy) map v = (1 − u)t.
cd TriangleQuadrature(cd alpha, cd beta) {
    std::vector<double> x, w;
    GaussLegendre(80, x, w);
    cd sum = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        for (std::size_t j = 0; j < x.size(); ++j) {
            const double u = x[i], v = (1.0 - u) * x[j];
            sum += w[i] * w[j] * (1.0 - u) * std::exp(cd(0, 1) * (alpha * u + beta * v));
        }
    }
    return sum;
}

using microscatter::test::Heightfield;
using microscatter::test::Profile;

struct Pol {
    cd s, p;
};

// The model's amplitudes (wave.h) for reflection at a facet: cos_i = m·ωi, mo = m·ωo.
Pol ReflectionAmplitude(cd r_s, cd r_p, double cos_i, double mo) {
    return {0.5 * ((1.0 - r_s) * cos_i - (1.0 + r_s) * mo),
            0.5 * ((1.0 - r_p) * cos_i - (1.0 + r_p) * mo)};
}

// Fraction of the flux a Gaussian beam (window σ, infinite) sends into the
// reflection or transmission hemisphere of a flat interface n1 | n2 under the
// model of wave.h: the Gaussian's far field exp(−σ²|q|²) weighted by the
// amplitudes at each direction, integrated over direction cosines u.
double FlatWindowEnergy(double theta_deg, double sigma, double lambda, double n1, double n2,
                        bool transmission, double mirror_r = -1.0) {
    const double ci = std::cos(theta_deg * kPi / 180.0), si = std::sin(theta_deg * kPi / 180.0);
    const double k0 = 2 * kPi / lambda;
    const double n_o = transmission ? n2 : n1;
    cd r_s, r_p;
    double t_s = 0, t_p = 0, ct = 1;
    if (mirror_r >= 0.0) {
        r_s = -mirror_r;
        r_p = mirror_r;
    } else {
        const auto a = microscatter::spectral::FresnelAmplitude(ci, n1, n2);
        const auto pw = microscatter::spectral::FresnelReflectanceTransmittance(ci, n1, n2);
        r_s = a.r_s;
        r_p = a.r_p;
        t_s = pw.transmittance_s;
        t_p = pw.transmittance_p;
        const double st2 = (1 - ci * ci) * n1 * n1 / (n2 * n2);
        ct = st2 < 1 ? std::sqrt(1 - st2) : 0.0;
    }
    // The peak at n_o u = −n1 ωi,t; integrate ±8 widths of it.
    const double ux0 = -n1 * si / n_o, width = 1.0 / (k0 * sigma * n_o);
    const int steps = 400;
    const double h = 16.0 * width / steps;
    double sum = 0.0;
    for (int a = 0; a < steps; ++a) {
        for (int b = 0; b < steps; ++b) {
            const double ux = ux0 - 8 * width + (a + 0.5) * h, uy = -8 * width + (b + 0.5) * h;
            const double r2 = ux * ux + uy * uy;
            if (r2 >= 1.0) continue;
            const double co = std::sqrt(1.0 - r2);
            const double qx = k0 * (n1 * si + n_o * ux), qy = k0 * n_o * uy;
            Pol amp;
            if (!transmission) {
                amp = ReflectionAmplitude(r_s, r_p, ci, co);
            } else {
                if (ct <= 0) return 0.0;
                const double obl = std::sqrt(ci / ct) * 0.5 * (ct + co);
                amp = {std::sqrt(t_s) * obl, std::sqrt(t_p) * obl};
            }
            const double a2 = 0.5 * (std::norm(amp.s) + std::norm(amp.p));
            sum += 4 * kPi * sigma * sigma * n_o * n_o / (lambda * lambda) * a2 *
                   std::exp(-sigma * sigma * (qx * qx + qy * qy)) / (ci * co) * h * h;
        }
    }
    return sum;
}

bs::SimulationOptions WaveOptions(double theta_deg, double sigma_um, int res,
                                  std::vector<double> wavelengths = {500.0}) {
    bs::SimulationOptions o;
    o.mode = bs::Mode::kWS;
    o.incident = {bs::IncidentDirection{theta_deg, 0.0}};
    o.grid = bs::OutgoingGrid{res, res};
    o.wavelengths_nm = std::move(wavelengths);
    o.wave.coherence_sigma_um = sigma_um;
    o.wave.integrator = bs::WaveIntegrator::kFacet;
    o.boundary = bs::Boundary::kOpen;
    o.crease_deg = 0.0;
    return o;
}

// Fraction of the flux in the bins of a hemisphere whose direction cosine x
// lies within ±half of x0 (and |y| < half).
double EnergyNear(const bs::BsdfTable& t, const bs::Slice& s, bool upper, double x0, double half) {
    double sum = 0.0;
    const std::size_t per = t.grid.bins_per_hemisphere();
    for (std::size_t b = 0; b < t.grid.bin_count(); ++b) {
        if ((b < per) != upper) continue;
        const bs::Direction d = t.grid.Centre(b);
        if (std::abs(d.x - x0) < half && std::abs(d.y) < half) {
            sum += s.Value(b) * t.grid.projected_solid_angle();
        }
    }
    return sum;
}

}  // namespace

TEST(TrianglePhaseIntegral, MatchesQuadratureIncludingDegenerateArguments) {
    const std::vector<std::pair<cd, cd>> cases = {{0.0, 0.0},
                                                  {1e-5, 2e-5},
                                                  {3.0, 3.0},
                                                  {5.0, 0.0},
                                                  {0.0, 7.0},
                                                  {1e-4, 10.0},
                                                  {-20.0, 13.0},
                                                  {2.0, 2.0 + 1e-7},
                                                  {cd(2, 0.5), cd(-1, 0.3)},
                                                  {cd(0, 1e-4), cd(1e-4, 0)},
                                                  {cd(15, -2), cd(15, -2)}};
    for (const auto& [a, b] : cases) {
        const cd exact = TriangleQuadrature(a, b);
        const cd got = bs::TrianglePhaseIntegral(a, b);
        EXPECT_LT(std::abs(got - exact), 1e-10) << "alpha " << a << " beta " << b;
    }
    // Symmetric, and 1/2 (the triangle's area) at zero phase.
    EXPECT_NEAR(std::abs(bs::TrianglePhaseIntegral(0.0, 0.0) - 0.5), 0.0, 1e-15);
    EXPECT_LT(std::abs(bs::TrianglePhaseIntegral(1.0, 4.0) - bs::TrianglePhaseIntegral(4.0, 1.0)),
              1e-14);
}

TEST(Wave, ParsesCoherenceAndIntegrators) {
    EXPECT_DOUBLE_EQ(bs::ParseCoherence("sun"), 50.0 / 6.0);
    EXPECT_DOUBLE_EQ(bs::ParseCoherence("none"), 0.0);
    EXPECT_DOUBLE_EQ(bs::ParseCoherence("8.3um"), 8.3);
    EXPECT_THROW(bs::ParseCoherence("-1"), microscatter::InvalidArgument);
    EXPECT_THROW(bs::ParseCoherence("lots"), microscatter::InvalidArgument);
    EXPECT_EQ(bs::ParseWaveIntegrator("MC"), bs::WaveIntegrator::kMonteCarlo);
    EXPECT_THROW(bs::ParseWaveIntegrator("fft"), microscatter::InvalidArgument);
}

// A flat interface under a Gaussian beam: the energy in each hemisphere is
// the Fresnel R and T up to the second-order spread of the obliquity factors
// across the beam's angular width (FlatWindowEnergy, computed here
// independently from the far field of the Gaussian). The facet integral
// matches it to 1e-3 (the window's linearisation over facets of σ, the
// Poisson error of sampling the peak at its own width); the peak sits at the
// specular (refracted) direction.
TEST(Wave, FlatMirrorSendsItsReflectanceToTheSpecularPeak) {
    const mg::Mesh flat = Heightfield([](double, double) { return 0.0; }, 16.0, 16.0, 1, 1);
    for (double theta : {0.0, 30.0, 60.0}) {
        const auto t = bs::Simulate(flat, bs::Material::Mirror(0.8), WaveOptions(theta, 2.0, 64));
        const bs::Slice& s = t.slices.at(0);
        const double expected = FlatWindowEnergy(theta, 2.0, 0.5, 1.0, 1.0, false, std::sqrt(0.8));
        EXPECT_NEAR(expected, 0.8, theta < 1 ? 1e-6 : 0.01) << theta;
        EXPECT_NEAR(s.energy.reflected_direct, expected, 1e-3) << theta;
        const double sx = -std::sin(theta * kPi / 180.0);
        EXPECT_NEAR(EnergyNear(t, s, true, sx, 0.15), expected, 1e-3) << theta;
        EXPECT_EQ(s.energy.transmitted_direct, 0.0);
        // All of it is coherent (the mean surface is the surface; the window
        // lies within the patch, so its unclipped transform is exact to
        // 1e-3), and nothing is masked.
        EXPECT_NEAR(s.wave.coherent_reflected, s.energy.reflected_direct, 1e-3) << theta;
        EXPECT_EQ(s.wave.coherent_transmitted, 0.0);
        EXPECT_EQ(s.wave.masked_wave, 0.0);
        EXPECT_EQ(s.wave.masked_geometric, 0.0);
    }
    // A periodic tile smaller than the window: its copies within 4.3 σ carry
    // the window (constant across each facet of σ/2 there).
    const mg::Mesh tile = Heightfield([](double, double) { return 0.0; }, 3.0, 3.0, 1, 1, true);
    bs::SimulationOptions o = WaveOptions(30.0, 2.0, 64);
    o.boundary = bs::Boundary::kPeriodic;
    const auto t = bs::Simulate(tile, bs::Material::Mirror(0.8), o);
    EXPECT_NEAR(t.slices.at(0).energy.reflected_direct,
                FlatWindowEnergy(30.0, 2.0, 0.5, 1.0, 1.0, false, std::sqrt(0.8)), 2e-3);
}

TEST(Wave, FlatDielectricSplitsIntoFresnelReflectanceAndTransmittance) {
    const mg::Mesh flat = Heightfield([](double, double) { return 0.0; }, 16.0, 16.0, 1, 1);
    const bs::Material glass = bs::Material::Parse("dielectric:1.5");
    for (double theta : {0.0, 45.0}) {
        const auto t = bs::Simulate(flat, glass, WaveOptions(theta, 2.0, 64));
        const bs::Slice& s = t.slices.at(0);
        const auto f = microscatter::spectral::FresnelReflectanceTransmittance(
            std::cos(theta * kPi / 180.0), 1.0, 1.5);
        const double r = FlatWindowEnergy(theta, 2.0, 0.5, 1.0, 1.5, false);
        const double tr = FlatWindowEnergy(theta, 2.0, 0.5, 1.0, 1.5, true);
        // The obliquity spread matters most where r is small: +1.5 % of R at
        // 45° for this 2 µm beam (it vanishes as σ grows).
        EXPECT_NEAR(r, f.Reflectance(), 0.02 * f.Reflectance()) << theta;
        EXPECT_NEAR(tr, f.Transmittance(), 0.01) << theta;
        EXPECT_NEAR(s.energy.reflected_direct, r, 1e-3) << theta;
        EXPECT_NEAR(s.energy.transmitted_direct, tr, 1e-3) << theta;
        // The refracted peak at sinθt = sinθi/1.5 (direction cosine −sinθt).
        const double xt = -std::sin(theta * kPi / 180.0) / 1.5;
        EXPECT_NEAR(EnergyNear(t, s, false, xt, 0.15), tr, 1e-3) << theta;
    }
    // From inside: below the critical angle (41.8°) R and T; past it all reflected.
    for (double theta : {20.0, 50.0}) {
        bs::SimulationOptions o = WaveOptions(theta, 2.0, 64);
        o.incident[0].from_below = true;
        const auto t = bs::Simulate(flat, glass, o);
        const bs::Slice& s = t.slices.at(0);
        EXPECT_NEAR(s.energy.reflected_direct, FlatWindowEnergy(theta, 2.0, 0.5, 1.5, 1.0, false),
                    1e-3)
            << theta;
        EXPECT_NEAR(s.energy.transmitted_direct, FlatWindowEnergy(theta, 2.0, 0.5, 1.5, 1.0, true),
                    1e-3)
            << theta;
    }
    const auto f = microscatter::spectral::FresnelReflectanceTransmittance(
        std::cos(50.0 * kPi / 180.0), 1.5, 1.0);
    EXPECT_DOUBLE_EQ(f.Reflectance(), 1.0);
}

// Fractions of the flux per diffraction order along x: each upper-hemisphere
// bin goes to the order m whose direction cosine −sinθi + mλ/Λ is nearest
// its centre (orders −order_max..order_max).
std::vector<double> OrderEnergies(const bs::BsdfTable& t, const bs::Slice& s, double x0,
                                  double spacing, int order_max) {
    std::vector<double> e(std::size_t(2 * order_max + 1), 0.0);
    for (std::size_t b = 0; b < t.grid.bins_per_hemisphere(); ++b) {
        const bs::Direction d = t.grid.Centre(b);
        const int m = int(std::lround((d.x - x0) / spacing));
        if (std::abs(m) <= order_max) {
            e[std::size_t(m + order_max)] += s.Value(b) * t.grid.projected_solid_angle();
        }
    }
    return e;
}

// h = A sin(2πx/Λ) on a mirror, small slope (2πA/Λ = 0.16): order m leaves
// at sinθm = sinθi + mλ/Λ (direction cosine −sinθi + mλ/Λ along x here).
// Two references: (1) the model's own order efficiencies for the infinite
// grating, η_m = ½Σ_pol |c_m|²/(cosθi cosθm) with c_m the period's mean of
// a(x)·e^{iQ·x}·dA/dx (amplitudes of wave.h at the local normal), by
// quadrature over the mesh's own 24 chords a period — the facet integral
// of the periodic tile under a window of σ = one period must match it to
// 1e-3 (at this σ the orders' peaks overlap by exp(−10) and their energies add) (the window's
// linearisation and the sampling of each order's peak); (2) the classical Kirchhoff
// result J_m²(kA(cosθi + cosθm)) (Beckmann & Spizzichino), which drops the
// slope-dependent obliquity and which a Meep FDTD check found within 0.01
// per order of the full-wave answer (../../shared/REFERENCES.md): 0.01.
TEST(Wave, SinusoidalGratingOrdersFollowKirchhoff) {
    // One period as a periodic tile: the window's σ spans it, so the plane
    // integral is the Poisson sum over the reciprocal lattice (wave.h).
    const double period = 2.0, amplitude = 0.05, lambda = 0.5;
    std::vector<std::pair<double, double>> xz;
    const int per_period = 24;
    for (int i = 0; i <= per_period; ++i) {
        const double x = period * i / per_period;
        xz.push_back({x, amplitude * std::sin(2 * kPi * x / period)});
    }
    mg::Mesh grating = Profile(xz, period, 1);
    grating.tiling.periodic = true;
    const double k = 2 * kPi / lambda;
    for (double theta : {0.0, 20.0}) {
        bs::SimulationOptions o = WaveOptions(theta, 2.0, 25);
        o.boundary = bs::Boundary::kPeriodic;
        const auto t = bs::Simulate(grating, bs::Material::Mirror(1.0), o);
        const bs::Slice& s = t.slices.at(0);
        const double si = std::sin(theta * kPi / 180.0), ci = std::cos(theta * kPi / 180.0);
        // 25 bins a side: the orders (0.25 apart) lie within 0.2 bin of bin
        // centres, so the nearest-order split cuts each peak 4 of its σ out.
        const std::vector<double> e = OrderEnergies(t, s, -si, lambda / period, 4);
        double total = 0.0;
        for (int m = -3; m <= 3; ++m) {
            const double xm = -si + m * lambda / period;
            if (std::abs(xm) >= 0.9) continue;
            const double cm = std::sqrt(1 - xm * xm);
            // (1) quadrature over one period of the mesh's profile (the
            // sinusoid's chords, so that only the integration is compared).
            Pol c{0.0, 0.0};
            const int steps = per_period * 200;
            for (int q = 0; q < steps; ++q) {
                const double x = period * (q + 0.5) / steps;
                const int seg = q / 200;
                const double xa = period * seg / per_period, xb = period * (seg + 1) / per_period;
                const double za = amplitude * std::sin(2 * kPi * xa / period);
                const double zb = amplitude * std::sin(2 * kPi * xb / period);
                const double dh = (zb - za) / (xb - xa);
                const double h = za + dh * (x - xa);
                const double norm = std::sqrt(1 + dh * dh);
                const double cos_i = (-dh * si + ci) / norm, mo = (-dh * xm + cm) / norm;
                const Pol a = ReflectionAmplitude(-1.0, 1.0, cos_i, mo);
                // Q·x with Q = −k(ωi + ωm), ωi = (si, 0, ci), ωm = (xm, 0, cm).
                const cd ph =
                    std::polar(1.0, -k * ((si + xm) * x + (ci + cm) * h)) * norm / double(steps);
                c.s += a.s * ph;
                c.p += a.p * ph;
            }
            const double model = 0.5 * (std::norm(c.s) + std::norm(c.p)) / (ci * cm);
            const double j = std::cyl_bessel_j(std::abs(m), k * amplitude * (ci + cm));
            const double got = e[std::size_t(m + 4)];
            EXPECT_NEAR(got, model, 1e-3) << "theta " << theta << " order " << m;
            EXPECT_NEAR(got, j * j, 0.01) << "theta " << theta << " order " << m;
            total += got;
        }
        EXPECT_NEAR(s.energy.reflected_direct, 1.0, 0.01) << theta;
        EXPECT_NEAR(total, s.energy.reflected_direct, 1e-3) << theta;
    }
}

// Duty 1/2, depth λ/4 at normal incidence, vertical walls: phase difference
// 2kd = π, so the zeroth order vanishes and the odd orders carry 4/(mπ)²
// (0.405, 0.045), the even ones nothing (../../shared/REFERENCES.md). The
// period (8 λ) keeps the third order at 22°, where the obliquity (+0.3 %)
// and the phase depth's change with angle (−0.3 %) cancel; the walls' shadow
// there (0.05 µm) is finer than the facets, whose centroids decide their
// visibility. 47 bins a side put the orders within 0.06 bin of bin centres, so
// the nearest-order split cuts each peak 4.4 of its σ out: below 2e-3.
TEST(Wave, BinaryGratingOfPhaseDepthPiHasNoZerothOrder) {
    const double period = 4.0, lambda = 0.5, depth = lambda / 4, length = 32.0;
    std::vector<std::pair<double, double>> xz;
    for (int p = 0; p < int(length / period); ++p) {
        const double x0 = p * period;
        xz.push_back({x0, 0.0});
        xz.push_back({x0 + period / 4, 0.0});
        xz.push_back({x0 + period / 4, depth});
        xz.push_back({x0 + 3 * period / 4, depth});
        xz.push_back({x0 + 3 * period / 4, 0.0});
    }
    xz.push_back({length, 0.0});
    const mg::Mesh grating = Profile(xz, length, 1);
    const auto t = bs::Simulate(grating, bs::Material::Mirror(1.0), WaveOptions(0.0, 4.0, 47));
    const bs::Slice& s = t.slices.at(0);
    const std::vector<double> e = OrderEnergies(t, s, 0.0, lambda / period, 3);
    EXPECT_LT(e[3], 2e-3);
    for (int m : {-1, 1}) EXPECT_NEAR(e[std::size_t(3 + m)], 4 / (kPi * kPi), 2e-3) << m;
    for (int m : {-2, 2}) EXPECT_LT(e[std::size_t(3 + m)], 2e-3) << m;
    for (int m : {-3, 3}) EXPECT_NEAR(e[std::size_t(3 + m)], 4 / (9 * kPi * kPi), 2e-3) << m;
}

TEST(Wave, RejectsBadOptions) {
    const mg::Mesh flat = Heightfield([](double, double) { return 0.0; }, 16.0, 16.0, 1, 1);
    bs::SimulationOptions o = WaveOptions(0.0, -1.0, 16);
    EXPECT_THROW(bs::Simulate(flat, bs::Material::Mirror(1.0), o), microscatter::InvalidArgument);
    o = WaveOptions(0.0, 2.0, 16);
    o.wave.direction_subsamples = 100;
    EXPECT_THROW(bs::Simulate(flat, bs::Material::Mirror(1.0), o), microscatter::InvalidArgument);
    o = WaveOptions(10.0, 2.0, 16);
    o.incident[0].from_below = true;
    EXPECT_THROW(bs::Simulate(flat, bs::Material::Mirror(1.0), o), microscatter::InvalidArgument);
}

// The thesis' Monte Carlo estimator against the facet integral on the flat
// mirror: per bin its estimate of |I|² has the standard error it reports
// (the differences over the peak's bins, in units of that error, have an RMS
// near 1: 0.5..2 over its dozen bins), and the peak's energy agrees within 5 of its
// summed standard errors plus the noise floor (1/U of each term's mean
// square per bin, U samples per bin, summed over the region's bins).
TEST(Wave, MonteCarloAgreesWithTheFacetIntegralWithinItsStandardError) {
    const mg::Mesh flat = Heightfield([](double, double) { return 0.0; }, 16.0, 16.0, 1, 1);
    bs::SimulationOptions o = WaveOptions(30.0, 2.0, 32);
    const auto exact = bs::Simulate(flat, bs::Material::Mirror(1.0), o);
    o.wave.integrator = bs::WaveIntegrator::kMonteCarlo;
    o.samples = 3000 * 812;  // 3000 per bin of the upper hemisphere (812 bins)
    const auto mc = bs::Simulate(flat, bs::Material::Mirror(1.0), o);
    const bs::Slice& a = exact.slices.at(0);
    const bs::Slice& b = mc.slices.at(0);
    double peak = 0.0;
    for (std::size_t k = 0; k < a.direct.size(); ++k) peak = std::max(peak, a.Value(k));
    double chi2 = 0.0, diff = 0.0, se2 = 0.0;
    int n = 0;
    for (std::size_t k = 0; k < a.direct.size(); ++k) {
        if (a.Value(k) < 2e-3 * peak) continue;
        ASSERT_GT(b.standard_error[k], 0.0f);
        const double z = (b.Value(k) - a.Value(k)) / b.standard_error[k];
        chi2 += z * z;
        diff += b.Value(k) - a.Value(k);
        se2 += double(b.standard_error[k]) * b.standard_error[k];
        ++n;
    }
    ASSERT_GE(n, 8);
    const double rms = std::sqrt(chi2 / n);
    EXPECT_GT(rms, 0.5);
    EXPECT_LT(rms, 2.0);
    const double omega = exact.grid.projected_solid_angle();
    EXPECT_LT(std::abs(diff) * omega, 5.0 * std::sqrt(se2) * omega + 0.02);
    // Its coherent part (the mean field from the same samples): all of a
    // flat mirror's light, as the facet integral's, within the same bound.
    EXPECT_NEAR(b.wave.coherent_reflected, a.wave.coherent_reflected,
                5.0 * std::sqrt(se2) * omega + 0.02);
    EXPECT_GT(b.samples, 0u);
    // Ten samples a bin: the noise swamps the slice, and the tool says so
    // (at 3000 its floor, removed in expectation, is still about the flux:
    // the peak is right, the faint background is noise).
    o.samples = 10 * 812;
    const auto poor = bs::Simulate(flat, bs::Material::Mirror(1.0), o);
    EXPECT_NE(poor.metadata.notes.find("its noise carries"), std::string::npos)
        << poor.metadata.notes;
}

// A Gaussian random rough mirror (a periodic 4 µm tile, Sq 30 nm, correlation
// 0.5 µm; normal incidence, λ = 500 nm): the coherent specular order carries
// |c|² of the flux, c = ⟨e^{i q_z h}⟩ the projected-area mean over the tile
// (at normal incidence the model's amplitude times dA is exactly dA′), which
// for the ensemble is exp(−g/2), g = (4π Sq/λ)² (Beckmann & Spizzichino);
// one tile holds only ~20 correlation areas, so the test compares with the
// tile's own c, by a fine quadrature of its piecewise-linear surface: 2e-3
// (the orders' peaks, 4.4 σ apart at the nearest-order split). The other
// orders carry the rest of the flux.
TEST(Wave, RoughSurfaceCoherentSpecularIsTheTilesMeanPhase) {
    const double l = 4.0, sq = 0.03, corr = 0.5, lambda = 0.5;
    const mg::Mesh tile = microscatter::test::RoughTile(l, sq, corr, 200, 11, 32);
    bs::SimulationOptions o = WaveOptions(0.0, 4.0, 47);
    o.boundary = bs::Boundary::kPeriodic;
    const auto t = bs::Simulate(tile, bs::Material::Mirror(1.0), o);
    const bs::Slice& s = t.slices.at(0);
    // The tile's mean phase over its triangles (the mesh's own heights, each
    // triangle sampled at 136 points of a barycentric grid).
    const double qz = 4 * kPi / lambda;
    cd mean = 0.0;
    double count = 0.0;
    for (const auto& tri : tile.triangles) {
        const auto& p0 = tile.positions[tri[0]];
        const auto& p1 = tile.positions[tri[1]];
        const auto& p2 = tile.positions[tri[2]];
        const int m = 16;
        for (int i = 0; i < m; ++i) {
            for (int j = 0; i + j < m; ++j) {
                const double u = (i + 1.0 / 3.0) / m, v = (j + 1.0 / 3.0) / m;
                const double z = (1 - u - v) * p0.z + u * p1.z + v * p2.z;
                mean += std::polar(1.0, qz * z);
                count += 1.0;
                if (i + j + 1 < m) {  // the upside-down cell beside it
                    const double u2 = (i + 2.0 / 3.0) / m, v2 = (j + 2.0 / 3.0) / m;
                    const double z2 = (1 - u2 - v2) * p0.z + u2 * p1.z + v2 * p2.z;
                    mean += std::polar(1.0, qz * z2);
                    count += 1.0;
                }
            }
        }
    }
    mean /= count;
    double coherent = 0.0, total = 0.0;
    const double spacing = lambda / l;
    for (std::size_t b = 0; b < t.grid.bins_per_hemisphere(); ++b) {
        const bs::Direction d = t.grid.Centre(b);
        const double e = s.Value(b) * t.grid.projected_solid_angle();
        total += e;
        if (std::lround(d.x / spacing) == 0 && std::lround(d.y / spacing) == 0) coherent += e;
    }
    EXPECT_NEAR(coherent, std::norm(mean), 2e-3);
    // The coherent part the model stores is that order alone (the tile's
    // mean field: no neighbouring orders' tails), and the rest is diffracted.
    EXPECT_NEAR(s.wave.coherent_reflected, std::norm(mean), 1e-3);
    EXPECT_GT(s.energy.reflected_direct - s.wave.coherent_reflected, 0.3);
    EXPECT_NEAR(total, s.energy.reflected_direct, 1e-6);  // bins stored as float
    EXPECT_NEAR(total, 1.0, 0.01);  // a mirror, slopes ~0.1: Kirchhoff conserves to ~1e-2
    // And the tile is a fair draw: its coherent part lies within a factor 2 of
    // the ensemble's exp(−g) (g = 0.57 here).
    const double g = std::pow(4 * kPi * sq / lambda, 2);
    EXPECT_GT(std::norm(mean), 0.5 * std::exp(-g));
    EXPECT_LT(std::norm(mean), 2.0 * std::exp(-g));
}

// C5 Eq 20 on V-grooves of 40° walls under normal incidence (a mirror, no
// window): every wall's mirror ray leaves at 80° from the normal, 10° above
// the horizon; from the lower part of a wall it meets the groove's other
// wall, from the upper part it clears the next ridge: depths above
// 2·tan 10°/(tan 40° + tan 10°) = 0.347 of the wall escape, so geometric
// optics masks 0.653 of the first bounce (walls cut into 32 strips, whose
// centroids decide: to ±0.02). Wave optics sends light toward the same
// masked directions around 80°, spread by diffraction over λ/(wall width):
// for a groove of 40 µm (walls 26 µm, 52 λ) it agrees with geometric optics,
// so f_lost is small (one groove, 20 µm long: without a window the whole
// patch is coherent and its peaks, λ/L wide, must stay resolvable); for grooves of 2 µm (walls 2.6
// λ) the spread reaches visible directions and the horizon, and f_lost says how much of the first
// bounce the model mis-assigns.
TEST(Wave, MaskedDiffractedLightOfVGrooves) {
    auto grooves = [](double pitch, int count, int strips, double wall_deg = 40.0) {
        const double depth = 0.5 * pitch * std::tan(wall_deg * kPi / 180.0);
        std::vector<std::pair<double, double>> xz;
        for (int k = 0; k < count; ++k) {
            for (int i = 0; i < 2 * strips; ++i) {
                const double u = double(i) / strips;  // 0..2 across the groove
                xz.push_back({(k + 0.5 * u) * pitch, -depth * (u <= 1.0 ? u : 2.0 - u)});
            }
        }
        xz.push_back({count * pitch, 0.0});
        return Profile(xz, 0.5 * pitch, 1);
    };
    const double tan10 = std::tan(10.0 * kPi / 180.0), tan40 = std::tan(40.0 * kPi / 180.0);
    const double masked = 1.0 - 2.0 * tan10 / (tan40 + tan10);
    double lost_large = 0.0, lost_small = 0.0;
    for (double pitch : {40.0, 2.0}) {
        bs::SimulationOptions o = WaveOptions(0.0, 0.0, 64);
        const auto t = bs::Simulate(grooves(pitch, 1, 32), bs::Material::Mirror(1.0), o);
        const bs::Slice& s = t.slices.at(0);
        EXPECT_NEAR(s.wave.masked_geometric, masked, 0.02) << pitch;
        EXPECT_GE(s.wave.masked_wave, 0.0);
        (pitch > 10 ? lost_large : lost_small) = s.wave.lost();
        EXPECT_NE(t.metadata.notes.find("f_lost"), std::string::npos);
    }
    // Walls of 60°: the mirror rays point 30° below the horizon, into the
    // surface; no outgoing bin could hold them, so Eq 20 has nothing to
    // compare there (the path tracer carries them on).
    const auto steep = bs::Simulate(grooves(40.0, 1, 32, 60.0), bs::Material::Mirror(1.0),
                                    WaveOptions(0.0, 0.0, 32));
    EXPECT_EQ(steep.slices.at(0).wave.masked_geometric, 0.0);
    EXPECT_LT(std::abs(lost_large), 0.01);  // measured 4e-4
    EXPECT_LT(lost_small, -0.2);            // measured -0.34
}
