#include "microscatter/bsdf/simulate.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <numeric>

#include "backend.h"
#include "microscatter/bsdf/analyze.h"
#include "microscatter/core/error.h"
#include "microscatter/microgeom/io.h"
#include "microscatter/microgeom/metrics.h"
#include "microscatter/spectral/fresnel.h"
#include "microscatter/spectral/spectrum.h"
#include "shading_normals.h"
#include "simulate_internal.h"
#include "wave_internal.h"

namespace microscatter::bsdf {
namespace {

using Clock = std::chrono::steady_clock;

// F_r(cos) tables of a conductor: entries per wavelength (linear between
// them; 1024 keep the interpolation error below 1e-6 for the metals here).
constexpr int kFresnelTableSize = 1024;
// Largest stratified grid of one pass: 512² = 262144 samples.
constexpr int kMaxGrid = 512;

std::string HexHash(const microgeom::Mesh& mesh) {
    // FNV-1a 64 over the positions and triangles as stored.
    std::uint64_t h = 14695981039346656037ull;
    auto feed = [&h](const void* data, std::size_t bytes) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (std::size_t i = 0; i < bytes; ++i) {
            h ^= p[i];
            h *= 1099511628211ull;
        }
    };
    feed(mesh.positions.data(), mesh.positions.size() * sizeof(microgeom::Vec3f));
    feed(mesh.triangles.data(), mesh.triangles.size() * sizeof(microgeom::Triangle));
    return fmt::format("{:016x}", h);
}

std::string NowUtc() {
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&now, &tm);
    char buffer[32];
    std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buffer;
}

// Per-sample sums of one weight channel over a slice: the bins (direct and
// indirect, value and square) and the energy categories.
struct Accumulator {
    explicit Accumulator(std::size_t bins)
        : direct(bins, 0.0), indirect(bins, 0.0), square(bins, 0.0) {}
    std::vector<double> direct, indirect, square;
    // Sums of x and x² per category, x the sample's weight in it.
    enum Category {
        kReflDirect,
        kReflIndirect,
        kTransDirect,
        kTransIndirect,
        kAbsorbed,
        kLostSide,
        kLostDepth,
        kMissed,
        kNotTraced,
        kDssf,
        kCategories
    };
    double sum[kCategories] = {};
    double sum2[kCategories] = {};
    std::uint64_t samples = 0;

    void Add(Category c, double x) {
        sum[c] += x;
        sum2[c] += x * x;
    }
};

// from_below: the light comes from the lower half-space, so the lower
// hemisphere holds its reflection and the upper its transmission.
void Accumulate(const MsPathOutcome* outcomes, const float* weights, std::size_t count,
                std::size_t n_weights, std::size_t bins_per_hemisphere, bool from_below,
                std::vector<Accumulator>& acc) {
    const std::size_t channels = acc.size();
    for (std::size_t s = 0; s < count; ++s) {
        const MsPathOutcome& o = outcomes[s];
        for (std::size_t c = 0; c < channels; ++c) {
            Accumulator& a = acc[c];
            const double w = n_weights == 0 ? 1.0 : double(weights[s * n_weights + c]);
            if (w < 1.0) a.Add(Accumulator::kAbsorbed, 1.0 - w);
            if (o.bin >= 0) {
                const auto bin = static_cast<std::size_t>(o.bin);
                const bool reflected = (bin < bins_per_hemisphere) != from_below;
                const bool direct = o.depth == 1;
                (direct ? a.direct : a.indirect)[bin] += w;
                a.square[bin] += w * w;
                a.Add(reflected
                          ? (direct ? Accumulator::kReflDirect : Accumulator::kReflIndirect)
                          : (direct ? Accumulator::kTransDirect : Accumulator::kTransIndirect),
                      w);
                a.Add(Accumulator::kDssf, w);
            } else if (o.bin == MS_LOST_SIDE) {
                a.Add(Accumulator::kLostSide, w);
            } else if (o.bin == MS_LOST_DEPTH) {
                a.Add(Accumulator::kLostDepth, w);
            } else if (o.bin == MS_MISSED) {
                a.Add(Accumulator::kMissed, w);
            } else {
                a.Add(Accumulator::kNotTraced, w);
            }
        }
    }
    for (auto& a : acc) a.samples += count;
}

// Mean and standard error of the mean of per-sample values with sums s, s2.
double StandardError(double s, double s2, double n) {
    if (n < 2.0) return 0.0;
    const double mean = s / n;
    return std::sqrt(std::max(0.0, s2 / n - mean * mean) / (n - 1.0));
}

