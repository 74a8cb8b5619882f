#include "embree_scene.h"

#include <fmt/format.h>

#include <cstring>

#include "microscatter/core/error.h"

namespace microscatter::bsdf::detail {

void EmbreeScene::OnError(void* user, RTCError code, const char* text) {
    auto* sink = static_cast<ErrorSink*>(user);
    std::lock_guard<std::mutex> lock(sink->mutex);
    if (sink->message.empty()) {
        sink->message = fmt::format("Embree error {}: {}", static_cast<int>(code),
                                    text != nullptr ? text : "(no message)");
    }
}

EmbreeScene::EmbreeScene(const microgeom::Mesh& mesh) {
    device_ = rtcNewDevice("");
    if (device_ == nullptr) {
        throw RuntimeFailure(fmt::format("Embree: rtcNewDevice failed (error {})",
                                         static_cast<int>(rtcGetDeviceError(nullptr))));
    }
    rtcSetDeviceErrorFunction(device_, OnError, &errors_);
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
    scene_ = rtcNewScene(device_);
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
    rtcAttachGeometry(scene_, geometry);
    rtcReleaseGeometry(geometry);
    rtcCommitScene(scene_);
    Check("building the scene");
}

EmbreeScene::~EmbreeScene() {
    if (scene_ != nullptr) rtcReleaseScene(scene_);
    if (device_ != nullptr) rtcReleaseDevice(device_);
}

void EmbreeScene::Check(const char* what) {
    std::lock_guard<std::mutex> lock(errors_.mutex);
    if (!errors_.message.empty()) {
        std::string message = fmt::format("{} ({})", errors_.message, what);
        errors_.message.clear();
        throw RuntimeFailure(message);
    }
}

}  // namespace microscatter::bsdf::detail
