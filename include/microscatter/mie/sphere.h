// Lorenz–Mie scattering by a homogeneous sphere.
//
// Conventions. The relative refractive index m = n_particle / n_host is
// written n + ik with k >= 0 absorbing, as in spectral/ior.h (time dependence
// exp(-iωt), Bohren & Huffman 1983). Codes that use exp(+iωt) (Wiscombe's
// MIEV0, miepython) write the same sphere as n - ik: every function here reads
// the imaginary part's magnitude as the absorption, so both spellings give the
// same efficiencies; gain media are not modelled. The scattering amplitudes
// S1, S2 and the coefficients a_n, b_n are returned in the exp(-iωt)
// convention (the complex conjugates of MIEV0's).
//
// The size parameter x = 2π r n_host / λ (λ the vacuum wavelength) is > 0.
#pragma once

#include <complex>
#include <vector>

namespace microscatter::mie {

// Number of terms of the series: Wiscombe (1980), "Improved Mie scattering
// algorithms", Appl. Opt. 19, 1505, Eq. (1): x + 4x^(1/3) + 1 for x <= 8,
// x + 4.05x^(1/3) + 2 for 8 < x < 4200, x + 4x^(1/3) + 2 above; at least 2.
int WiscombeTermCount(double x);

// a_n, b_n for n = 1..N (a[0] is a_1), Bohren & Huffman Eq. (4.88) with the
// logarithmic derivative D_n(mx) (their Eq. 4.89). D_n comes from a downward
// recurrence seeded by Lentz's (1976) continued fraction above the term count,
// ψ_n(x) from a downward (Miller) recurrence normalised to sin x, χ_n(x) from
// an upward one. For |m|x < 0.1 (and x < 0.1) they are Wiscombe's
// small-particle series (1980, Eqs. 4–7: a_1, b_1, a_2; relative error about
// 1e-6 at the switch), with the radiative reaction added to b_1 and a_2.
struct MieCoefficients {
    std::vector<std::complex<double>> a;
    std::vector<std::complex<double>> b;
    bool small_particle_series = false;
};

// InvalidArgument unless x is finite and in (0, 2e5], m is finite with
// Re(m) >= 0 and 0 < |m| <= 1e4 and |m|x <= 2e6 (the continued fraction and
// the recurrences are run that far).
MieCoefficients ComputeMieCoefficients(std::complex<double> m, double x);

struct MieEfficiencies {
    double qext = 0.0;   // extinction efficiency Cext / (π r²)
    double qsca = 0.0;   // scattering efficiency
    double qabs = 0.0;   // qext - qsca
    double qback = 0.0;  // backscattering efficiency 4π/k² |S(180°)|² / (π r²)
    double g = 0.0;      // asymmetry parameter <cos θ>
    int terms = 0;       // N
};

// Bohren & Huffman Eqs. (4.61), (4.62), (4.74) and the backscattering sum.
MieEfficiencies EfficienciesFromCoefficients(const MieCoefficients& coefficients, double x);
MieEfficiencies SphereEfficiencies(std::complex<double> m, double x);

struct ScatteringAmplitudes {
    std::complex<double> s1;  // perpendicular
    std::complex<double> s2;  // parallel
};

// S1, S2 at cos θ = mu[i] (each in [-1, 1]), Bohren & Huffman Eq. (4.74)
// (MIEV0's normalisation): S(0) = Σ (2n+1)(a_n + b_n)/2, Qext = 4 Re S(0)/x².
std::vector<ScatteringAmplitudes> SphereAmplitudes(std::complex<double> m, double x,
                                                   const std::vector<double>& mu);

// The phase function p(cos θ) per steradian for unpolarised light,
// (|S1|² + |S2|²) / (2π x² Qsca): ∫ p dΩ = 1 and ∫ p cos θ dΩ = g.
std::vector<double> PhaseFunction(std::complex<double> m, double x, const std::vector<double>& mu);

// Cross sections of one sphere of radius r in a host of index n_host
// (n + ik, k >= 0), at a vacuum wavelength. A non-absorbing host gives
// C = Q π r². An absorbing host follows Frisvad, Christensen & Jensen (2007),
// "Computing the scattering properties of participating media using
// Lorenz–Mie theory", ACM TOG 26(3) 60, Eqs. (21)–(24): complex size
// parameter x = 2π r n_host / λ, Csca = λ² e^(−α) α² / (2π |n_host|²
// · 2(1 + (α − 1)e^α)) Σ (2n+1)(|a_n|² + |b_n|²) with α = 4π r Im(n_host)/λ,
// Cext = λ²/(2π) Re Σ (2n+1)(a_n + b_n)/n_host², g from the same coefficients;
// the host's own absorption is not included. The host's Im(x) must stay below
// 50 (beyond that the scattered field is extinguished inside one radius).
struct CrossSections {
    double ext_um2 = 0.0;
    double sca_um2 = 0.0;
    double abs_um2 = 0.0;
    double g = 0.0;
};
CrossSections SphereCrossSections(std::complex<double> n_particle, std::complex<double> n_host,
                                  double radius_um, double wavelength_nm);

}  // namespace microscatter::mie