// The slice's values and errors from its sums (f = (WH/4)·Σw/N, see simulate.h).
void FillSlice(const Accumulator& a, const OutgoingGrid& grid, Slice& slice) {
    const double n = double(a.samples);
    const double scale = 1.0 / grid.projected_solid_angle();
    const std::size_t bins = grid.bin_count();
    slice.direct.assign(bins, 0.0f);
    slice.indirect.assign(bins, 0.0f);
    slice.standard_error.assign(bins, 0.0f);
    double peak = 0.0;
    for (std::size_t b = 0; b < bins; ++b) {
        slice.direct[b] = static_cast<float>(scale * a.direct[b] / n);
        slice.indirect[b] = static_cast<float>(scale * a.indirect[b] / n);
        slice.standard_error[b] =
            static_cast<float>(scale * StandardError(a.direct[b] + a.indirect[b], a.square[b], n));
        peak = std::max(peak, slice.Value(b));
    }
    double worst = 0.0;
    if (peak > 0.0) {
        for (std::size_t b = 0; b < bins; ++b) {
            const double v = slice.Value(b);
            if (v >= 0.5 * peak) worst = std::max(worst, double(slice.standard_error[b]) / v);
        }
    }
    slice.relative_error_peak = worst;
    auto mean = [&](Accumulator::Category c) { return a.sum[c] / n; };
    auto error = [&](Accumulator::Category c) { return StandardError(a.sum[c], a.sum2[c], n); };
    auto fill = [&](EnergyTerms& e, auto&& f) {
        e.reflected_direct = f(Accumulator::kReflDirect);
        e.reflected_indirect = f(Accumulator::kReflIndirect);
        e.transmitted_direct = f(Accumulator::kTransDirect);
        e.transmitted_indirect = f(Accumulator::kTransIndirect);
        e.absorbed = f(Accumulator::kAbsorbed);
        e.lost_sideways = f(Accumulator::kLostSide);
        e.lost_depth = f(Accumulator::kLostDepth);
        e.missed = f(Accumulator::kMissed);
        e.not_traced = f(Accumulator::kNotTraced);
    };
    fill(slice.energy, mean);
    fill(slice.energy_standard_error, error);
    const double dssf = mean(Accumulator::kDssf);
    slice.relative_error_dssf = dssf > 0.0 ? error(Accumulator::kDssf) / dssf : 0.0;
    slice.samples = a.samples;
}

// The stratified grid of a pass for a sample budget: as large as the budget
// allows (whole passes), a multiple of the 8×8 tiles, at most kMaxGrid.
int PassGrid(std::uint64_t samples) {
    const auto side = static_cast<int>(std::floor(std::sqrt(double(samples))));
    return std::clamp(side / MS_TILE * MS_TILE, MS_TILE, kMaxGrid);
}

// The notes of a run: kept for the metadata, and passed on to
// SimulationOptions::note as they come.
class Notes {
  public:
    explicit Notes(const std::function<void(const std::string&)>& sink) : sink_(sink) {}
    void push_back(std::string line) {
        if (sink_) sink_(line);
        lines_.push_back(std::move(line));
    }
    std::string Joined() const {
        std::string out;
        for (std::size_t k = 0; k < lines_.size(); ++k) {
            out += lines_[k];
            if (k + 1 < lines_.size()) out += '\n';
        }
        return out;
    }

  private:
    const std::function<void(const std::string&)>& sink_;
    std::vector<std::string> lines_;
};

// Modes WS and WM: the first bounce of every slice by the Kirchhoff
// integrals (wave.h); WM keeps the paths' indirect term (C5 Eq 19), WS has
// none. The energy terms take the wave result's reflected and transmitted
// direct fractions; in WS what the first bounce does not send out (higher
// orders, masked light) counts as not traced.
// The wave-optics first bounce as planned before any tracing, so that a
// run no integrator can afford is refused before work (WaveSolver::Plan).
struct WaveStage {
    std::unique_ptr<detail::WaveSolver> solver;
    detail::WavePlan plan;
    std::string sums_on;  // where the phasor sums run
};

WaveStage PlanWaveOptics(const detail::TraceScene& scene, const Material& material,
                         const SimulationOptions& options, BackendKind backend,
                         const BsdfTable& table, Notes& notes) {
    WaveStage stage;
    std::unique_ptr<detail::WaveKernel> kernel;
    if (backend == BackendKind::kOpenCl)
        kernel = detail::MakeOpenClWaveKernel(options.opencl_device);
    stage.sums_on = kernel ? "OpenCL, " + kernel->device() : std::string("the host");
    stage.solver = std::make_unique<detail::WaveSolver>(scene, material, options.wave,
                                                        options.threads, std::move(kernel));
    stage.plan =
        stage.solver->Plan(table.wavelengths_nm, table.grid, options.samples, table.incident);
    const detail::WavePlan& plan = stage.plan;
    const std::string& sums_on = stage.sums_on;
    const double sigma = options.wave.coherence_sigma_um;
    notes.push_back(fmt::format(
        "wave optics: first bounce by the Kirchhoff integrals (C5 Eqs 17-18), {}; {}",
        sigma > 0.0 ? fmt::format("Gaussian coherence window sigma {:.3g} um", sigma)
                    : std::string("no coherence window (the whole footprint is coherent)"),
        plan.reason));
    if (plan.cells_x * plan.cells_y > 1) {
        notes.push_back(fmt::format(
            "wave optics: the periodic tile is {}x{} identical cells: the lattice sums run over "
            "one cell ({}x fewer facet evaluations, exactly)",
            plan.cells_x, plan.cells_y, plan.cells_x * plan.cells_y * plan.cells_x * plan.cells_y));
    }
    const detail::WaveEstimate& chosen = plan.chosen();
    const std::string predicted = fmt::format(
        "predicted: {:.3g} s a slice, {:.3g} evaluations, {:.3g} rays, relative L2 error {}",
        chosen.seconds, chosen.evaluations, chosen.rays,
        std::isfinite(chosen.error) ? fmt::format("{:.2g}", chosen.error)
                                    : std::string("unbounded"));
    if (plan.integrator == WaveIntegrator::kFacet) {
        notes.push_back(fmt::format(
            "wave optics: integrator facet, {}x{} directions per bin, phasor sums on {}; {}",
            plan.subsamples, plan.subsamples, sums_on, predicted));
        if (!plan.warning.empty()) notes.push_back("warning: " + plan.warning);
    } else if (plan.integrator == WaveIntegrator::kOrders) {
        notes.push_back(fmt::format(
            "wave optics: integrator orders (each lattice order once per wavelength and side, "
            "Chebyshev nodes in q_z within {:.2g} of each order's sum of |a|, visibility toward "
            "each bin's centre as the facet integral's), {}x{} directions per bin, on {}; {}",
            plan.node_tolerance, plan.subsamples, plan.subsamples, sums_on, predicted));
    } else {
        notes.push_back(fmt::format(
            "wave optics: integrator mc, {} samples per bin (|I|^2 without its noise floor, "
            "clamped at 0; the standard error per bin falls as 1/sqrt(samples)); {} (pilot)",
            plan.updates, predicted));
    }
    return stage;
}

