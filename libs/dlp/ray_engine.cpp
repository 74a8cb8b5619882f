// The ray engine (ray_engine.h): Embree, vertical rays, parity.
#include "ray_engine.h"

#include <embree3/rtcore.h>
#include <fmt/format.h>
#include <pmmintrin.h>
#include <tbb/parallel_for.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>

#include "microscatter/core/error.h"

namespace microscatter::dlp::detail {

namespace {

// Embree's C API edge: errors are kept here and thrown at the call site.
struct EmbreeErrors {
    std::mutex mutex;
    std::string message;
    static void OnError(void* user, RTCError code, const char* text) {
        auto* self = static_cast<EmbreeErrors*>(user);
        const std::lock_guard<std::mutex> lock(self->mutex);
        if (self->message.empty()) {
            self->message = fmt::format("Embree error {}: {}", static_cast<int>(code),
                                        text != nullptr ? text : "(no message)");
        }
    }
    void Check(const char* what) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!message.empty()) throw RuntimeFailure(fmt::format("{}: {}", what, message));
    }
};

// A 64-bit mix (splitmix64's finaliser) for reproducible per-sample jitter.
std::uint64_t Mix(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

double Uniform(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

}  // namespace

RayEngine::RayEngine(const microgeom::Mesh& mesh, const PrinterProfile& printer,
                     const SliceOptions& options, int /*layers*/)
    : printer_(printer), n_(options.ray_samples) {
    const double pitch = printer.pixel_pitch_um, tau = printer.layer_um;
    const microgeom::Box3 box = microgeom::Bounds(mesh);
    i0_ = std::max(0, static_cast<int>(std::floor(box.min.x / pitch)));
    j0_ = std::max(0, static_cast<int>(std::floor(box.min.y / pitch)));
    const int i1 =
        std::min(printer.resolution_x, static_cast<int>(std::floor(box.max.x / pitch)) + 1);
    const int j1 =
        std::min(printer.resolution_y, static_cast<int>(std::floor(box.max.y / pitch)) + 1);
    w_ = std::max(0, i1 - i0_);
    h_ = std::max(0, j1 - j0_);
    const std::size_t per_pixel = static_cast<std::size_t>(n_) * n_;
    const std::size_t samples = static_cast<std::size_t>(w_) * h_ * per_pixel;
    if (samples > kMaxRaySamples) {
        throw InvalidArgument(fmt::format(
            "{}: the ray engine would trace {} samples ({}×{} pixels × {}²), more than {}: use "
            "fewer ray samples or the raster engine",
            mesh.source, samples, w_, h_, n_, kMaxRaySamples));
    }

    EmbreeErrors errors;
    RTCDevice device = rtcNewDevice("");
    if (device == nullptr) {
        throw RuntimeFailure(fmt::format("Embree: rtcNewDevice failed (error {})",
                                         static_cast<int>(rtcGetDeviceError(nullptr))));
    }
    rtcSetDeviceErrorFunction(device, EmbreeErrors::OnError, &errors);
    RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                3 * sizeof(float), mesh.positions.size()));
    auto* indices = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), mesh.triangles.size()));
    if (vertices == nullptr || indices == nullptr) {
        rtcReleaseGeometry(geometry);
        rtcReleaseDevice(device);
        errors.Check("Embree: allocating the geometry buffers");
        throw RuntimeFailure("Embree: allocating the geometry buffers failed");
    }
    // Grid units (pixels, layers), so that the crossings come out in layers.
    for (std::size_t k = 0; k < mesh.positions.size(); ++k) {
        vertices[3 * k + 0] = static_cast<float>(mesh.positions[k].x / pitch);
        vertices[3 * k + 1] = static_cast<float>(mesh.positions[k].y / pitch);
        vertices[3 * k + 2] = static_cast<float>(mesh.positions[k].z / tau);
    }
    std::memcpy(indices, mesh.triangles.data(), mesh.triangles.size() * 3 * sizeof(unsigned));
    rtcCommitGeometry(geometry);
    RTCScene scene = rtcNewScene(device);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    rtcAttachGeometry(scene, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(scene);
    try {
        errors.Check("Embree: building the slicer's scene");
    } catch (...) {
        rtcReleaseScene(scene);
        rtcReleaseDevice(device);
        throw;
    }

    // Trace row by row (spatially coherent, shared/DEPS.md pitfall 3); each
    // row's crossings are gathered apart, then concatenated in order.
    std::vector<std::vector<std::uint32_t>> row_counts(static_cast<std::size_t>(h_));
    std::vector<std::vector<float>> row_hits(static_cast<std::size_t>(h_));
    const float z_start = -1.0f;
    tbb::parallel_for(0, h_, [&](int j) {
        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        std::vector<std::uint32_t>& counts = row_counts[j];
        std::vector<float>& hits = row_hits[j];
        counts.reserve(static_cast<std::size_t>(w_) * per_pixel);
        for (int i = 0; i < w_; ++i) {
            for (int sy = 0; sy < n_; ++sy) {
                for (int sx = 0; sx < n_; ++sx) {
                    const std::uint64_t id =
                        ((static_cast<std::uint64_t>(j0_ + j) * 65536u + (i0_ + i)) * 64u + sy) *
                            64u +
                        sx;
                    const std::uint64_t r = Mix(id ^ Mix(options.seed));
                    const double x = i0_ + i + (sx + Uniform(r)) / n_;
                    const double y = j0_ + j + (sy + Uniform(Mix(r))) / n_;
                    std::uint32_t count = 0;
                    float t_near = 0.0f;
                    while (true) {
                        RTCRayHit rh;
                        rh.ray.org_x = static_cast<float>(x);
                        rh.ray.org_y = static_cast<float>(y);
                        rh.ray.org_z = z_start;
                        rh.ray.dir_x = 0.0f;
                        rh.ray.dir_y = 0.0f;
                        rh.ray.dir_z = 1.0f;
                        rh.ray.tnear = t_near;
                        rh.ray.tfar = std::numeric_limits<float>::infinity();
                        rh.ray.mask = 0xFFFFFFFFu;
                        rh.ray.time = 0.0f;
                        rh.ray.flags = 0;
                        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
                        rtcIntersect1(scene, &context, &rh);
                        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) break;
                        hits.push_back(z_start + rh.ray.tfar);
                        ++count;
                        // Past this crossing: a ray through a shared edge
                        // meets both triangles at the same t and counts once.
                        t_near =
                            std::nextafter(rh.ray.tfar, std::numeric_limits<float>::max()) + 1e-6f;
                    }
                    counts.push_back(count);
                }
            }
        }
    });
    rtcReleaseScene(scene);
    try {
        errors.Check("Embree: tracing the slicer's rays");
    } catch (...) {
        rtcReleaseDevice(device);
        throw;
    }
    rtcReleaseDevice(device);

    start_.assign(samples + 1, 0);
    std::size_t s = 0, total = 0;
    for (int j = 0; j < h_; ++j) {
        for (std::uint32_t c : row_counts[j]) {
            start_[s++] = static_cast<std::uint32_t>(total);
            total += c;
        }
    }
    if (total > std::numeric_limits<std::uint32_t>::max()) {
        throw InvalidArgument(
            fmt::format("{}: too many ray crossings ({}) for the ray engine", mesh.source, total));
    }
    start_[samples] = static_cast<std::uint32_t>(total);
    hits_.reserve(total);
    for (int j = 0; j < h_; ++j) hits_.insert(hits_.end(), row_hits[j].begin(), row_hits[j].end());
}

