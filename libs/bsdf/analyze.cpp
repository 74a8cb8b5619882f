#include "microscatter/bsdf/analyze.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "microscatter/core/error.h"
#include "microscatter/microgeom/metrics.h"
#include "microscatter/spectral/spectrum.h"
#include "simulate_internal.h"

namespace microscatter::bsdf {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Diffraction shapes the scattering of features within some ten wavelengths
// (C5 §1, Fig. 1); twenty leaves a margin.
constexpr double kWaveFeatureWavelengths = 20.0;
// Below this Rayleigh g the coherent specular part (exp(−g) of R) is more
// than 1/8 of the reflection: geometric optics, which spreads it over the
// slopes, misses it.
constexpr double kWaveRayleighG = 2.0;
// A patch flat to this fraction of the shortest wavelength reflects
// specularly; geometric optics is exact for it.
constexpr double kFlatFraction = 1e-3;
// Multiple scattering carrying more than this share of the flux is modelled.
constexpr double kMultipleWeight = 0.01;
// Eq 3.18 asks 4π r_e cosθ ≫ λ: an order of magnitude.
constexpr double kKirchhoffMin = 10.0;
constexpr double kGrazingDeg = 80.0;

}  // namespace

ModelAnalysis AnalyzeModel(const microgeom::Mesh& mesh, const Material& material,
                           const SimulationOptions& options, bool trace) {
    ValidateOptions(options);
    ValidateGeometry(mesh, options);
    return detail::AnalyzeChecked(mesh, material, options, trace);
}

