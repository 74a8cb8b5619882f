#include "microscatter/bsdf/analyze.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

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

// A spectral line counts as a grating when it and its harmonics hold this
// share of the height variance (a 1D grating of any profile holds nearly all;
// a crossed sinusoid half along each of its two directions) and its peak
// stands this far above the background around it (rough surfaces' largest
// peaks stand some ln(N) ~ 10 times above their mean).
constexpr double kGratingLineFraction = 0.4;
constexpr double kGratingProminence = 100.0;
// A line is resolved from the zero order when it lies this many line widths
// from it: 1/(2 pi sigma) under a window of sigma (about 3 periods within
// 6 sigma), 1/patch without one.
constexpr double kGratingWidths = 3.0;
// Below this phase modulation 2kA (rad) the orders carry less than J1(0.1)^2
// = 0.25 % of the reflectance each: negligible against the specular.
constexpr double kGratingPhaseMin = 0.1;
// The top surface is sampled at a quarter of the shortest wavelength (periods
// down to lambda/2, the shortest that diffract at all) and at most this many
// samples a side.
constexpr int kMaxSpectrumSamples = 1024;

// The smallest n' >= n whose prime factors are 2, 3 and 5 (fast FFT sizes).
int SmoothSize(int n) {
    for (;; ++n) {
        int m = n;
        for (int p : {2, 3, 5}) {
            while (m % p == 0) m /= p;
        }
        if (m == 1) return n;
    }
}

// The top surface of the mesh over `footprint` on an nx × ny grid of cell
// centres: the highest up-facing triangle over each sample, what a
// profilometer sees. Samples no triangle covers take the mean of the others;
// an empty map when fewer than half are covered.
microgeom::Heightmap TopSurface(const microgeom::Mesh& mesh, const microgeom::Box2& footprint,
                                int nx, int ny) {
    const double px = footprint.width() / nx, py = footprint.height() / ny;
    std::vector<double> top(static_cast<std::size_t>(nx) * ny, -INFINITY);
    for (const microgeom::Triangle& t : mesh.triangles) {
        const microgeom::Vec3f& a = mesh.positions[t[0]];
        const microgeom::Vec3f& b = mesh.positions[t[1]];
        const microgeom::Vec3f& c = mesh.positions[t[2]];
        const double area2 = double(b.x - a.x) * (c.y - a.y) - double(b.y - a.y) * (c.x - a.x);
        if (!(area2 > 0.0)) continue;  // vertical or facing down: not the top surface
        const auto range = [](double lo, double hi, double o, double p, int n) {
            return std::pair<int, int>{
                std::max(0, static_cast<int>(std::ceil((lo - o) / p - 0.5))),
                std::min(n - 1, static_cast<int>(std::floor((hi - o) / p - 0.5)))};
        };
        const auto [i0, i1] =
            range(std::min({a.x, b.x, c.x}), std::max({a.x, b.x, c.x}), footprint.min_x, px, nx);
        const auto [k0, k1] =
            range(std::min({a.y, b.y, c.y}), std::max({a.y, b.y, c.y}), footprint.min_y, py, ny);
        for (int k = k0; k <= k1; ++k) {
            const double y = footprint.min_y + (k + 0.5) * py;
            for (int i = i0; i <= i1; ++i) {
                const double x = footprint.min_x + (i + 0.5) * px;
                // Barycentric coordinates; a sample on a shared edge may go to either face.
                const double wb = ((x - a.x) * (c.y - a.y) - (y - a.y) * (c.x - a.x)) / area2;
                const double wc = ((b.x - a.x) * (y - a.y) - (b.y - a.y) * (x - a.x)) / area2;
                const double wa = 1.0 - wb - wc;
                constexpr double kEps = -1e-9;
                if (wa < kEps || wb < kEps || wc < kEps) continue;
                double& z = top[static_cast<std::size_t>(k) * nx + i];
                z = std::max(z, wa * a.z + wb * b.z + wc * c.z);
            }
        }
    }
    double sum = 0.0;
    std::size_t covered = 0;
    for (double z : top) {
        if (std::isfinite(z)) sum += z, ++covered;
    }
    if (2 * covered < top.size()) return {};
    microgeom::Heightmap map = microgeom::MakeHeightmap(nx, ny, px, py);
    for (int k = 0; k < ny; ++k) {
        for (int i = 0; i < nx; ++i) {
            const double z = top[static_cast<std::size_t>(k) * nx + i];
            map.at(i, ny - 1 - k) =
                static_cast<float>(std::isfinite(z) ? z : sum / static_cast<double>(covered));
        }
    }
    return map;
}