// The wave-optics first bounce of incident direction i into its slices (one
// per wavelength), which hold the paths' result in WM.
void AddWaveOptics(const WaveStage& stage, const SimulationOptions& options,
                   const BsdfTable& header, std::size_t i, std::vector<Slice>& slices) {
    const detail::WaveSolver& solver = *stage.solver;
    const std::size_t n_lambda = header.wavelengths_nm.size();
    const bool ws = options.mode == Mode::kWS;
    const std::uint64_t key = MsMix64(options.seed ^ MsMix64(0x7A5E0F11ull + i));
    const detail::WaveSlice w =
        solver.Compute(stage.plan, header.incident[i], header.wavelengths_nm, header.grid, key,
                       [&](double fraction) {
                           if (!options.progress) return;
                           Progress p;
                           p.slice = i;
                           p.slices = header.incident.size();
                           p.samples = std::uint64_t(fraction * 1e6);
                           p.samples_max = 1000000;
                           p.wave = true;
                           options.progress(p);
                       });
    const std::size_t bins = header.grid.bin_count();
    for (std::size_t l = 0; l < n_lambda; ++l) {
        Slice& slice = slices[l];
        const double geometric_direct =
            slice.energy.reflected_direct + slice.energy.transmitted_direct;
        if (ws) {
            slice = Slice{};
            slice.indirect.assign(bins, 0.0f);
            slice.standard_error.assign(bins, 0.0f);
            slice.samples = w.evaluations;
        }
        slice.incident = header.incident[i];
        slice.wavelength_nm = header.wavelengths_nm[l];
        slice.direct.assign(bins, 0.0f);
        for (std::size_t b = 0; b < bins; ++b) {
            slice.direct[b] = static_cast<float>(w.f[l][b]);
            const double se_go = double(slice.standard_error[b]);
            slice.standard_error[b] = static_cast<float>(
                std::sqrt(se_go * se_go + w.standard_error[l][b] * w.standard_error[l][b]));
        }
        slice.coherent.resize(bins);
        for (std::size_t b = 0; b < bins; ++b) {
            slice.coherent[b] = static_cast<float>(w.coherent[l][b]);
        }
        slice.wave.coherent_reflected = w.coherent_reflected[l];
        slice.wave.coherent_transmitted = w.coherent_transmitted[l];
        slice.wave.masked_wave = w.masked_wave[l];
        slice.wave.masked_geometric = w.masked_geometric[l];
        slice.wave.geometric_direct = ws ? 0.0 : geometric_direct;
        slice.wave.noise = w.noise[l];
        slice.wave.evaluations = double(w.evaluations);
        slice.wave.rays = double(w.rays);
        slice.wave.seconds = w.seconds;
        slice.energy.reflected_direct = w.reflected[l];
        slice.energy.transmitted_direct = w.transmitted[l];
        slice.energy_standard_error.reflected_direct = 0.0;
        slice.energy_standard_error.transmitted_direct = 0.0;
        if (ws) {
            slice.energy.not_traced = std::max(0.0, 1.0 - w.reflected[l] - w.transmitted[l]);
        }
        slice.rays += w.rays;
        slice.seconds += w.seconds;
        const double dssf = slice.energy.dssf();
        slice.normalisation_factor =
            options.normalisation == Normalisation::kDssf && dssf > 0.0 ? 1.0 / dssf : 1.0;
    }
}

// The wave stage's closing notes, from every slice's record of it.
void WaveOpticsSummary(const detail::WavePlan& plan, const BsdfTable& table, bool ws,
                       Notes& notes) {
    double worst_gain = 0.0, worst_noise = 0.0, worst_lost = 0.0, worst_seconds = 0.0;
    double worst_evaluations = 0.0, worst_rays = 0.0;
    for (const Slice& slice : table.slices) {
        worst_seconds = std::max(worst_seconds, slice.wave.seconds);
        worst_evaluations = std::max(worst_evaluations, slice.wave.evaluations);
        worst_rays = std::max(worst_rays, slice.wave.rays);
        worst_noise = std::max(worst_noise, slice.wave.noise);
        worst_lost = std::max(worst_lost, std::abs(slice.wave.lost()));
        if (!ws) {
            worst_gain = std::max(worst_gain, std::abs(slice.energy.reflected_direct +
                                                       slice.energy.transmitted_direct -
                                                       slice.wave.geometric_direct));
        }
    }
    notes.push_back(fmt::format(
        "wave optics: measured: {:.3g} s, {:.3g} evaluations, {:.3g} rays (the slowest slice)",
        worst_seconds, worst_evaluations, worst_rays));
    if (worst_noise > 0.1) {
        notes.push_back(fmt::format(
            "warning: wave optics by Monte Carlo: at {} samples per bin its noise carries {:.3g}x "
            "the incident flux (removed only in expectation; the slice and its energy terms "
            "are unreliable); the noise falls as 1/samples: raise --samples about {:.0f}-fold, "
            "or use --integrator facet ({:.3g} phase evaluations a slice)",
            plan.updates, worst_noise, std::ceil(worst_noise / 0.01), plan.facet.evaluations));
    }
    notes.push_back(fmt::format(
        "wave optics: masked diffracted light the model omits (C5 Eq 20, f_lost): up to {:.3g} "
        "of the incident flux{}",
        worst_lost,
        worst_lost > 0.05 ? " -- large: the multiple-scattering term misses diffraction into "
                            "masked directions, treat WM's indirect term with care here"
                          : ""));
    if (!ws) {
        notes.push_back(fmt::format(
            "wave optics: the first bounce's energy differs from geometric optics' by up to "
            "{:.3g} of the incident flux (diffraction into or out of the masked and evanescent "
            "directions)",
            worst_gain));
    }
}

}  // namespace

