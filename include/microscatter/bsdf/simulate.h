// The BSDF generator's geometric-optics half (thesis C5 §3.1-3.2, §5, App. A;
// thesis §3.3.2): Monte Carlo over the measurement equation, one slice per
// incident direction and wavelength, by path tracing the explicit
// microgeometry with smooth microfacets.
//
// Estimator. Paths start uniformly on the footprint A' of the patch (the tile
// on its reference plane) and travel along -wi; the incident flux through A'
// is E·A' and every path carries an equal share of it, times its weight
// (1 for a dielectric, whose Fresnel split is a Russian roulette; the product
// of F_r at its hits for a conductor or mirror). A bin of projected solid
// angle 4/(WH) (Eq 11) that receives the share S of the flux therefore has
//     f = S / (4/(WH)) = (WH/4)·(1/N)·Σ_paths in bin weight,
// which is C5 Eq 12 / Eq 22 for deterministic specular paths whose flux is
// conserved along the path: Eq 22 as printed also weights each path by
// |m·ωo|/|m·n| and divides by Ωi|n·ωi|; these do not cancel for specular
// paths and make R + T ≠ 1 for a flat dielectric, which the thesis then
// removes by normalising (§3.3.2). We keep the conserving form and offer the
// normalisation as an option (Normalisation::kDssf).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "microscatter/bsdf/directions.h"
#include "microscatter/bsdf/material.h"
#include "microscatter/bsdf/table.h"
#include "microscatter/bsdf/wave.h"
#include "microscatter/microgeom/mesh.h"

namespace microscatter::bsdf {

enum class BackendKind { kAuto, kEmbree, kOpenCl };
std::string_view BackendName(BackendKind kind);  // "auto", "embree", "opencl"
BackendKind ParseBackend(std::string_view name);

struct Progress {
    std::size_t slice = 0;          // index of the slice being computed
    std::size_t slices = 0;         // total
    std::uint64_t samples = 0;      // done in this slice
    std::uint64_t samples_max = 0;  // planned for this slice (the cap)
    double relative_error = 0.0;    // worst of DSSF and peak so far
    double seconds = 0.0;           // in this slice
    // The wave-optics first bounce (WS, WM; after WM's path tracing):
    // samples / samples_max is then the fraction of the slice's bins done.
    bool wave = false;
};

struct SimulationOptions {
    Mode mode = Mode::kGM;
    std::vector<IncidentDirection> incident = {IncidentDirection{}};
    OutgoingGrid grid;
    // Wavelengths to tabulate; empty: 550 nm alone for a wavelength-
    // independent material (the result is achromatic), else the spectral
    // sampling's default bands (spectral::SpectralSampling::Uniform()).
    std::vector<double> wavelengths_nm;
    // Stopping rules per slice, whichever comes first: the sample cap, the
    // target relative standard error of the slice's DSSF and of its peak bins
    // (0: off), the time budget in seconds (0: off). Samples come in whole
    // passes of a jittered grid² stratified grid over the footprint.
    std::uint64_t samples = 5'000'000;
    double target_error = 0.0;
    double time_budget_s = 0.0;
    std::uint64_t seed = 1;
    int max_depth = 100;  // interactions before a path counts as lost
    // Shading normals: interpolated across each triangle from corner normals
    // averaged over the faces within this angle (degrees) of each other, so a
    // tessellated curved surface scatters like the smooth one; sharper edges
    // stay sharp. 0: flat facets (each triangle reflects like a mirror).
    double crease_deg = 30.0;
    int max_wraps = 10000;
    // Empty: periodic when the mesh tiles, else open. Periodic on a mesh that
    // does not tile is an InvalidArgument.
    std::optional<Boundary> boundary;
    Normalisation normalisation = Normalisation::kNone;
    // Modes WS and WM: the first bounce by scalar diffraction (wave.h).
    WaveOptions wave;
    BackendKind backend = BackendKind::kAuto;
    std::string opencl_device;  // see ListOpenClDevices
    int threads = 0;            // Embree: 0 = all hardware threads
    // Called after every pass (from the calling thread).
    std::function<void(const Progress&)> progress;
    // Called with each line of the result's notes as it is decided (the
    // choices before the work they govern, warnings as they are found), from
    // the calling thread; the lines also end up in metadata.notes.
    std::function<void(const std::string&)> note;
    std::string command_line;  // recorded in the metadata
};

namespace detail {
// Simulate for options and mesh already checked (simulate_internal.h).
BsdfTable SimulateChecked(const microgeom::Mesh& mesh, const Material& material,
                          const SimulationOptions& options);
}  // namespace detail

// InvalidArgument naming the option for any bad value (θi ≥ 90°, resolution
// 0, samples 0, negative error or budget, conflicting boundary).
void ValidateOptions(const SimulationOptions& options);

// Checks the mesh before any work: indices, finite positions, a consistent
// orientation (without it there is no telling which side is the material),
// and periodic only when it tiles. InvalidArgument naming the mesh's source
// and the defect.
void ValidateGeometry(const microgeom::Mesh& mesh, const SimulationOptions& options);

// Computes every slice. GS and GM trace paths; WS replaces the first bounce
// by the Kirchhoff integrals of wave.h (no path tracing); WM adds to it the
// paths' indirect term (C5 Eq 19). RuntimeFailure if the backend fails.
BsdfTable Simulate(const microgeom::Mesh& mesh, const Material& material,
                   const SimulationOptions& options);

// One run computed an incident direction at a time, in any order and in any
// process: what distributed, sharded and resumed runs are built on (Simulate
// is its loop over every direction). The random numbers of a direction are
// keyed by the seed and its index alone, and nothing carries over from one
// direction to the next, so its slices are the same bits whichever process
// computes them, in whatever order (except under --time-budget, which stops
// by the clock).
class SimulationRun {
  public:
    // Everything Simulate does before the work: validates (InvalidArgument),
    // resolves Mode::kAuto, builds the scene and backend and plans the wave
    // optics, saying its choices through options.note.
    SimulationRun(const microgeom::Mesh& mesh, const Material& material,
                  const SimulationOptions& options);
    ~SimulationRun();
    SimulationRun(const SimulationRun&) = delete;
    SimulationRun& operator=(const SimulationRun&) = delete;

