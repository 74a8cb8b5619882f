/* The flat bounding volume hierarchy the OpenCL backend traces: a binary BVH
 * that Embree's builder makes (rtcBuildBVH, binned SAH, small leaves; see
 * opencl_backend.cpp), stored depth first so that an inner node's left child
 * is the next node and only the right child's index is kept (pbrt-v4's
 * LinearBVHNode layout, with the child order fixed at build time).
 *
 * Plain C99 subset shared by the host (C++, which checks the struct sizes) and
 * the OpenCL C 1.2 kernel (trace.cl); the traversal is here, not in trace.cl,
 * so that the host tests run the same code against a brute-force search.
 *
 * The triangle test is Embree's watertight Pluecker test (the one Embree uses
 * in RTC_SCENE_FLAG_ROBUST mode, as the Embree backend does): the edge
 * functions of an edge shared by two triangles are exact negatives of each
 * other, so no ray passes between neighbouring triangles. A hit counts when
 * 0 < t < tfar; the ray's tnear is 0, as in the Embree backend. */
#ifndef MICROSCATTER_BSDF_BVH_H
#define MICROSCATTER_BSDF_BVH_H

#if defined(__OPENCL_VERSION__) || defined(__OPENCL_C_VERSION__)
#define MS_BVH_GLOBAL __global
#define MS_BVH_INLINE static inline
#define MS_BVH_FABS fabs
#else
#include <math.h>
#define MS_BVH_GLOBAL
#define MS_BVH_INLINE static inline
#define MS_BVH_FABS fabsf
#endif

/* Minimum and maximum without fmin's NaN rules, which cost a compare and a
 * blend each on x86 (measured: 20% of the traversal's time on PoCL); no NaN
 * reaches them (see MsBvhIntersect's reciprocal directions). */
MS_BVH_INLINE float MsBvhMin(float a, float b) { return a < b ? a : b; }
MS_BVH_INLINE float MsBvhMax(float a, float b) { return a > b ? a : b; }

/* `count` of an inner node. */
#define MS_BVH_INNER 0xFFFFFFFFu
/* Most triangles in a leaf (the builder's maxLeafSize). */
#define MS_BVH_MAX_LEAF 4
/* Deepest tree the builder makes (its maxDepth); the traversal stack holds
 * one far child per level. */
#define MS_BVH_MAX_DEPTH 64

/* One node, 32 bytes: its box, and either (inner) the index of the right
 * child, the left child being the next node, or (leaf) `count` triangles from
 * `index` in the triangle array. */
typedef struct {
    float lower[3];
    unsigned int index;
    float upper[3];
    unsigned int count; /* MS_BVH_INNER, or the number of triangles of a leaf */
} MsBvhNode;

/* A triangle in leaf order: its vertex indices and its index in the mesh. */
typedef struct {
    unsigned int v[3];
    unsigned int prim;
} MsBvhTriangle;

/* Ray-box entry distance (>= 0), or -1 on a miss: slab test (Kay & Kajiya
 * 1986) with the exit distance enlarged by 1 + 2 gamma_3 so that rounding
 * never drops a box the ray grazes (pbrt-v4 Bounds3::IntersectP). */
MS_BVH_INLINE float MsBvhBoxEntry(MS_BVH_GLOBAL const MsBvhNode* node, float ox, float oy, float oz,
                                  float ix, float iy, float iz, float tfar) {
    float tx0 = (node->lower[0] - ox) * ix, tx1 = (node->upper[0] - ox) * ix;
    float ty0 = (node->lower[1] - oy) * iy, ty1 = (node->upper[1] - oy) * iy;
    float tz0 = (node->lower[2] - oz) * iz, tz1 = (node->upper[2] - oz) * iz;
    float t_in = MsBvhMax(MsBvhMax(MsBvhMin(tx0, tx1), MsBvhMin(ty0, ty1)),
                          MsBvhMax(MsBvhMin(tz0, tz1), 0.0f));
    float t_out = MsBvhMin(MsBvhMin(MsBvhMax(tx0, tx1), MsBvhMax(ty0, ty1)),
                           MsBvhMin(MsBvhMax(tz0, tz1), tfar));
    return t_in <= t_out * 1.0000004f ? t_in : -1.0f;
}

