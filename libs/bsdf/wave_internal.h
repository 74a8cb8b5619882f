// The wave-optics first bounce of modes WS and WM (see
// ../../include/microscatter/bsdf/wave.h for the model): one slice per
// incident direction, all wavelengths at once (they share the visibility
// rays), on the host's threads with Embree for visibility.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "backend.h"
#include "microscatter/bsdf/directions.h"
#include "microscatter/bsdf/material.h"
#include "microscatter/bsdf/wave.h"

namespace microscatter::bsdf::detail {

// How one slice is integrated, and why.
struct WavePlan {
    WaveIntegrator integrator = WaveIntegrator::kFacet;
    int subsamples = 1;         // facet: directions per axis per bin
    std::uint64_t updates = 0;  // Monte Carlo: samples per bin
    double cost = 0.0;          // facet: evaluations; Monte Carlo: samples
    double facet_cost = 0.0;    // what the facet integral would take (evaluations)
    std::string reason;
};

struct WaveSlice {
    // Per wavelength, per bin (OutgoingGrid order): f in 1/sr and its
    // standard error (0 for the deterministic facet integral).
    std::vector<std::vector<double>> f, standard_error;
    // Per wavelength: the fraction of the incident flux sent to the
    // reflection and transmission hemispheres (Σ f·4/(WH)).
    std::vector<double> reflected, transmitted;
    // Monte Carlo: per wavelength, the energy of the estimator's noise floor
    // (Σ over bins of the variance of its phasor means, as a flux fraction),
    // which the debiasing removes only in expectation; 0 for the facet integral.
    std::vector<double> noise;
    std::uint64_t rays = 0;
    std::uint64_t evaluations = 0;  // phase evaluations (facet) or samples (Monte Carlo)
    double seconds = 0.0;
};

class WaveSolver {
  public:
    // scene: as for the path tracer (its face normals decide the sides).
    // RuntimeFailure if Embree cannot build the visibility scene.
    WaveSolver(const TraceScene& scene, const Material& material, const WaveOptions& options,
               int threads);
    ~WaveSolver();
    WaveSolver(const WaveSolver&) = delete;
    WaveSolver& operator=(const WaveSolver&) = delete;

    // samples: the slice's sample budget (Monte Carlo: samples per slice, as
    // the path tracer counts them).
    WavePlan Plan(const std::vector<double>& wavelengths_nm, const OutgoingGrid& grid,
                  std::uint64_t samples) const;
    // key: the slice's random stream (Monte Carlo).
    WaveSlice Compute(const WavePlan& plan, const IncidentDirection& incident,
                      const std::vector<double>& wavelengths_nm, const OutgoingGrid& grid,
                      std::uint64_t key) const;

    // ∫ w² dA' over the plane the light falls on (µm²): the window's power.
    double WindowPower() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace microscatter::bsdf::detail
