/* OpenCL C 1.2 kernel of the OpenCL backend: one work-item traces one path of
 * a pass with the shared path code of path.h, its ray queries answered by the
 * flat BVH of bvh.h.
 *
 * The host (opencl_backend.cpp) replaces each line `#include "bvh.h"` and
 * `#include "path.h"` with that file's text (embedded at build time, or read
 * from $MICROSCATTER_KERNEL_DIR), so the program is bvh.h + path.h (its types;
 * the tracer needs MS_SCENE_PARAMS) + the scene queries below + path.h again
 * (now its tracer; the types are guarded) + the kernel. The same file builds
 * with a plain `-I kernels` too. */
#include "bvh.h"
#include "path.h"

/* Rounding as in the Embree backend's host code, which does not contract
 * a * b + c into a fused multiply-add (OpenCL C allows it by default). */
#pragma OPENCL FP_CONTRACT OFF

#define MS_SCENE_PARAMS                                                               \
    __global const MsBvhNode *bvh_nodes, __global const MsBvhTriangle *bvh_triangles, \
        __global const float *vertices
#define MS_SCENE_ARGS bvh_nodes, bvh_triangles, vertices

static inline int MsIntersect(MS_SCENE_PARAMS, MsVec3 org, MsVec3 dir, float tfar, float* t_hit,
                              ms_u32* prim, float* b1, float* b2) {
    return MsBvhIntersect(bvh_nodes, bvh_triangles, vertices, org.x, org.y, org.z, dir.x, dir.y,
                          dir.z, tfar, t_hit, prim, b1, b2);
}

#include "path.h"

/* Sample get_global_id(0) of the pass; the global size is `count` rounded up
 * to the fixed local size, so the ids past it return at once. Writes the
 * outcome, n_weights weights and the number of ray queries of the path. */
__kernel void trace_pass(const MsSliceParams params, MS_SCENE_PARAMS,
                         __global const float* face_normals, __global const float* fresnel,
                         const uint count, __global MsPathOutcome* outcomes,
                         __global float* weights, __global uint* rays) {
    uint sample = (uint)get_global_id(0);
    if (sample >= count) return;
    MsPathOutcome outcome;
    float path_weights[MS_MAX_WEIGHTS];
    ms_u32 path_rays = 0;
    MsTracePath(MS_SCENE_ARGS, face_normals, fresnel, &params, sample, &outcome, path_weights,
                &path_rays);
    outcomes[sample] = outcome;
    __global float* out = weights + (size_t)sample * (size_t)params.n_weights;
    for (int c = 0; c < params.n_weights; ++c) out[c] = path_weights[c];
    rays[sample] = path_rays;
}