namespace detail {

TraceScene MakeTraceScene(const microgeom::Mesh& mesh, Boundary boundary, double crease_deg) {
    TraceScene scene;
    scene.mesh = &mesh;
    scene.smooth = crease_deg > 0.0;
    scene.face_normals = TriangleNormals(mesh, crease_deg);
    const microgeom::Box3 b = microgeom::Bounds(mesh);
    microgeom::Box2 tile = mesh.tiling.tile;
    if (!(tile.width() > 0.0 && tile.height() > 0.0)) {
        tile = microgeom::Box2{b.min.x, b.min.y, b.max.x, b.max.y};
    }
    const double extent = std::max({tile.width(), tile.height(), double(b.max.z - b.min.z)});
    // Offsets well above float resolution at the patch's coordinates (about
    // 1e-7 of them) and well below any feature (0.3 µm edges at 20 µm: 1.5e-2).
    const double margin = 1e-4 * extent;
    scene.eps = static_cast<float>(2e-5 * extent);
    scene.periodic = boundary == Boundary::kPeriodic;
    scene.footprint[0] = static_cast<float>(tile.min_x);
    scene.footprint[1] = static_cast<float>(tile.min_y);
    scene.footprint[2] = static_cast<float>(tile.max_x);
    scene.footprint[3] = static_cast<float>(tile.max_y);
    if (scene.periodic) {
        scene.box_min[0] = scene.footprint[0];
        scene.box_min[1] = scene.footprint[1];
        scene.box_max[0] = scene.footprint[2];
        scene.box_max[1] = scene.footprint[3];
    } else {
        scene.box_min[0] = static_cast<float>(std::min<double>(b.min.x, tile.min_x) - margin);
        scene.box_min[1] = static_cast<float>(std::min<double>(b.min.y, tile.min_y) - margin);
        scene.box_max[0] = static_cast<float>(std::max<double>(b.max.x, tile.max_x) + margin);
        scene.box_max[1] = static_cast<float>(std::max<double>(b.max.y, tile.max_y) + margin);
    }
    scene.box_min[2] = static_cast<float>(b.min.z - margin);
    scene.box_max[2] = static_cast<float>(b.max.z + margin);
    return scene;
}

}  // namespace detail

std::string_view BackendName(BackendKind kind) {
    switch (kind) {
        case BackendKind::kAuto:
            return "auto";
        case BackendKind::kEmbree:
            return "embree";
        case BackendKind::kOpenCl:
            return "opencl";
    }
    return "?";
}

BackendKind ParseBackend(std::string_view name) {
    for (BackendKind k : {BackendKind::kAuto, BackendKind::kEmbree, BackendKind::kOpenCl}) {
        if (name == BackendName(k)) return k;
    }
    throw InvalidArgument(fmt::format("unknown backend '{}': allowed auto, embree, opencl", name));
}

std::vector<std::string> ListOpenClDevices() { return detail::ListOpenClDevices(); }

BackendChoice ChooseBackend(const SimulationOptions& options) {
    switch (options.backend) {
        case BackendKind::kEmbree:
            return {BackendKind::kEmbree, "embree (asked for)"};
        case BackendKind::kOpenCl:
            return {BackendKind::kOpenCl, "opencl (asked for)"};
        case BackendKind::kAuto:
            break;
    }
    if (!options.opencl_device.empty()) {
        return {BackendKind::kOpenCl, "opencl: a device was named (--device)"};
    }
    // docs/benchmarks.md (bsdf_backends): on this project's CPU machines Embree
    // traces faster than the OpenCL kernels on PoCL, so it is the default;
    // OpenCL is for GPUs, picked with --backend opencl or --device.
    return {BackendKind::kEmbree, "embree: fastest on the CPU (docs/benchmarks.md)"};
}