/* Watertight ray-triangle test (Embree's PlueckerIntersector1: vertices
 * relative to the origin, edge functions from Pluecker coordinates, accepted
 * when all three have one sign within a relative epsilon). Returns the
 * distance, or a negative value on a miss, and the barycentric coordinates
 * of corners 1 and 2 (each edge function is proportional to the coordinate
 * of the corner opposite its edge). */
MS_BVH_INLINE float MsBvhTriangleHit(MS_BVH_GLOBAL const float* vertices,
                                     MS_BVH_GLOBAL const MsBvhTriangle* tri, float ox, float oy,
                                     float oz, float dx, float dy, float dz, float* b1, float* b2) {
    MS_BVH_GLOBAL const float* p0 = vertices + 3 * tri->v[0];
    MS_BVH_GLOBAL const float* p1 = vertices + 3 * tri->v[1];
    MS_BVH_GLOBAL const float* p2 = vertices + 3 * tri->v[2];
    float v0x = p0[0] - ox, v0y = p0[1] - oy, v0z = p0[2] - oz;
    float v1x = p1[0] - ox, v1y = p1[1] - oy, v1z = p1[2] - oz;
    float v2x = p2[0] - ox, v2y = p2[1] - oy, v2z = p2[2] - oz;
    float e0x = v2x - v0x, e0y = v2y - v0y, e0z = v2z - v0z; /* v0 -> v2 */
    float e1x = v0x - v1x, e1y = v0y - v1y, e1z = v0z - v1z; /* v1 -> v0 */
    float e2x = v1x - v2x, e2y = v1y - v2y, e2z = v1z - v2z; /* v2 -> v1 */
    /* u = dot(cross(e0, v2 + v0), d) and likewise for the other edges. */
    float sx = v2x + v0x, sy = v2y + v0y, sz = v2z + v0z;
    float u = (e0y * sz - e0z * sy) * dx + (e0z * sx - e0x * sz) * dy + (e0x * sy - e0y * sx) * dz;
    sx = v0x + v1x;
    sy = v0y + v1y;
    sz = v0z + v1z;
    float v = (e1y * sz - e1z * sy) * dx + (e1z * sx - e1x * sz) * dy + (e1x * sy - e1y * sx) * dz;
    sx = v1x + v2x;
    sy = v1y + v2y;
    sz = v1z + v2z;
    float w = (e2y * sz - e2z * sy) * dx + (e2z * sx - e2x * sz) * dy + (e2x * sy - e2y * sx) * dz;
    float eps = 1.1920929e-7f * MS_BVH_FABS(u + v + w);
    float lo = MsBvhMin(MsBvhMin(u, v), w);
    float hi = MsBvhMax(MsBvhMax(u, v), w);
    if (!(lo >= -eps || hi <= eps)) return -1.0f;
    /* Geometric normal cross(e0, e1) (Embree's stable_triangle_normal, up to
     * the choice between the two equal products). */
    float nx = e0y * e1z - e0z * e1y;
    float ny = e0z * e1x - e0x * e1z;
    float nz = e0x * e1y - e0y * e1x;
    float den = nx * dx + ny * dy + nz * dz;
    if (den == 0.0f) return -1.0f;
    float sum = u + v + w;
    *b1 = sum != 0.0f ? u / sum : 0.0f;
    *b2 = sum != 0.0f ? v / sum : 0.0f;
    return (v0x * nx + v0y * ny + v0z * nz) / den;
}

/* Nearest hit with 0 < t < tfar: stack-based traversal, near child first
 * (by entry distance); a far child waits on the stack with its entry distance
 * and is dropped if a nearer hit has been found meanwhile. Returns 1 with
 * *t_hit, *prim (the mesh's triangle index) and the hit's barycentric
 * coordinates *b1, *b2 of corners 1 and 2, or 0. */