LayerRegion RayEngine::Layer(int layer) const {
    LayerRegion out;
    if (w_ == 0 || h_ == 0) return out;
    const std::size_t per_pixel = static_cast<std::size_t>(n_) * n_;
    out.width = w_;
    out.height = h_;
    out.x0 = printer_.mirror_x ? printer_.resolution_x - (i0_ + w_) : i0_;
    out.y0 = printer_.mirror_y ? j0_ : printer_.resolution_y - (j0_ + h_);
    out.gray.assign(static_cast<std::size_t>(w_) * h_, 0.0f);
    const double lo = layer, hi = layer + 1.0;
    tbb::parallel_for(0, h_, [&](int j) {
        for (int i = 0; i < w_; ++i) {
            double sum = 0.0;
            const std::size_t first = (static_cast<std::size_t>(j) * w_ + i) * per_pixel;
            for (std::size_t s = first; s < first + per_pixel; ++s) {
                const std::uint32_t a = start_[s], b = start_[s + 1];
                // Parity: stretches [hit 2k, hit 2k+1] are inside; an odd
                // count (a grazing ray) drops its last crossing.
                for (std::uint32_t k = a; k + 1 < b; k += 2) {
                    const double z0 = hits_[k], z1 = hits_[k + 1];
                    if (z0 >= hi) break;
                    sum += std::max(0.0, std::min(z1, hi) - std::max(z0, lo));
                }
            }
            const int col = printer_.mirror_x ? w_ - 1 - i : i;
            const int row = printer_.mirror_y ? j : h_ - 1 - j;
            out.gray[static_cast<std::size_t>(row) * w_ + col] =
                static_cast<float>(sum / static_cast<double>(per_pixel));
        }
    });
    return out;
}

}  // namespace microscatter::dlp::detail