void ValidateOptions(const SimulationOptions& options) {
    if (options.incident.empty()) {
        throw InvalidArgument("no incident directions given (--theta-i)");
    }
    for (const auto& d : options.incident) d.Validate();
    options.grid.Validate();
    if (options.samples == 0) {
        throw InvalidArgument("--samples must be at least 1 per slice");
    }
    if (!(options.target_error >= 0.0) || !std::isfinite(options.target_error)) {
        throw InvalidArgument(fmt::format(
            "--target-error {} must be a relative error >= 0 (0 = off)", options.target_error));
    }
    if (options.target_error > 0.0 && options.target_error >= 1.0) {
        throw InvalidArgument(fmt::format(
            "--target-error {} is a relative standard error and must be below 1 (e.g. 0.01)",
            options.target_error));
    }
    if (!(options.time_budget_s >= 0.0) || !std::isfinite(options.time_budget_s)) {
        throw InvalidArgument(
            fmt::format("--time-budget {} s must be >= 0 (0 = off)", options.time_budget_s));
    }
    if (options.max_depth < 1 || options.max_depth > 100000) {
        throw InvalidArgument(
            fmt::format("--max-depth {} is outside 1..100000", options.max_depth));
    }
    if (!(options.crease_deg >= 0.0 && options.crease_deg <= 180.0)) {
        throw InvalidArgument(fmt::format("--crease {} deg is outside [0, 180] (0: flat facets)",
                                          options.crease_deg));
    }
    if (options.max_wraps < 0) {
        throw InvalidArgument(fmt::format("max_wraps {} must be >= 0", options.max_wraps));
    }
    if (options.threads < 0) {
        throw InvalidArgument(fmt::format("--threads {} must be >= 0", options.threads));
    }
    for (std::size_t i = 0; i < options.wavelengths_nm.size(); ++i) {
        const double w = options.wavelengths_nm[i];
        if (!(w > 0.0) || !std::isfinite(w) || (i > 0 && w <= options.wavelengths_nm[i - 1])) {
            throw InvalidArgument(fmt::format(
                "wavelengths must be positive and strictly increasing (nm); entry {} is {}", i + 1,
                w));
        }
    }
    const WaveOptions& wave = options.wave;
    if (!(wave.coherence_sigma_um >= 0.0) || !std::isfinite(wave.coherence_sigma_um)) {
        throw InvalidArgument(
            fmt::format("--coherence-sigma-um {} must be >= 0 (0: the whole patch is coherent)",
                        wave.coherence_sigma_um));
    }
    if (wave.direction_subsamples < 0 || wave.direction_subsamples > 64) {
        throw InvalidArgument(
            fmt::format("--subsamples {} is outside 0..64 (0: chosen from the coherence window)",
                        wave.direction_subsamples));
    }
    if (!(wave.target_error > 0.0 && wave.target_error < 1.0)) {
        throw InvalidArgument(fmt::format(
            "wave optics target error {} is outside (0, 1) (a relative L2 error, e.g. 0.01)",
            wave.target_error));
    }
    if (!(wave.time_budget_s > 0.0)) {
        throw InvalidArgument(
            fmt::format("wave optics time budget {} s must be > 0", wave.time_budget_s));
    }
}

void ValidateGeometry(const microgeom::Mesh& mesh, const SimulationOptions& options) {
    const std::string source = mesh.source.empty() ? "the mesh" : mesh.source;
    if (mesh.empty()) throw InvalidArgument(fmt::format("{}: has no triangles", source));
    microgeom::CheckIndices(mesh);
    const microgeom::ValidationReport report = microgeom::Validate(mesh);
    using microgeom::DefectKind;
    for (DefectKind kind : {DefectKind::kNonFiniteVertex, DefectKind::kIndexOutOfRange,
                            DefectKind::kInconsistentOrientation, DefectKind::kNonManifoldEdge}) {
        if (report.count(kind) == 0) continue;
        std::string why;
        if (kind == DefectKind::kInconsistentOrientation || kind == DefectKind::kNonManifoldEdge) {
            why =
                ": the surface separates the incident medium (the side its normals point to) "
                "from the material, so its orientation must be consistent; try "
                "'microgeom import --repair'";
        }
        throw InvalidArgument(fmt::format("{}: {}{}\n{}", source, microgeom::DefectKindName(kind),
                                          why, report.Summary()));
    }
    if (options.boundary == Boundary::kPeriodic && !mesh.tiling.periodic) {
        throw InvalidArgument(fmt::format(
            "{}: --boundary periodic, but the patch does not tile (its file or generator does not "
            "say it is periodic); use --boundary open",
            source));
    }
}

// The state of one run between its incident directions (SimulationRun).
struct SimulationRun::State {
    // One trace group: the wavelengths one set of paths stands for (all of
    // them for a mirror, conductor or wavelength-independent dielectric;
    // one each for a dispersive dielectric, whose paths differ by λ).
    struct Group {
        std::vector<std::size_t> lambdas;  // slices (wavelength indices) it fills
        float eta_outside = 1.0f, eta_inside = 1.0f;
        int n_weights = 0;
        std::vector<float> fresnel;
    };

    State(const microgeom::Mesh& mesh, const Material& material_in,
          const SimulationOptions& options_in)
        : material(material_in), options(options_in), notes(options.note) {
        Prepare(mesh);
    }
    void Prepare(const microgeom::Mesh& mesh);
    std::vector<Slice> Compute(std::size_t i);

    Material material;
    SimulationOptions options;  // mode resolved
    Notes notes;
    BsdfTable header;
    Boundary boundary = Boundary::kPeriodic;
    bool wave_mode = false;
    detail::TraceScene scene;
    std::unique_ptr<detail::TraceBackend> backend;
    int grid = 0;
    std::uint64_t per_pass = 0, max_passes = 0;
    WaveStage wave;
    std::vector<Group> groups;
    std::vector<MsPathOutcome> outcomes;
};