MS_BVH_INLINE int MsBvhIntersect(MS_BVH_GLOBAL const MsBvhNode* nodes,
                                 MS_BVH_GLOBAL const MsBvhTriangle* tris,
                                 MS_BVH_GLOBAL const float* vertices, float ox, float oy, float oz,
                                 float dx, float dy, float dz, float tfar, float* t_hit,
                                 unsigned int* prim, float* b1, float* b2) {
    /* Reciprocal directions; a zero component becomes a huge finite one, so
     * that the slab test never computes 0 * inf. */
    float ix = 1.0f / (MS_BVH_FABS(dx) > 1e-30f ? dx : (dx < 0.0f ? -1e-30f : 1e-30f));
    float iy = 1.0f / (MS_BVH_FABS(dy) > 1e-30f ? dy : (dy < 0.0f ? -1e-30f : 1e-30f));
    float iz = 1.0f / (MS_BVH_FABS(dz) > 1e-30f ? dz : (dz < 0.0f ? -1e-30f : 1e-30f));
    unsigned int stack_node[MS_BVH_MAX_DEPTH];
    float stack_entry[MS_BVH_MAX_DEPTH];
    int top = 0;
    float best = tfar;
    int found = 0;
    unsigned int node = 0;
    if (MsBvhBoxEntry(&nodes[0], ox, oy, oz, ix, iy, iz, best) < 0.0f) return 0;
    for (;;) {
        MS_BVH_GLOBAL const MsBvhNode* n = &nodes[node];
        if (n->count == MS_BVH_INNER) {
            unsigned int left = node + 1;
            unsigned int right = n->index;
            float t_left = MsBvhBoxEntry(&nodes[left], ox, oy, oz, ix, iy, iz, best);
            float t_right = MsBvhBoxEntry(&nodes[right], ox, oy, oz, ix, iy, iz, best);
            if (t_left >= 0.0f && t_right >= 0.0f) {
                int right_first = t_right < t_left;
                stack_node[top] = right_first ? left : right;
                stack_entry[top] = right_first ? t_left : t_right;
                ++top;
                node = right_first ? right : left;
                continue;
            }
            if (t_left >= 0.0f || t_right >= 0.0f) {
                node = t_left >= 0.0f ? left : right;
                continue;
            }
        } else {
            for (unsigned int k = 0; k < n->count; ++k) {
                MS_BVH_GLOBAL const MsBvhTriangle* tri = &tris[n->index + k];
                float c1, c2;
                float t = MsBvhTriangleHit(vertices, tri, ox, oy, oz, dx, dy, dz, &c1, &c2);
                if (t > 0.0f && t < best) {
                    best = t;
                    *prim = tri->prim;
                    *b1 = c1;
                    *b2 = c2;
                    found = 1;
                }
            }
        }
        /* The nearest waiting far child that a hit found since has not ruled out. */
        while (top > 0 && stack_entry[top - 1] > best) --top;
        if (top == 0) break;
        node = stack_node[--top];
    }
    if (found) *t_hit = best;
    return found;
}

#if defined(__cplusplus)
/* The host side: the builder (opencl_backend.cpp), used by the backend and by
 * the tests that check the traversal against a brute-force search. */
#include <vector>

namespace microscatter::microgeom {
struct Mesh;
}

namespace microscatter::bsdf::detail {

static_assert(sizeof(MsBvhNode) == 32, "MsBvhNode must match the OpenCL layout");
static_assert(sizeof(MsBvhTriangle) == 16, "MsBvhTriangle must match the OpenCL layout");

struct FlatBvh {
    std::vector<MsBvhNode> nodes;         /* depth first, the root first */
    std::vector<MsBvhTriangle> triangles; /* in leaf order */
    int depth = 0;                        /* levels below the root */
};

/* Embree's binned SAH builder (rtcBuildBVH, binary, at most MS_BVH_MAX_LEAF
 * triangles a leaf), flattened. An empty mesh gives one empty leaf.
 * RuntimeFailure if Embree fails. */
FlatBvh BuildFlatBvh(const microgeom::Mesh& mesh);

}  // namespace microscatter::bsdf::detail
#endif /* __cplusplus */

#endif /* MICROSCATTER_BSDF_BVH_H */
