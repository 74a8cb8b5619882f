#include "distributed.h"

#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <type_traits>

#include "microscatter/core/error.h"

#ifdef MICROSCATTER_HAVE_MPI
#include <mpi.h>

#include <deque>
#include <mutex>
#include <thread>
#endif

namespace bs = microscatter::bsdf;

namespace bsdfgen {

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

#ifdef MICROSCATTER_HAVE_MPI

bool mpi_started = false;

// Message tags between rank 0 and the others.
enum Tag : int {
    kReady = 1,   // worker → 0: ready for work (empty)
    kWork = 2,    // 0 → worker: one std::int64_t, the direction, or -1: stop
    kResult = 3,  // worker → 0: a packed direction (Pack)
    kFailed = 4,  // worker → 0: the direction (8 bytes), then the error message
};

// A direction's slices as bytes, the same executable on every rank: the
// plain structs are copied as they are, the bins as arrays.
class Packer {
  public:
    template <typename T>
    void Put(const T& value) {
        static_assert(std::is_trivially_copyable_v<T>);
        const auto* p = reinterpret_cast<const char*>(&value);
        bytes.insert(bytes.end(), p, p + sizeof(T));
    }
    void Put(const std::vector<float>& values) {
        Put(std::uint64_t(values.size()));
        const auto* p = reinterpret_cast<const char*>(values.data());
        bytes.insert(bytes.end(), p, p + values.size() * sizeof(float));
    }
    std::vector<char> bytes;
};

class Unpacker {
  public:
    Unpacker(const char* data, std::size_t size) : p_(data), end_(data + size) {}
    template <typename T>
    void Get(T& value) {
        static_assert(std::is_trivially_copyable_v<T>);
        Need(sizeof(T));
        std::memcpy(&value, p_, sizeof(T));
        p_ += sizeof(T);
    }
    void Get(std::vector<float>& values) {
        std::uint64_t n = 0;
        Get(n);
        Need(n * sizeof(float));
        values.resize(n);
        std::memcpy(values.data(), p_, n * sizeof(float));
        p_ += n * sizeof(float);
    }

