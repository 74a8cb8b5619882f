// The Embree backend: the shared path code of kernels/path.h on the host's
// threads, each ray query one rtcIntersect1. Samples are handed out in chunks
// of consecutive indices, which are spatially coherent tiles of the footprint
// (path.h), so a thread's rays stay in one region of the BVH
// (../../shared/DEPS.md pitfall 3).
#include <embree3/rtcore.h>
#include <fmt/format.h>
#include <pmmintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <xmmintrin.h>

#include <atomic>
#include <thread>

#include "backend.h"
#include "embree_scene.h"
#include "microscatter/core/error.h"

// Host scene queries for path.h (C linkage-free statics at file scope, where
// path.h's functions live too).
#define MS_SCENE_PARAMS RTCScene ms_scene
#define MS_SCENE_ARGS ms_scene

static inline int MsIntersect(RTCScene scene, MsVec3 org, MsVec3 dir, float tfar, float* t_hit,
                              ms_u32* prim, float* b1, float* b2) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh;
    rh.ray.org_x = org.x;
    rh.ray.org_y = org.y;
    rh.ray.org_z = org.z;
    rh.ray.dir_x = dir.x;
    rh.ray.dir_y = dir.y;
    rh.ray.dir_z = dir.z;
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = tfar;
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return 0;
    *t_hit = rh.ray.tfar;
    *prim = rh.hit.primID;
    *b1 = rh.hit.u;
    *b2 = rh.hit.v;
    return 1;
}

#include "kernels/path_host.h"

namespace microscatter::bsdf::detail {
namespace {

class EmbreeBackend final : public TraceBackend {
  public:
    EmbreeBackend(const TraceScene& scene, int threads)
        : scene_(scene),
          threads_(threads > 0 ? threads : int(std::thread::hardware_concurrency())),
          embree_(*scene.mesh) {
        if (threads_ < 1) threads_ = 1;
        arena_.initialize(threads_);
    }

    std::string name() const override { return "embree"; }
    std::string device() const override {
        return fmt::format("Embree {}.{}.{}, {} thread{}", RTC_VERSION_MAJOR, RTC_VERSION_MINOR,
                           RTC_VERSION_PATCH, threads_, threads_ == 1 ? "" : "s");
    }

    std::uint64_t TracePass(const MsSliceParams& params, const std::vector<float>& fresnel,
                            MsPathOutcome* outcomes, float* weights) override {
        const std::size_t count =
            static_cast<std::size_t>(params.grid) * static_cast<std::size_t>(params.grid);
        const std::size_t n_weights = static_cast<std::size_t>(params.n_weights);
        const float* normals = scene_.face_normals.data();
        const float* table = fresnel.empty() ? nullptr : fresnel.data();
        RTCScene scene = embree_.scene();
        std::atomic<std::uint64_t> rays{0};
        // 4096 samples = 64 tiles of 8x8 strata: a coherent region per task.
        constexpr std::size_t kChunk = 4096;
        arena_.execute([&] {
            tbb::parallel_for(
                tbb::blocked_range<std::size_t>(0, count, kChunk),
                [&](const tbb::blocked_range<std::size_t>& range) {
                    // Embree wants flush-to-zero in every thread that traces (pitfall 2).
                    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
                    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
                    ms_u32 local_rays = 0;
                    float scratch[MS_MAX_WEIGHTS];
                    for (std::size_t s = range.begin(); s != range.end(); ++s) {
                        MsTracePath(scene, normals, table, &params, static_cast<ms_u32>(s),
                                    &outcomes[s], scratch, &local_rays);
                        for (std::size_t c = 0; c < n_weights; ++c) {
                            weights[s * n_weights + c] = scratch[c];
                        }
                    }
                    rays.fetch_add(local_rays, std::memory_order_relaxed);
                },
                tbb::simple_partitioner());
        });
        embree_.Check("tracing");
        return rays.load();
    }

  private:
    const TraceScene& scene_;
    int threads_;
    EmbreeScene embree_;
    tbb::task_arena arena_;
};

}  // namespace

std::unique_ptr<TraceBackend> MakeEmbreeBackend(const TraceScene& scene, int threads) {
    return std::make_unique<EmbreeBackend>(scene, threads);
}

}  // namespace microscatter::bsdf::detail
