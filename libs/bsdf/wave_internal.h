// The wave-optics first bounce of modes WS and WM (see
// ../../include/microscatter/bsdf/wave.h for the model): one slice per
// incident direction, all wavelengths at once (they share the visibility
// rays), visibility by Embree on the host's threads, the facet integral's
// phasor sums there too or in an OpenCL kernel (kernels/wave.cl).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "backend.h"
#include "kernels/phase.h"
#include "microscatter/bsdf/directions.h"
#include "microscatter/bsdf/material.h"
#include "microscatter/bsdf/wave.h"

namespace microscatter::bsdf::detail {

// How the slices of a run are integrated, and why: every integrator's
// predicted cost and error (the error as the relative L2 error of a slice's
// first bounce; 0 for the facet integral, exact for the triangles when its
// directions resolve the peaks; infinite where it cannot be used).
struct WaveEstimate {
    double evaluations = 0.0;  // facet: phase evaluations; orders: facet-node; mc: samples
    double rays = 0.0;         // visibility rays
    double seconds = 0.0;      // per slice, on this machine's threads (wave.cpp's rates)
    double error = 0.0;
    bool available = false;
    std::string unavailable;  // why not, when not available
};
struct WavePlan {
    WaveIntegrator integrator = WaveIntegrator::kFacet;
    int subsamples = 1;         // directions per axis per bin
    std::uint64_t updates = 0;  // Monte Carlo: samples per bin
    WaveEstimate facet, orders, mc;
    // orders: the Chebyshev interpolation's bound per order, relative to the
    // order's Σ|a|·area (see wave.cpp), and the tile's cells (FindCells).
    double node_tolerance = 1e-5;
    int cells_x = 1, cells_y = 1;
    std::string reason;
    std::string warning;  // when the facet integral under-resolves the peaks, else empty
    const WaveEstimate& chosen() const {
        return integrator == WaveIntegrator::kFacet    ? facet
               : integrator == WaveIntegrator::kOrders ? orders
                                                       : mc;
    }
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
    // Per wavelength, per bin: the coherent part of f (C5 §4): the far field
    // of the mean surface, a flat interface whose amplitude is the
    // window-weighted (w²) mean of a·e^{i q_z z} over the lit and seen
    // surface, |χ·W̃(q_t)|², W̃ the window's transform. The incoherent
    // (diffracted) part is f − coherent: by Parseval the cross term between
    // the two fields integrates to zero over the specular peak, not bin by bin.
    std::vector<std::vector<double>> coherent;
    std::vector<double> coherent_reflected, coherent_transmitted;  // Σ coherent·Ω per hemisphere
    // C5 Eq 20 per wavelength, as fractions of the incident flux: the first
    // bounce's light toward directions where the surface masks it, by wave
    // optics (|S_msk|², visibility toward ωo inverted) and by geometric
    // optics (Φ1_msk: facets whose mirror or refracted ray meets the surface
    // again, which the path tracer's indirect term carries on). Their
    // difference is the masked diffracted light the model omits (f_lost).
    std::vector<double> masked_wave, masked_geometric;
    std::uint64_t rays = 0;
    std::uint64_t evaluations = 0;  // phase evaluations (facet) or samples (Monte Carlo)
    double seconds = 0.0;
};

// The facet integral of one slice as the evaluators take it: the lit
// facets, their amplitudes and the wave-vector factors (WaveFacets, the same
// for the whole slice), and a chunk of its bins' rows (WaveRows): every
// row's n_sub² directions × wavelengths, s and p, are summed into
// out[((row·n_sub² + k)·n_lambda + l)·2 + pol].
struct WaveFacets {
    MsWaveParams params{};
    std::vector<MsWaveFacet> facets;          // lit facets
    std::vector<MsWaveAmplitude> amplitudes;  // [(l·2 + side)·facets + f], side 1: transmission
    std::vector<double> k;                    // 3 per wavelength, see MsWaveParams
};
struct WaveRows {
    std::vector<std::uint32_t> list;  // the rows' facet indices
    std::vector<MsWaveRow> rows;
};

// An evaluator of WaveRows on another device (the host's own shares vertex
// phases between facets and lives in wave.cpp).
class WaveKernel {
  public:
    virtual ~WaveKernel() = default;
    virtual std::string device() const = 0;
    // The slice's facets, kept on the device for the Evaluate calls that follow.
    virtual void Load(const WaveFacets& facets) = 0;
    // out is resized to rows × n_sub² × n_lambda × 2.
    virtual void Evaluate(const WaveRows& rows, std::vector<MsCx>& out) = 0;
    // The per-order evaluator's sums of the loaded facets (kernels/phase.h's
    // MsOrderItem), flags: visibility rows × facets (0 facing away, 1 seen,
    // 2 masked); out is resized to items × MS_ORDER_SUMS.
    virtual void OrderSums(const std::vector<MsOrderItem>& items,
                           const std::vector<std::uint8_t>& flags, std::vector<MsCx>& out) = 0;
};

// The OpenCL evaluator (kernels/wave.cl, double precision): device as for
// MakeOpenClBackend. RuntimeFailure if there is no such device, it lacks
// cl_khr_fp64, or the kernel does not build (or OpenCL is not built in).
std::unique_ptr<WaveKernel> MakeOpenClWaveKernel(const std::string& device);

class WaveSolver {
  public:
    // scene: as for the path tracer (its face normals decide the sides).
    // kernel: evaluates the facet integral's sums (null: the host's threads).
    // RuntimeFailure if Embree cannot build the visibility scene.
    WaveSolver(const TraceScene& scene, const Material& material, const WaveOptions& options,
               int threads, std::unique_ptr<WaveKernel> kernel = nullptr);
    ~WaveSolver();
    WaveSolver(const WaveSolver&) = delete;
    WaveSolver& operator=(const WaveSolver&) = delete;

    // samples: the slice's sample budget (Monte Carlo: samples per slice, as
    // the path tracer counts them).
    // incident: the run's directions (the plan is the worst slice's). kAuto
    // with nothing predicted to meet the target within the budget:
    // InvalidArgument, naming each integrator's cost and what would help.
    WavePlan Plan(const std::vector<double>& wavelengths_nm, const OutgoingGrid& grid,
                  std::uint64_t samples, const std::vector<IncidentDirection>& incident) const;
    // key: the slice's random stream (Monte Carlo). progress (may be empty):
    // called from the calling thread with the fraction of the slice's bins
    // done (the facet integral, at least 16 times a slice).
    WaveSlice Compute(const WavePlan& plan, const IncidentDirection& incident,
                      const std::vector<double>& wavelengths_nm, const OutgoingGrid& grid,
                      std::uint64_t key,
                      const std::function<void(double)>& progress = nullptr) const;

    // ∫ w² dA' over the plane the light falls on (µm²): the window's power.
    double WindowPower() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

static_assert(sizeof(MsCx) == 16, "MsCx must match the OpenCL layout");
static_assert(sizeof(MsWaveFacet) == 144, "MsWaveFacet must match the OpenCL layout");
static_assert(sizeof(MsWaveAmplitude) == 64, "MsWaveAmplitude must match the OpenCL layout");
static_assert(sizeof(MsWaveRow) == 56, "MsWaveRow must match the OpenCL layout");
static_assert(sizeof(MsWaveParams) == 96, "MsWaveParams must match the OpenCL layout");
static_assert(sizeof(MsOrderItem) == 48, "MsOrderItem must match the OpenCL layout");

}  // namespace microscatter::bsdf::detail