void SimulationRun::State::Prepare(const microgeom::Mesh& mesh) {
    wave_mode = options.mode == Mode::kWS || options.mode == Mode::kWM;
    if (wave_mode && material.kind() != MaterialKind::kDielectric) {
        for (const auto& d : options.incident) {
            if (d.from_below) {
                throw InvalidArgument(
                    fmt::format("mode {}: light from below needs a dielectric (the {} is opaque)",
                                ModeName(options.mode), material.Describe()));
            }
        }
    }
    boundary =
        options.boundary.value_or(mesh.tiling.periodic ? Boundary::kPeriodic : Boundary::kOpen);

    BsdfTable& table = header;
    table.grid = options.grid;
    table.incident = options.incident;
    const bool achromatic_material = material.wavelength_independent();
    if (!options.wavelengths_nm.empty()) {
        table.wavelengths_nm = options.wavelengths_nm;
    } else if (achromatic_material && !wave_mode) {
        table.wavelengths_nm = {550.0};
        table.metadata.achromatic = true;
        notes.push_back(
            "wavelengths: one (the material's index does not depend on wavelength, so the "
            "geometric-optics result is the same at every wavelength)");
    } else {
        table.wavelengths_nm = spectral::SpectralSampling::Uniform().wavelengths_nm();
        notes.push_back(fmt::format("wavelengths: {} bands over 380-780 nm ({})",
                                    table.wavelengths_nm.size(),
                                    wave_mode ? "wave optics depends on the wavelength"
                                              : "the material's index depends on wavelength"));
    }
    material.CheckWavelengths(table.wavelengths_nm.front(), table.wavelengths_nm.back());
    const std::size_t n_lambda = table.wavelengths_nm.size();

    // Geometric optics ignores diffraction, which shapes the scattering of
    // features within some ten wavelengths (C5 §1, Fig. 1; analyze.h takes 20
    // for the choice of mode): say where the
    // patch stands. The median of microgeom's curvature diameters over the
    // turning edges: the 5 % quantile it uses for the smallest feature picks
    // up sharp creases (a cap meeting its base), which turn within one edge.
    const double feature_um = microgeom::SmallestFeatureFromCurvature(mesh, 0.5);
    if (std::isfinite(feature_um) && !wave_mode) {
        const double lambda_um = table.wavelengths_nm.back() * 1e-3;
        const double ratio = feature_um / lambda_um;
        notes.push_back(fmt::format(
            "features: typical curvature diameter {:.3g} um = {:.3g} wavelengths of {:.0f} nm{}",
            feature_um, ratio, table.wavelengths_nm.back(),
            ratio < 20.0 ? "; at this scale diffraction matters and geometric optics (GS/GM) "
                           "omits it: the wave-optics modes (WS/WM) are the model for it"
                         : "; geometric optics is the model for it"));
    }
    scene = detail::MakeTraceScene(mesh, boundary, options.crease_deg);
    const BackendChoice choice = ChooseBackend(options);
    backend = choice.kind == BackendKind::kOpenCl
                  ? detail::MakeOpenClBackend(scene, options.opencl_device)
                  : detail::MakeEmbreeBackend(scene, options.threads);
    notes.push_back(fmt::format("backend: {} [{}]", choice.reason, backend->device()));
    notes.push_back(options.crease_deg > 0.0
                        ? fmt::format("normals: smooth across edges within {} deg, sharp beyond "
                                      "(--crease)",
                                      options.crease_deg)
                        : std::string("normals: flat facets (--crease 0)"));
    notes.push_back(fmt::format("boundary: {}{}", BoundaryName(boundary),
                                options.boundary ? " (asked for)"
                                : boundary == Boundary::kPeriodic
                                    ? " (the patch tiles)"
                                    : " (the patch does not say it tiles)"));
    grid = PassGrid(options.samples);
    per_pass = std::uint64_t(grid) * std::uint64_t(grid);
    max_passes = std::max<std::uint64_t>(1, (options.samples + per_pass / 2) / per_pass);
    if (max_passes * per_pass != options.samples) {
        notes.push_back(fmt::format(
            "samples: {} per slice requested, {} passes of {}x{} stratified samples = {}",
            options.samples, max_passes, grid, grid, max_passes * per_pass));
    }

    // Where wave optics is known to fail here, and how its first bounce
    // will be integrated (or that it cannot be): said before the work.
    if (wave_mode) {
        for (const std::string& w :
             detail::AnalyzeChecked(mesh, material, options, false).warnings) {
            notes.push_back("warning: " + w);
        }
        wave = PlanWaveOptics(scene, material, options, choice.kind, table, notes);
    }

    BsdfMetadata& meta = table.metadata;
    meta.generator = "microscatter bsdfgen 0.1.0";
    meta.created = NowUtc();
    meta.command_line = options.command_line;
    meta.geometry_source = mesh.source;
    meta.geometry_hash = HexHash(mesh);
    meta.triangle_count = mesh.triangle_count();
    meta.tile_width_um = scene.footprint[2] - scene.footprint[0];
    meta.tile_height_um = scene.footprint[3] - scene.footprint[1];
    meta.height_um = double(scene.box_max[2] - scene.box_min[2]);
    meta.material = material.spec();
    meta.material_description = material.Describe();
    meta.mode = options.mode;
    meta.boundary = boundary;
    meta.backend = fmt::format("{} ({})", backend->name(), backend->device());
    meta.seed = options.seed;
    meta.max_depth = options.max_depth;
    meta.normalisation = options.normalisation;

    std::vector<std::size_t> all(n_lambda);
    std::iota(all.begin(), all.end(), 0);
    switch (material.kind()) {
        case MaterialKind::kMirror: {
            Group g;
            g.lambdas = all;
            g.n_weights = 1;
            groups.push_back(g);
            break;
        }
        case MaterialKind::kConductor: {
            Group g;
            g.lambdas = all;
            // One weight channel per distinct index (one if it is constant).
            const std::size_t channels = achromatic_material ? 1 : n_lambda;
            g.n_weights = static_cast<int>(channels);
            if (channels > MS_MAX_WEIGHTS) {
                throw InvalidArgument(
                    fmt::format("{} wavelengths: a conductor is traced with at most {} at once",
                                channels, MS_MAX_WEIGHTS));
            }
            g.fresnel.resize(channels * kFresnelTableSize);
            for (std::size_t c = 0; c < channels; ++c) {
                const double lambda = table.wavelengths_nm[c];
                const std::complex<double> n_in = material.InsideIndex(lambda);
                const double n_out = material.OutsideIndex(lambda);
                for (int k = 0; k < kFresnelTableSize; ++k) {
                    const double cos_i = double(k) / (kFresnelTableSize - 1);
                    g.fresnel[c * kFresnelTableSize + std::size_t(k)] = static_cast<float>(
                        spectral::FresnelReflectanceTransmittance(cos_i, n_out, n_in)
                            .Reflectance());
                }
            }
            groups.push_back(g);
            break;
        }
        case MaterialKind::kDielectric: {
            const std::size_t count = achromatic_material ? 1 : n_lambda;
            for (std::size_t l = 0; l < count; ++l) {
                Group g;
                g.lambdas = achromatic_material ? all : std::vector<std::size_t>{l};
                g.eta_inside =
                    static_cast<float>(material.InsideIndex(table.wavelengths_nm[l]).real());
                g.eta_outside = static_cast<float>(material.OutsideIndex(table.wavelengths_nm[l]));
                groups.push_back(g);
            }
            break;
        }
    }
    if (achromatic_material && n_lambda > 1 && options.mode != Mode::kWS) {
        notes.push_back(fmt::format(
            "wavelengths: one path trace stands for all {} (the index does not depend on "
            "wavelength)",
            n_lambda));
    }

    meta.notes = notes.Joined();
    outcomes.resize(options.mode == Mode::kWS ? 0 : per_pass);
}