    // The table without slices: the metadata (with the notes said so far),
    // grid, wavelengths and incident directions.
    const BsdfTable& header() const;
    // The slices of incident direction `incident_index`, one per wavelength in
    // the table's order. One call at a time; options.progress is called from
    // the calling thread.
    std::vector<Slice> Compute(std::size_t incident_index);
    // The notes that sum up the slices (the wave optics' measured cost, flux
    // lost to holes, depth or the sides), said through options.note and
    // appended to table.metadata.notes. `table` is the header with every
    // slice, computed here or elsewhere; the bins may be left out (only the
    // energy and wave terms are read).
    void Finish(BsdfTable& table) const;
    // Every direction in order, then Finish: Simulate's result.
    BsdfTable ComputeAll();

  private:
    friend BsdfTable detail::SimulateChecked(const microgeom::Mesh&, const Material&,
                                             const SimulationOptions&);
    struct Checked {};
    // For options and mesh already validated, options.mode not kAuto.
    SimulationRun(const microgeom::Mesh& mesh, const Material& material,
                  const SimulationOptions& options, Checked);
    struct State;
    std::unique_ptr<State> state_;
};

// The options a run's result depends on beyond its table's header (geometry,
// material, mode, grid, wavelengths, incident directions), named as
// bsdfgen's options: what a resumed run and merged shards must share
// (folder.h). Not the threads, progress or output.
std::vector<RunSetting> RunSettings(const SimulationOptions& options);

// The backend kAuto resolves to here, and why (one line).
struct BackendChoice {
    BackendKind kind;
    std::string reason;
};
BackendChoice ChooseBackend(const SimulationOptions& options);

// OpenCL devices the library can use, one line each ("0:0 Portable Computing
// Language: cpu-..."), or one line saying why there are none.
std::vector<std::string> ListOpenClDevices();

}  // namespace microscatter::bsdf
