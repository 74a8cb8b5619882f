// Wave optics for the first bounce (thesis C5 §3.3-§4, Eqs 13-19; thesis
// §3.1.4-3.1.6): the scalar Kirchhoff integrals of reflection (Eq 17) and
// transmission (Eq 18) over the explicit microgeometry, with ray-traced
// shadowing and masking (Sancer) and a Gaussian coherence window (C5 §4).
//
// The model, per incident direction ωi, wavelength λ (in vacuum) and outgoing
// direction ωo, with k0 = 2π/λ, n1 the index of the medium the light comes
// from and n_o that of the medium ωo points into:
//
//   I(ωo) = ∫ w(x) V(x,ωi) V(x,ωo) a(x,ωo) e^{i(k1 − k2)·x} dA      (surface)
//   f(ωi,ωo) = n_o² |I|² / (λ² · W2 · cosθi · |cosθo|),  W2 = ∫ w² dA'
//
// with k1 = −n1 k0 ωi, k2 = n_o k0 ωo, w the coherence window on the
// reference plane, and the amplitude a of C5 Eqs 13/14 normalised so that a
// flat interface puts exactly its Fresnel reflectance R (transmittance T)
// into the specular (refracted) direction: for a facet of normal m facing
// the light, cos_i = m·ωi,
//   reflection    a = [(1 − r)·cos_i − (1 + r)·(m·ωo)] / 2
//   transmission  a = √T · (cos_t − m·ωo)/2 · √(cos_i / cos_t)
// r the complex amplitude reflection coefficient at the facet's own angle
// of incidence (magnitude √R of the unpolarised reflectance, phase of r_s),
// T the power transmittance and cos_t the cosine of the refracted ray. At a
// stationary point (m the half vector) this gives the geometric-optics
// fraction (projected facet area · R or T) exactly, so wave and geometric
// optics agree where features are large (tested). C5 Eq 17 as printed
// divides by 2|n·k1|A (the perfect conductor's amplitude) and Eq 18 by
// 2|n·kt|A, which leave R + T ≠ 1 for a flat dielectric; the thesis
// normalises afterwards (§4), we normalise here and keep the option.
//
// f·cosθo integrated over the outgoing hemisphere is the fraction of the
// incident flux on the window that the first bounce sends there.
//
// Also computed (table.h: Slice::coherent, WaveTerms): the coherent part
// (C5 §4), I_coh = χ·W̃(q_t) with χ = ∫ w² V V a e^{i q_z z} dA / ∫ w² dA′
// the mean field of the surface (the tile's mean on a periodic tile) and
// W̃ the window's transform — all of a flat interface's light, exp(−g) of a
// rough one's; and C5 Eq 20's masked light: I with V(x,ωo) replaced by
// 1 − V (lit facets masked toward ωo) against geometric optics' first bounce
// that meets the surface again, their difference the masked diffracted light
// that the multiple-scattering term does not carry (f_lost).
#pragma once

#include <complex>
#include <string_view>

namespace microscatter::bsdf {

// How I(ωo) is evaluated.
//   kFacet        the closed-form integral of the plane-wave phase over each
//                 flat triangle (physical optics), visibility tested at its
//                 centroid toward each bin's centre, the window at its
//                 centroid; deterministic, cost triangles × bins × directions
//                 per bin × wavelengths (× the ~9 lattice orders within the
//                 window's reach on a periodic tile). Its phasor sums run on
//                 the host's threads or, with the OpenCL backend, in an
//                 OpenCL kernel (kernels/wave.cl), with the same formulas.
//   kOrders       periodic tiles under a window: the far field is the
//                 tile's reciprocal-lattice orders, each spread by the
//                 window's transform (the Poisson sum). Each order's tile
//                 integral T_G is evaluated once per wavelength and side —
//                 exactly linear in ωo for the amplitude, Chebyshev-
//                 interpolated in q_z across the window's reach (the
//                 interpolation error bounded, see wave.cpp), the
//                 visibility toward the order's own direction — and its
//                 Gaussian summed coherently into the bins. Cost orders ×
//                 nodes × triangles: 100-1000x below kFacet's.
//   kMonteCarlo   the thesis' estimator (C5 App. A): per progressive update
//                 one point on the projected area A' (distributed as the
//                 window) and one direction in each outgoing bin, summed into
//                 a phasor per bin; noise floor ~ 1/updates per bin.
//   kAuto         the cheapest integrator predicted (before the work: the
//                 plan's costs, a pilot run for Monte Carlo's noise) to meet
//                 WaveOptions::target_error within time_budget_s; if none
//                 does, the run is refused (InvalidArgument) naming what
//                 would make it affordable.
enum class WaveIntegrator { kAuto, kFacet, kMonteCarlo, kOrders };
// "auto", "facet", "mc", "orders"
std::string_view WaveIntegratorName(WaveIntegrator integrator);
// InvalidArgument listing the names for anything else.
WaveIntegrator ParseWaveIntegrator(std::string_view name);

// Sunlight's coherence length 50 µm (Hecht) as the window's σ = δc/6
// (C5 §4, after Werner et al. 2017).
constexpr double kSunCoherenceSigmaUm = 50.0 / 6.0;

struct WaveOptions {
    // σ of the Gaussian coherence window w(x) = exp(−|x − c|²/(2σ²)) centred on
    // the footprint, µm; 0: no window, the whole footprint is coherent.
    double coherence_sigma_um = kSunCoherenceSigmaUm;
    WaveIntegrator integrator = WaveIntegrator::kAuto;
    // Directions per axis at which each bin is evaluated (the bin's value is
    // their mean); 0: chosen from the window's angular scale so that a
    // diffraction peak is resolved (see wave.cpp).
    int direction_subsamples = 0;
    // kAuto: the relative L2 error of a slice's first bounce (over all its
    // bins and wavelengths) the chosen integrator must be predicted to meet,
    // in (0, 1); and the seconds a slice may take, > 0.
    double target_error = 0.01;
    double time_budget_s = 600.0;
    // Facet integral and per-order evaluator: trace visibility (toward each
    // bin's centre, per facet) for every other bin along each axis and take
    // the bins between from their traced neighbours where those agree
    // (wave.cpp): 3.2x fewer rays on HEMISPHERES, at a relative L2 error of
    // 2.5e-3 there (tested); false (default): a ray per bin and facet.
    bool share_visibility = false;
};

// Parses --coherence: "sun" (kSunCoherenceSigmaUm), "none" (0), or a length
// with unit "8.3um". InvalidArgument otherwise.
double ParseCoherence(std::string_view text);

// ∫∫_{u,v ≥ 0, u+v ≤ 1} e^{i(αu + βv)} du dv for complex α, β (an imaginary
// part is an exponential envelope), accurate where the closed form cancels
// (series there). The integral of e^{iQ·x} over a triangle a, b, c is
// 2·area·e^{iQ·a}·TrianglePhaseIntegral(Q·(b−a), Q·(c−a)).
std::complex<double> TrianglePhaseIntegral(std::complex<double> alpha, std::complex<double> beta);

}  // namespace microscatter::bsdf
