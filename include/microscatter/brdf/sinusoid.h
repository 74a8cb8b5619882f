// Masking and shadowing of a sinusoidal microstructure, the thesis' C4
// Appendix B. C4 defines only the geometrical attenuation G of its sinusoid
// model ("similar to the [ridged model of C3] with the main difference that we
// here use a different G"); it names no distribution D for it, so there is no
// sinusoid Brdf here, only G1 and its 2-D product form.
//
// Frame: the local frame of brdf.h (z = n, x = u, y = v). Lengths in any one
// unit (the result depends only on the slope amplitude 2πA/Λ).
#pragma once

#include "microscatter/brdf/brdf.h"

namespace microscatter::brdf {

// C4 App. B Eq 4–5 for the 1-D profile h(x) = A sin(2πx/Λ) (C4 writes A cos(kx);
// a phase shift, so G1 is the same): the fraction (in horizontal measure) of
// one period visible from a direction at angle theta_rad ∈ [0, π/2] from n
// (the sign of the angle does not matter: the profile is symmetric about a peak).
// With the ray slope s = cot θ, the tangent point x0 solves h'(x0) = s on the
// concave flank (Eq 4); if |s/(Ak)| ≥ 1 nothing is shadowed and G1 = 1.
// Otherwise the tangent line h(x0) + s(x − x0) meets the profile again at x1,
// the one root of the tangent-line gap in the monotone bracket
// (x0 − Λ, −x0] (found by bisection, to 1e-13 Λ), and G1 = 1 − |x1 − x0|/Λ.
// InvalidArgument for amplitude < 0, wavelength ≤ 0, non-finite values or
// theta_rad outside [0, π/2]. A flat profile (amplitude = 0) gives 1 at every
// angle; A > 0 at θ = π/2 gives 0.
double SinusoidG1(double theta_rad, double amplitude, double wavelength);

// The same for a direction ω (unit, ω.z > 0) projected onto the n–x plane
// (proj_x) or the n–y plane (!proj_x) before taking its angle from n.
double SinusoidG1Projected(const Vec3& w, bool proj_x, double amplitude, double wavelength);

// C4 App. B, 2-D extension for f(x, y) = A sin(2πx/Λx) sin(2πy/Λy):
// G1(ω) = G1(ω_x) G1(ω_y), ω_x and ω_y the projections of ω onto the n–u and
// n–v planes, each with the 1-D profile of amplitude A and its own wavelength.
double SinusoidG1_2D(const Vec3& w, double amplitude, double wavelength_u, double wavelength_v);

}  // namespace microscatter::brdf
