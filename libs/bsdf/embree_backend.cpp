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
#include <cstring>
#include <mutex>
#include <thread>

#include "backend.h"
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

// Embree reports errors through a callback; the first one is kept and thrown
// at the call that caused it.
struct ErrorSink {
    std::mutex mutex;
    std::string message;
};

void OnEmbreeError(void* user, RTCError code, const char* text) {
    auto* sink = static_cast<ErrorSink*>(user);
    std::lock_guard<std::mutex> lock(sink->mutex);
    if (sink->message.empty()) {
        sink->message = fmt::format("Embree error {}: {}", static_cast<int>(code),
                                    text != nullptr ? text : "(no message)");
    }
}

class EmbreeBackend final : public TraceBackend {
  public:
    EmbreeBackend(const TraceScene& scene, int threads)
        : scene_(scene),
          threads_(threads > 0 ? threads : int(std::thread::hardware_concurrency())) {
        if (threads_ < 1) threads_ = 1;
        device_ = rtcNewDevice("");
        if (device_ == nullptr) {
            throw RuntimeFailure(fmt::format("Embree: rtcNewDevice failed (error {})",
                                             static_cast<int>(rtcGetDeviceError(nullptr))));
        }
        rtcSetDeviceErrorFunction(device_, OnEmbreeError, &errors_);
        const microgeom::Mesh& mesh = *scene.mesh;
        RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
        // Copies (Embree needs its vertex buffer padded past the last vertex,
        // which the mesh's vector does not promise); a few MB, once.
        auto* vertices = static_cast<float*>(
            rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                    3 * sizeof(float), mesh.positions.size()));
        auto* indices = static_cast<unsigned*>(
            rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                    3 * sizeof(unsigned), mesh.triangles.size()));
        if (vertices == nullptr || indices == nullptr) Check("allocating the geometry buffers");
        std::memcpy(vertices, mesh.positions.data(), mesh.positions.size() * sizeof(float) * 3);
        std::memcpy(indices, mesh.triangles.data(), mesh.triangles.size() * sizeof(unsigned) * 3);
        rtcCommitGeometry(geometry);
        scene_handle_ = rtcNewScene(device_);
        // Robust: no leaks between adjacent triangles of a closed surface.
        rtcSetSceneFlags(scene_handle_, RTC_SCENE_FLAG_ROBUST);
        rtcSetSceneBuildQuality(scene_handle_, RTC_BUILD_QUALITY_HIGH);
        rtcAttachGeometry(scene_handle_, geometry);
        rtcReleaseGeometry(geometry);
        rtcCommitScene(scene_handle_);
        Check("building the scene");
        arena_.initialize(threads_);
    }

    ~EmbreeBackend() override {
        if (scene_handle_ != nullptr) rtcReleaseScene(scene_handle_);
        if (device_ != nullptr) rtcReleaseDevice(device_);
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
        RTCScene scene = scene_handle_;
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
        Check("tracing");
        return rays.load();
    }

  private:
    void Check(const char* what) {
        std::lock_guard<std::mutex> lock(errors_.mutex);
        if (!errors_.message.empty()) {
            std::string message = fmt::format("{} ({})", errors_.message, what);
            errors_.message.clear();
            throw RuntimeFailure(message);
        }
    }

    const TraceScene& scene_;
    int threads_;
    ErrorSink errors_;
    RTCDevice device_ = nullptr;
    RTCScene scene_handle_ = nullptr;
    tbb::task_arena arena_;
};

}  // namespace

std::unique_ptr<TraceBackend> MakeEmbreeBackend(const TraceScene& scene, int threads) {
    return std::make_unique<EmbreeBackend>(scene, threads);
}

}  // namespace microscatter::bsdf::detail