  private:
    void Need(std::size_t n) const {
        if (std::size_t(end_ - p_) < n) {
            throw microscatter::RuntimeFailure("MPI: a truncated result message");
        }
    }
    const char* p_;
    const char* end_;
};

// Every field of a slice, in the order both sides of a message take them.
template <typename Slice, typename Field>
void SliceFields(Slice& s, Field&& field) {
    field(s.incident);
    field(s.wavelength_nm);
    field(s.direct);
    field(s.indirect);
    field(s.standard_error);
    field(s.coherent);
    field(s.wave);
    field(s.energy);
    field(s.energy_standard_error);
    field(s.samples);
    field(s.rays);
    field(s.seconds);
    field(s.relative_error_dssf);
    field(s.relative_error_peak);
    field(s.normalisation_factor);
}

std::vector<char> Pack(std::int64_t index, double seconds, const std::vector<bs::Slice>& slices) {
    Packer p;
    p.Put(index);
    p.Put(seconds);
    p.Put(std::uint64_t(slices.size()));
    for (const bs::Slice& s : slices) {
        SliceFields(s, [&](const auto& value) { p.Put(value); });
    }
    return std::move(p.bytes);
}

std::vector<bs::Slice> Unpack(const std::vector<char>& bytes, std::int64_t& index,
                              double& seconds) {
    Unpacker u(bytes.data(), bytes.size());
    u.Get(index);
    u.Get(seconds);
    std::uint64_t n = 0;
    u.Get(n);
    std::vector<bs::Slice> slices(n);
    for (bs::Slice& s : slices) {
        SliceFields(s, [&](auto& value) { u.Get(value); });
    }
    return slices;
}

std::string DirectionName(const bs::BsdfTable& header, std::size_t i) {
    const bs::IncidentDirection& d = header.incident[i];
    return fmt::format("incident direction {} (theta {} deg, phi {} deg{})", i, d.theta_deg,
                       d.phi_deg, d.from_below ? ", from below" : "");
}

void SendWork(int rank, std::int64_t index) {
    MPI_Send(&index, 1, MPI_INT64_T, rank, kWork, MPI_COMM_WORLD);
}

// Ranks other than 0: ask, compute, send, until told to stop.
void Work(bs::SimulationRun& run) {
    MPI_Send(nullptr, 0, MPI_CHAR, 0, kReady, MPI_COMM_WORLD);
    for (;;) {
        std::int64_t index = -1;
        MPI_Recv(&index, 1, MPI_INT64_T, 0, kWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (index < 0) return;
        const auto start = Clock::now();
        std::vector<bs::Slice> slices;
        try {
            slices = run.Compute(std::size_t(index));
        } catch (const std::exception& e) {
            std::vector<char> message(sizeof index);
            std::memcpy(message.data(), &index, sizeof index);
            message.insert(message.end(), e.what(), e.what() + std::strlen(e.what()));
            MPI_Send(message.data(), int(message.size()), MPI_CHAR, 0, kFailed, MPI_COMM_WORLD);
            return;  // rank 0 ends the run
        }
        const std::vector<char> bytes = Pack(index, SecondsSince(start), slices);
        MPI_Send(bytes.data(), int(bytes.size()), MPI_CHAR, 0, kResult, MPI_COMM_WORLD);
    }
}

// Rank 0: hands out `todo` in order, computes on a second thread, and
// passes every result to `done` on this thread.
void Coordinate(const Ranks& ranks, bs::SimulationRun& run, const std::vector<std::size_t>& todo,
                const DirectionDone& done) {
    std::mutex mutex;
    std::size_t next = 0;  // into todo
    struct Local {
        std::size_t index;
        std::vector<bs::Slice> slices;
        double seconds;
    };
    std::deque<Local> local_results;
    std::exception_ptr local_error;
    std::size_t local_failed_index = 0;
    bool local_finished = false;
    auto take = [&]() -> std::int64_t {
        std::lock_guard<std::mutex> lock(mutex);
        if (next >= todo.size() || local_error) return -1;
        return std::int64_t(todo[next++]);
    };
    std::thread local([&] {
        for (std::int64_t i; (i = take()) >= 0;) {
            const auto start = Clock::now();
            try {
                std::vector<bs::Slice> slices = run.Compute(std::size_t(i));
                std::lock_guard<std::mutex> lock(mutex);
                local_results.push_back(
                    Local{std::size_t(i), std::move(slices), SecondsSince(start)});
            } catch (...) {
                std::lock_guard<std::mutex> lock(mutex);
                local_error = std::current_exception();
                local_failed_index = std::size_t(i);
                break;
            }
        }
        std::lock_guard<std::mutex> lock(mutex);
        local_finished = true;
    });
    int workers = ranks.size - 1;  // still running
    std::size_t received = 0;
    std::string failure;
    while (received < todo.size() || workers > 0) {
        bool idle = true;
        int flag = 0;
        MPI_Status status;
        MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
        if (flag) {
            idle = false;
            int count = 0;
            MPI_Get_count(&status, MPI_CHAR, &count);
            std::vector<char> bytes(std::size_t(std::max(count, 0)));
            MPI_Recv(bytes.data(), count, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG,
                     MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            if (status.MPI_TAG == kFailed) {
                std::int64_t index = 0;
                std::memcpy(&index, bytes.data(), sizeof index);
                failure = fmt::format("rank {} failed on {}: {}", status.MPI_SOURCE,
                                      DirectionName(run.header(), std::size_t(index)),
                                      std::string(bytes.begin() + sizeof index, bytes.end()));
                break;
            }
            if (status.MPI_TAG == kResult) {
                std::int64_t index = 0;
                double seconds = 0.0;
                std::vector<bs::Slice> slices = Unpack(bytes, index, seconds);
                done(std::size_t(index), slices, status.MPI_SOURCE, seconds);
                ++received;
            }
            const std::int64_t work = take();
            SendWork(status.MPI_SOURCE, work);
            if (work < 0) --workers;
        }
        std::deque<Local> ready;
        bool local_done = false;
        std::exception_ptr error;
        {
            std::lock_guard<std::mutex> lock(mutex);
            ready.swap(local_results);
            local_done = local_finished;
            error = local_error;
        }
        for (Local& r : ready) {
            idle = false;
            done(r.index, r.slices, 0, r.seconds);
            ++received;
        }
        if (error) {
            try {
                std::rethrow_exception(error);
            } catch (const std::exception& e) {
                failure = fmt::format("rank 0 failed on {}: {}",
                                      DirectionName(run.header(), local_failed_index), e.what());
            }
            break;
        }
        if (idle) {
            if (local_done && received < todo.size() && workers == 0) {
                failure = "MPI: the ranks stopped before every direction was computed";
                break;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
    }
    if (!failure.empty()) {
        // Every direction that finished is written; the rest of the job
        // (rank 0's own thread included) ends here.
        fmt::print(stderr,
                   "bsdfgen: error: {}\nbsdfgen: every direction finished before is kept: run "
                   "the same command with --resume to compute the rest\n",
                   failure);
        std::fflush(stderr);
        MPI_Abort(MPI_COMM_WORLD, 1);
    }
    local.join();
}

#endif  // MICROSCATTER_HAVE_MPI

}  // namespace

Ranks InitRanks(int& argc, char**& argv) {
    Ranks ranks;
#ifdef MICROSCATTER_HAVE_MPI
    // Started by mpirun (OpenMPI) or another PMI launcher: join the job. A
    // plain start stays a single process without MPI's start-up cost.
    if (std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") ||
        std::getenv("PMIX_RANK")) {
        int provided = 0;
        MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
        mpi_started = true;
        MPI_Comm_rank(MPI_COMM_WORLD, &ranks.rank);
        MPI_Comm_size(MPI_COMM_WORLD, &ranks.size);
    }
#else
    (void)argc;
    (void)argv;
#endif
    return ranks;
}

void FinalizeRanks() {
#ifdef MICROSCATTER_HAVE_MPI
    if (mpi_started) MPI_Finalize();
    mpi_started = false;
#endif
}

void AbortRanks(int code) {
#ifdef MICROSCATTER_HAVE_MPI
    if (mpi_started) MPI_Abort(MPI_COMM_WORLD, code);
#else
    (void)code;
#endif
}

void ComputeDirections(const Ranks& ranks, bs::SimulationRun& run,
                       const std::vector<std::size_t>& todo, const DirectionDone& done) {
#ifdef MICROSCATTER_HAVE_MPI
    if (ranks.size > 1) {
        if (ranks.root()) {
            Coordinate(ranks, run, todo, done);
        } else {
            Work(run);
        }
        return;
    }
#endif
    (void)ranks;
    for (const std::size_t i : todo) {
        const auto start = Clock::now();
        std::vector<bs::Slice> slices = run.Compute(i);
        done(i, slices, 0, SecondsSince(start));
    }
}

}  // namespace bsdfgen