ModelAnalysis detail::AnalyzeChecked(const microgeom::Mesh& mesh, const Material& material,
                                     const SimulationOptions& options, bool trace) {
    ModelAnalysis a;
    std::vector<double> wavelengths = options.wavelengths_nm;
    if (wavelengths.empty()) {
        wavelengths = spectral::SpectralSampling::Uniform().wavelengths_nm();
    }
    a.wavelength_min_nm = *std::min_element(wavelengths.begin(), wavelengths.end());
    a.wavelength_max_nm = *std::max_element(wavelengths.begin(), wavelengths.end());
    double n_out = 1.0;
    for (double nm : wavelengths) n_out = std::max(n_out, material.OutsideIndex(nm));
    const double lambda_min = a.wavelength_min_nm * 1e-3 / n_out;  // µm, in the incident medium
    const double lambda_max =
        a.wavelength_max_nm * 1e-3 / material.OutsideIndex(a.wavelength_max_nm);
    double cos_min = 1.0, theta_max = 0.0;
    for (const auto& d : options.incident) {
        theta_max = std::max(theta_max, d.theta_deg);
        cos_min = std::min(cos_min, std::cos(d.theta_deg * kPi / 180.0));
    }

    try {
        a.sq_um = microgeom::MeshHeightStats(mesh).sq_um;
    } catch (const InvalidArgument&) {
        a.sq_um = 0.0;
    }
    a.feature_um = microgeom::SmallestFeatureFromCurvature(mesh, 0.5);
    a.feature_wavelengths = std::isfinite(a.feature_um) ? a.feature_um / lambda_max : INFINITY;
    const double g = 4.0 * kPi * a.sq_um * cos_min / lambda_min;
    a.rayleigh_g = g * g;
    a.kirchhoff = std::isfinite(a.feature_um)
                      ? 4.0 * kPi * 0.5 * a.feature_um * cos_min / lambda_max
                      : INFINITY;
    const microgeom::Box2 tile = mesh.tiling.tile;
    const microgeom::Box3 bounds = microgeom::Bounds(mesh);
    a.patch_um = tile.width() > 0.0 ? std::max(tile.width(), tile.height())
                                    : std::max(double(bounds.max.x - bounds.min.x),
                                               double(bounds.max.y - bounds.min.y));
    a.periodic = options.boundary ? *options.boundary == Boundary::kPeriodic : mesh.tiling.periodic;
    a.coherence_length_um = 6.0 * options.wave.coherence_sigma_um;

    const bool flat =
        a.sq_um < kFlatFraction * lambda_min && !(a.feature_wavelengths < kWaveFeatureWavelengths);
    bool wave = false;
    if (flat) {
        a.reasons.push_back(fmt::format(
            "the patch is flat to {:.2g} um (Sq), below 1/1000 of the shortest wavelength: it "
            "reflects and refracts specularly, which geometric optics computes exactly",
            a.sq_um));
    } else {
        if (a.feature_wavelengths < kWaveFeatureWavelengths) {
            wave = true;
            a.reasons.push_back(fmt::format(
                "features of {:.3g} um (typical curvature diameter) are {:.3g} wavelengths of "
                "{:.0f} nm: within {} wavelengths diffraction shapes the scattering (C5 Fig. 1)",
                a.feature_um, a.feature_wavelengths, a.wavelength_max_nm, kWaveFeatureWavelengths));
        }
        if (a.rayleigh_g < kWaveRayleighG) {
            wave = true;
            a.reasons.push_back(fmt::format(
                "Sq {:.3g} um gives a Rayleigh roughness g = (4 pi Sq cos(theta_i)/lambda)^2 = "
                "{:.3g}: a coherent specular part exp(-g) = {:.2g} of the reflectance remains, "
                "which geometric optics spreads over the slopes",
                a.sq_um, a.rayleigh_g, std::exp(-a.rayleigh_g)));
        }
        // A grating: the period, not the curvature, sets the diffraction of
        // a periodic surface with flat faces (a ridged or binary profile has
        // no curvature at all). Its orders are resolved, and geometric
        // optics smears them, when they lie more than half a bin apart.
        if (a.periodic && (a.coherence_length_um <= 0.0 || a.coherence_length_um >= a.patch_um)) {
            a.order_spacing = lambda_max / a.patch_um;
            const double bin = 2.0 / std::min(options.grid.width, options.grid.height);
            if (a.order_spacing > 0.5 * bin) {
                wave = true;
                a.reasons.push_back(fmt::format(
                    "the {:.3g} um tile repeats within the coherence window: a grating whose "
                    "orders lie {:.3g} apart in direction cosine, {:.2g} bins at this resolution, "
                    "which geometric optics smears into its slope distribution",
                    a.patch_um, a.order_spacing, a.order_spacing / bin));
            }
        }
        if (!wave) {
            a.reasons.push_back(fmt::format(
                "features of {:.3g} wavelengths and Rayleigh roughness g = {:.3g}: rough and "
                "large against the wavelength, so the first bounce is geometric optics'",
                a.feature_wavelengths, a.rayleigh_g));
        }
    }

    bool multiple = options.mode == Mode::kGM || options.mode == Mode::kWM;
    if (trace) {
        SimulationOptions gs = options;
        gs.mode = Mode::kGS;
        gs.samples = 65536;
        gs.grid = OutgoingGrid{8, 8};
        gs.wavelengths_nm = {0.5 * (a.wavelength_min_nm + a.wavelength_max_nm)};
        gs.target_error = 0.0;
        gs.time_budget_s = 0.0;
        gs.progress = nullptr;
        const BsdfTable t = SimulateChecked(mesh, material, gs);
        // GS ends a path at its second interaction and counts it as not traced.
        a.multiple_weight = 0.0;
        for (const Slice& s : t.slices) {
            a.multiple_weight = std::max(a.multiple_weight, s.energy.not_traced);
        }
        a.single_scattering = 1.0 - a.multiple_weight;
        multiple = a.multiple_weight > kMultipleWeight;
        a.reasons.push_back(fmt::format(
            "{:.3g} of the flux meets the surface more than once (a GS trace of 65536 paths a "
            "direction): {}",
            a.multiple_weight,
            multiple
                ? fmt::format("above {}, so multiple scattering is traced", kMultipleWeight)
                : fmt::format("below {}, so the first bounce alone suffices", kMultipleWeight)));
    }
    a.recommended = wave ? (multiple ? Mode::kWM : Mode::kWS) : (multiple ? Mode::kGM : Mode::kGS);

    // Where the methods are known to fail.
    if (theta_max > kGrazingDeg) {
        a.warnings.push_back(fmt::format(
            "near-grazing incidence (theta_i up to {:.3g} deg): shadowing dominates, the "
            "Kirchhoff tangent-plane approximation and the facets' visibility (tested at their "
            "centroids) lose accuracy",
            theta_max));
    }
    if (wave && a.kirchhoff < kKirchhoffMin) {
        a.warnings.push_back(fmt::format(
            "Kirchhoff's criterion 4 pi r_e cos(theta)/lambda = {:.3g} (thesis Eq 3.18) is not "
            ">> 1: features of radius {:.3g} um are too small for the tangent-plane "
            "approximation, so WS/WM are approximate here (a rigorous solver, e.g. FDTD, is the "
            "reference)",
            a.kirchhoff, 0.5 * a.feature_um));
    }
    if (wave && a.coherence_length_um > 0.0 && a.coherence_length_um > a.patch_um) {
        a.warnings.push_back(
            a.periodic
                ? fmt::format(
                      "the coherence window (6 sigma = {:.3g} um) spans {:.2g} copies of the "
                      "{:.3g} um tile: its period appears as grating orders {:.3g} apart in "
                      "direction cosine; if the real surface does not repeat at this period, "
                      "that is diffraction where none should be (C5 Fig. 3): use a tile of at "
                      "least the coherence length, or a smaller --coherence",
                      a.coherence_length_um, a.coherence_length_um / a.patch_um, a.patch_um,
                      lambda_max / a.patch_um)
                : fmt::format(
                      "the coherence window (6 sigma = {:.3g} um) is larger than the open "
                      "{:.3g} um patch: its edges diffract (fringes {:.3g} apart in direction "
                      "cosine); the result describes this finite patch",
                      a.coherence_length_um, a.patch_um, lambda_max / a.patch_um));
    }
    if (wave && options.wave.coherence_sigma_um <= 0.0 && !flat) {
        a.warnings.push_back(
            "no coherence window (--coherence none): the whole patch is taken as coherent, "
            "whatever its size; sunlight is coherent over about 50 um");
    }
    return a;
}

}  // namespace microscatter::bsdf
