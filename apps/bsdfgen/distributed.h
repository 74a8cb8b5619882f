// bsdfgen's distributed runs: `mpirun -np N bsdfgen run ...` splits a run's
// incident directions across the ranks with dynamic load balancing (a rank
// asks for the next direction when it finishes one; directions differ in
// cost by 10x between normal and grazing incidence). Rank 0 hands out the
// work, computes too (on a second thread) and receives and writes every
// result, so the output is the one a single process writes, bit for bit
// (SimulationRun keys each direction's random numbers by its index).
// Without MPI (built without it, or not started by mpirun) everything runs in
// this process.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "microscatter/bsdf/simulate.h"

namespace bsdfgen {

struct Ranks {
    int rank = 0;
    int size = 1;
    bool root() const { return rank == 0; }
};

// MPI_Init when the process was started by an MPI launcher (its environment
// says so), else nothing; the ranks either way. Call once, first.
Ranks InitRanks(int& argc, char**& argv);
// MPI_Finalize if InitRanks initialised MPI.
void FinalizeRanks();
// Ends every rank at once with `code` after an error on any (MPI_Abort), or
// returns if this is one process.
void AbortRanks(int code);

// Computes the incident directions `todo` of `run` across the ranks (every
// rank calls it with the same run; only rank 0's `todo` is read, the others
// are handed directions one at a time). `done` is called on rank 0, on
// the calling thread, once per direction as it arrives, with the rank that
// computed it and its seconds. A failure on any rank ends the job on every
// rank (MPI_Abort, exit status 1) with a message naming the rank and the
// direction, after `done` has seen every direction that finished before it.
// In one process an error propagates as usual.
using DirectionDone =
    std::function<void(std::size_t incident_index, std::vector<microscatter::bsdf::Slice>& slices,
                       int rank, double seconds)>;
void ComputeDirections(const Ranks& ranks, microscatter::bsdf::SimulationRun& run,
                       const std::vector<std::size_t>& todo, const DirectionDone& done);

}  // namespace bsdfgen