std::vector<Slice> SimulationRun::State::Compute(std::size_t i) {
    const std::size_t bins = header.grid.bin_count();
    std::vector<Slice> slices(header.wavelengths_nm.size());
    const Direction wi = header.incident[i].ToDirection();
    for (std::size_t gi = 0; gi < groups.size() && options.mode != Mode::kWS; ++gi) {
        const Group& g = groups[gi];
        MsSliceParams p{};
        // The key depends on the incident direction only, so the
        // wavelengths of a dispersive dielectric share their random
        // numbers (their noise is correlated, and colours stay smooth).
        p.key = MsMix64(options.seed ^ MsMix64(0x5DEECE66Dull + i));
        for (int a = 0; a < 3; ++a) {
            p.box_min[a] = scene.box_min[a];
            p.box_max[a] = scene.box_max[a];
        }
        p.wi[0] = static_cast<float>(wi.x);
        p.wi[1] = static_cast<float>(wi.y);
        p.wi[2] = static_cast<float>(wi.z);
        std::memcpy(p.footprint, scene.footprint, sizeof p.footprint);
        p.eta_outside = g.eta_outside;
        p.eta_inside = g.eta_inside;
        p.mirror_reflectance = static_cast<float>(material.mirror_reflectance());
        p.eps = scene.eps;
        p.smooth = scene.smooth ? 1 : 0;
        p.material = material.kind() == MaterialKind::kDielectric  ? MS_MATERIAL_DIELECTRIC
                     : material.kind() == MaterialKind::kConductor ? MS_MATERIAL_CONDUCTOR
                                                                   : MS_MATERIAL_MIRROR;
        p.periodic = scene.periodic ? 1 : 0;
        p.max_depth = options.max_depth;
        p.max_wraps = options.max_wraps;
        p.single_bounce = options.mode == Mode::kGS ? 1 : 0;  // WM: all bounces
        p.res_w = header.grid.width;
        p.res_h = header.grid.height;
        p.grid = grid;
        p.n_weights = g.n_weights;
        p.fresnel_size = g.fresnel.empty() ? 0 : kFresnelTableSize;

        const std::size_t channels = g.n_weights == 0 ? 1 : std::size_t(g.n_weights);
        std::vector<Accumulator> acc(channels, Accumulator(bins));
        std::vector<float> weights(per_pass * std::size_t(g.n_weights));
        std::uint64_t rays = 0;
        const auto start = Clock::now();
        Slice probe;
        for (std::uint64_t pass = 0; pass < max_passes; ++pass) {
            p.pass = static_cast<ms_u32>(pass);
            rays += backend->TracePass(p, g.fresnel, outcomes.data(), weights.data());
            Accumulate(outcomes.data(), weights.data(), per_pass, std::size_t(g.n_weights),
                       header.grid.bins_per_hemisphere(), header.incident[i].from_below, acc);
            const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
            double worst = 0.0;
            const bool check_error = options.target_error > 0.0 && pass >= 1;
            if (check_error || options.progress) {
                for (const auto& a : acc) {
                    FillSlice(a, header.grid, probe);
                    worst = std::max({worst, probe.relative_error_dssf, probe.relative_error_peak});
                }
            }
            if (options.progress) {
                options.progress(Progress{i * groups.size() + gi,
                                          header.incident.size() * groups.size(), acc[0].samples,
                                          max_passes * per_pass, worst, seconds});
            }
            if (check_error && worst <= options.target_error) break;
            if (options.time_budget_s > 0.0 && seconds >= options.time_budget_s) break;
        }
        const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
        for (std::size_t k = 0; k < g.lambdas.size(); ++k) {
            const std::size_t l = g.lambdas[k];
            Slice& slice = slices[l];
            FillSlice(acc[std::min(k, channels - 1)], header.grid, slice);
            slice.incident = header.incident[i];
            slice.wavelength_nm = header.wavelengths_nm[l];
            slice.rays = rays;
            slice.seconds = seconds;
            const double dssf = slice.energy.dssf();
            slice.normalisation_factor =
                options.normalisation == Normalisation::kDssf && dssf > 0.0 ? 1.0 / dssf : 1.0;
        }
    }
    if (wave_mode) AddWaveOptics(wave, options, header, i, slices);
    return slices;
}

