// Which model a surface needs (thesis C5 §1, §4, §7; thesis §3.1.5-3.1.6):
// the scales of the microgeometry against the wavelengths and the coherence
// area, and the weight of multiple scattering, decide between geometric and
// wave optics for the first bounce (G*/W*) and between single and multiple
// scattering (*S/*M). The cheapest adequate mode is recommended, with the
// figures and reasons behind it, and with warnings where the methods are
// known to fail.
#pragma once

#include <string>
#include <vector>

#include "microscatter/bsdf/material.h"
#include "microscatter/bsdf/simulate.h"
#include "microscatter/microgeom/mesh.h"

namespace microscatter::bsdf {

struct ModelAnalysis {
    Mode recommended = Mode::kGM;
    std::vector<std::string> reasons;   // why this mode, one line each
    std::vector<std::string> warnings;  // where the chosen or any model is known to fail

    double wavelength_min_nm = 0.0, wavelength_max_nm = 0.0;
    double sq_um = 0.0;                // rms height (ISO 25178 Sq of the up-facing surface)
    double feature_um = 0.0;           // typical curvature diameter (median over turning edges)
    double feature_wavelengths = 0.0;  // feature_um / longest wavelength in the incident medium
    // Rayleigh roughness g = (4π Sq cosθi/λ)² at the shortest wavelength and
    // the most oblique incidence asked for: the coherent specular part is
    // exp(−g) of the reflectance (optically smooth for g ≪ 1).
    double rayleigh_g = 0.0;
    // Kirchhoff's tangent-plane criterion (thesis Eq 3.18), 4π r_e cosθ / λ
    // with r_e half the typical feature and the longest wavelength: valid ≫ 1.
    double kirchhoff = 0.0;
    // The first bounce's share of the flux (GS), and so 1 − it: the weight of
    // multiple scattering (largest over the incident directions).
    double single_scattering = 1.0;
    double multiple_weight = 0.0;
    double coherence_length_um = 0.0;  // 6σ of the window (0: none)
    double patch_um = 0.0;             // the footprint's larger side
    bool periodic = false;
    // A periodic tile under a window that spans it diffracts as a grating:
    // its orders lie λ/P apart in direction cosine (longest wavelength,
    // larger side); 0 when open or the window is narrower than the tile.
    double order_spacing = 0.0;
    // A grating inside the patch, open or periodic: the strongest line of the
    // top surface's height spectrum (Hann-windowed for an open patch) at a
    // frequency the coherence window resolves (at least 3 line widths from
    // the zero order: 1/(2π σ), or 1/patch without a window), when the line
    // and its harmonics hold at least 40 % of the height variance and its peak
    // stands 100 times above the ring of the spectrum around it. The period
    // is 0 when no line qualifies; the fraction is reported either way.
    double grating_period_um = 0.0;
    double grating_amplitude_um = 0.0;   // of the fundamental sinusoid
    double grating_line_fraction = 0.0;  // of the height variance in its line and harmonics
    // λ/period in direction cosine at the longest wavelength (0: no grating).
    // Resolved orders (more than half a bin apart) with a phase modulation
    // 2kA of at least 0.1 rad ask for wave optics.
    double grating_order_spacing = 0.0;
};

// Analyses mesh and material for options' incident directions, wavelengths
// (empty: 380-780 nm) and coherence window. trace: estimate the multiple
// scattering weight with a short GS trace (65536 paths a direction);
// otherwise it is not measured and the recommendation assumes the
// requested mode's scattering order. InvalidArgument as Simulate for bad
// options or geometry.
ModelAnalysis AnalyzeModel(const microgeom::Mesh& mesh, const Material& material,
                           const SimulationOptions& options, bool trace = true);

}  // namespace microscatter::bsdf