struct GratingLine {
    double frequency_per_um = 0.0;  // |f| of the fundamental
    double amplitude_um = 0.0;      // of the fundamental's sinusoid
    double fraction = 0.0;          // of the height variance, fundamental and harmonics
    double prominence = 0.0;        // peak PSD / mean PSD of the ring around it
};

// The strongest line of the spectrum at |f| >= min_frequency with its
// harmonics; radius_bins the half width of a line (the window's main lobe).
GratingLine StrongestLine(const microgeom::PowerSpectrum2D& s, double min_frequency,
                          double radius_bins) {
    const int w = s.width, h = s.height;
    double total = 0.0;
    for (double v : s.psd_um4) total += v;
    GratingLine line;
    if (!(total > 0.0)) return line;
    int pc = -1, pr = -1;
    for (int r = 0; r < h; ++r) {
        for (int c = 0; c < w; ++c) {
            if (std::hypot(s.FrequencyX(c), s.FrequencyY(r)) < min_frequency) continue;
            if (pc < 0 || s.at(c, r) > s.at(pc, pr)) pc = c, pr = r;
        }
    }
    if (pc < 0 || !(s.at(pc, pr) > 0.0)) return line;
    // The lines at ±n f0 (bins around (c0 + n dc, r0 + n dr)) while inside the grid.
    const int c0 = w / 2, r0 = h / 2, dc = pc - c0, dr = pr - r0;
    std::vector<char> in_line(s.psd_um4.size(), 0);
    const int reach = static_cast<int>(std::ceil(radius_bins));
    double fundamental = 0.0, harmonics = 0.0;
    for (int n = 1;; ++n) {
        bool inside = false;
        for (int sign : {1, -1}) {
            const int cc = c0 + sign * n * dc, rc = r0 + sign * n * dr;
            if (cc < 0 || cc >= w || rc < 0 || rc >= h) continue;
            inside = true;
            for (int r = std::max(0, rc - reach); r <= std::min(h - 1, rc + reach); ++r) {
                for (int c = std::max(0, cc - reach); c <= std::min(w - 1, cc + reach); ++c) {
                    if (std::hypot(c - cc, r - rc) > radius_bins) continue;
                    char& mark = in_line[static_cast<std::size_t>(r) * w + c];
                    if (mark) continue;
                    mark = 1;
                    harmonics += s.at(c, r);
                    if (n == 1) fundamental += s.at(c, r);
                }
            }
        }
        if (!inside) break;
    }
    // The background: the ring of radius |f0| ± 2 line widths outside the lines.
    const double f0 = std::hypot(s.FrequencyX(pc), s.FrequencyY(pr));
    const double df = std::max(s.df_x_per_um, s.df_y_per_um);
    double ring = 0.0;
    std::size_t ring_count = 0;
    for (int r = 0; r < h; ++r) {
        for (int c = 0; c < w; ++c) {
            const double f = std::hypot(s.FrequencyX(c), s.FrequencyY(r));
            if (std::abs(f - f0) > 2.0 * radius_bins * df ||
                in_line[static_cast<std::size_t>(r) * w + c]) {
                continue;
            }
            ring += s.at(c, r);
            ++ring_count;
        }
    }
    line.frequency_per_um = f0;
    // A sinusoid of amplitude A has the variance A²/2, split between ±f0.
    line.amplitude_um = std::sqrt(2.0 * fundamental * s.df_x_per_um * s.df_y_per_um);
    line.fraction = harmonics / total;
    line.prominence =
        ring > 0.0 ? s.at(pc, pr) / (ring / static_cast<double>(ring_count)) : INFINITY;
    return line;
}