SimulationRun::SimulationRun(const microgeom::Mesh& mesh, const Material& material,
                             const SimulationOptions& options) {
    ValidateOptions(options);
    ValidateGeometry(mesh, options);
    if (options.mode != Mode::kAuto) {
        state_ = std::make_unique<State>(mesh, material, options);
        return;
    }
    // The cheapest adequate mode (analyze.h), its reasons first in the notes.
    const ModelAnalysis analysis = detail::AnalyzeChecked(mesh, material, options, true);
    SimulationOptions resolved = options;
    resolved.mode = analysis.recommended;
    std::string head = fmt::format("mode: auto chose {}", ModeName(analysis.recommended));
    for (const std::string& r : analysis.reasons) head += "\nmode: " + r;
    if (options.note) {
        for (std::size_t b = 0, e; b <= head.size(); b = e + 1) {
            e = std::min(head.find('\n', b), head.size());
            options.note(head.substr(b, e - b));
        }
    }
    state_ = std::make_unique<State>(mesh, material, resolved);
    std::string& notes = state_->header.metadata.notes;
    notes = head + (notes.empty() ? "" : "\n") + notes;
}

SimulationRun::SimulationRun(const microgeom::Mesh& mesh, const Material& material,
                             const SimulationOptions& options, Checked)
    : state_(std::make_unique<State>(mesh, material, options)) {}

SimulationRun::~SimulationRun() = default;

const BsdfTable& SimulationRun::header() const { return state_->header; }

std::vector<Slice> SimulationRun::Compute(std::size_t incident_index) {
    if (incident_index >= state_->header.incident.size()) {
        throw InvalidArgument(fmt::format("incident direction {}: the run has {}", incident_index,
                                          state_->header.incident.size()));
    }
    return state_->Compute(incident_index);
}

void SimulationRun::Finish(BsdfTable& table) const {
    const SimulationOptions& options = state_->options;
    const Boundary boundary = state_->boundary;
    Notes notes(options.note);
    if (state_->wave_mode) {
        WaveOpticsSummary(state_->wave.plan, table, options.mode == Mode::kWS, notes);
    }
    // Warnings the user should see: where the method's assumptions fail.
    double worst_missed = 0.0, worst_depth = 0.0, worst_side = 0.0;
    for (const Slice& s : table.slices) {
        worst_missed = std::max(worst_missed, s.energy.missed);
        worst_depth = std::max(worst_depth, s.energy.lost_depth);
        worst_side = std::max(worst_side, s.energy.lost_sideways);
    }
    if (worst_missed > 0.0 && boundary == Boundary::kPeriodic) {
        notes.push_back(fmt::format(
            "warning: up to {:.3g} of the flux crossed the patch without meeting it: the surface "
            "has holes",
            worst_missed));
    }
    if (worst_depth > 1e-3) {
        notes.push_back(fmt::format(
            "warning: up to {:.3g} of the flux was lost to the depth limit ({} interactions); "
            "raise --max-depth",
            worst_depth, options.max_depth));
    }
    if (worst_side > 0.01) {
        notes.push_back(fmt::format(
            "warning: up to {:.3g} of the flux left through the sides of the open patch: the "
            "result describes this finite patch, not a surface tiled with it",
            worst_side));
    }
    const std::string closing = notes.Joined();
    if (!closing.empty()) {
        table.metadata.notes += (table.metadata.notes.empty() ? "" : "\n") + closing;
    }
}

BsdfTable SimulationRun::ComputeAll() {
    BsdfTable table = header();
    table.slices.reserve(table.incident.size() * table.wavelengths_nm.size());
    for (std::size_t i = 0; i < table.incident.size(); ++i) {
        for (Slice& slice : state_->Compute(i)) table.slices.push_back(std::move(slice));
    }
    Finish(table);
    return table;
}

std::vector<RunSetting> RunSettings(const SimulationOptions& options) {
    const WaveOptions& w = options.wave;
    return {
        {"--samples", fmt::format("{}", options.samples)},
        {"--target-error", fmt::format("{}", options.target_error)},
        {"--time-budget", fmt::format("{}", options.time_budget_s)},
        {"--seed", fmt::format("{}", options.seed)},
        {"--max-depth", fmt::format("{}", options.max_depth)},
        {"--crease", fmt::format("{}", options.crease_deg)},
        {"max wraps", fmt::format("{}", options.max_wraps)},
        {"--boundary",
         options.boundary ? std::string(BoundaryName(*options.boundary)) : std::string("auto")},
        {"--normalise", std::string(NormalisationName(options.normalisation))},
        {"--backend", std::string(BackendName(ChooseBackend(options).kind))},
        {"--device", options.opencl_device},
        {"--coherence-sigma-um", fmt::format("{}", w.coherence_sigma_um)},
        {"--integrator", std::string(WaveIntegratorName(w.integrator))},
        {"--subsamples", fmt::format("{}", w.direction_subsamples)},
        {"--share-visibility", w.share_visibility ? "on" : "off"},
        {"wave target error", fmt::format("{}", w.target_error)},
        {"wave time budget", fmt::format("{}", w.time_budget_s)},
    };
}

BsdfTable Simulate(const microgeom::Mesh& mesh, const Material& material,
                   const SimulationOptions& options) {
    return SimulationRun(mesh, material, options).ComputeAll();
}

BsdfTable detail::SimulateChecked(const microgeom::Mesh& mesh, const Material& material,
                                  const SimulationOptions& options) {
    return SimulationRun(mesh, material, options, SimulationRun::Checked{}).ComputeAll();
}

}  // namespace microscatter::bsdf
