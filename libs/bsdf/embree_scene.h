// An Embree device and scene of a patch's triangles, shared by the path
// tracing backend (embree_backend.cpp) and the wave-optics visibility rays
// (wave.cpp). Embree errors are kept and thrown by Check() at the call that
// caused them.
#pragma once

#include <embree3/rtcore.h>

#include <mutex>
#include <string>

#include "microscatter/microgeom/mesh.h"

namespace microscatter::bsdf::detail {

class EmbreeScene {
  public:
    // Robust (no leaks between adjacent triangles of a closed surface), high
    // build quality. RuntimeFailure if Embree cannot build it.
    explicit EmbreeScene(const microgeom::Mesh& mesh);
    ~EmbreeScene();
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    RTCScene scene() const { return scene_; }
    // Throws RuntimeFailure with the first Embree error since the last call,
    // naming `what` was being done.
    void Check(const char* what);

  private:
    struct ErrorSink {
        std::mutex mutex;
        std::string message;
    };
    static void OnError(void* user, RTCError code, const char* text);

    ErrorSink errors_;
    RTCDevice device_ = nullptr;
    RTCScene scene_ = nullptr;
};

}  // namespace microscatter::bsdf::detail