// A grating inside the patch: the strongest line of the top surface's height
// spectrum (Hann-windowed for an open patch, whose borders do not join).
// Fills the grating_* fields; the period stays 0 when no line qualifies.
void FindGrating(const microgeom::Mesh& mesh, double lambda_min_um, double sigma_um, bool periodic,
                 ModelAnalysis& a) {
    const microgeom::Box3 bounds = microgeom::Bounds(mesh);
    microgeom::Box2 footprint = mesh.tiling.tile;
    if (!(footprint.width() > 0.0 && footprint.height() > 0.0)) {
        footprint = {bounds.min.x, bounds.min.y, bounds.max.x, bounds.max.y};
    }
    if (!(footprint.width() > 0.0 && footprint.height() > 0.0)) return;
    const auto samples = [&](double length) {
        const double n = std::ceil(length / (0.25 * lambda_min_um));
        return SmoothSize(static_cast<int>(std::clamp(n, 16.0, double(kMaxSpectrumSamples))));
    };
    const microgeom::Heightmap map =
        TopSurface(mesh, footprint, samples(footprint.width()), samples(footprint.height()));
    if (map.empty()) return;
    const microgeom::PowerSpectrum2D spectrum = microgeom::PowerSpectrum(
        map, periodic ? microgeom::SpectrumWindow::kNone : microgeom::SpectrumWindow::kHann);
    const double df = std::max(spectrum.df_x_per_um, spectrum.df_y_per_um);
    const double width = std::max(df, sigma_um > 0.0 ? 1.0 / (2.0 * kPi * sigma_um) : 0.0);
    // Hann's main lobe is ±2 bins; a periodic map's lines fall on bins.
    const GratingLine line = StrongestLine(spectrum, kGratingWidths * width, periodic ? 1.5 : 2.5);
    a.grating_line_fraction = line.fraction;
    if (line.fraction < kGratingLineFraction || line.prominence < kGratingProminence) return;
    a.grating_period_um = 1.0 / line.frequency_per_um;
    a.grating_amplitude_um = line.amplitude_um;
}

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
        // A grating inside the patch (open, or a tile of many periods): its
        // orders are λ/period apart, resolved when more than half a bin, and
        // worth resolving when the phase modulation 2kA is not negligible.
        FindGrating(mesh, lambda_min, options.wave.coherence_sigma_um, a.periodic, a);
        if (a.grating_period_um > 0.0) {
            a.grating_order_spacing = lambda_max / a.grating_period_um;
            const double bin = 2.0 / std::min(options.grid.width, options.grid.height);
            const double phase = 4.0 * kPi * a.grating_amplitude_um / lambda_max;
            if (a.grating_order_spacing > 0.5 * bin && phase >= kGratingPhaseMin) {
                wave = true;
                a.reasons.push_back(fmt::format(
                    "the height spectrum has a grating of period {:.3g} um ({:.0f} % of the "
                    "height variance in its line and harmonics) and amplitude {:.3g} um (phase "
                    "modulation 2kA = {:.2g} rad at {:.0f} nm): its orders lie {:.3g} apart in "
                    "direction cosine, {:.2g} bins at this resolution, which geometric optics "
                    "smears into its slope distribution",
                    a.grating_period_um, 100.0 * a.grating_line_fraction, a.grating_amplitude_um,
                    phase, a.wavelength_max_nm, a.grating_order_spacing,
                    a.grating_order_spacing / bin));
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
