/* Geometric-optics path tracing through a microgeometry patch: the part of the
 * BSDF generator that the Embree (host) and OpenCL backends share verbatim, so
 * that both trace exactly the same paths from the same random numbers and
 * differ only in how a ray finds its first hit.
 *
 * Thesis C5 §3.2 and §5 (Eqs 10-12, 21-22): a path starts on the orthographic
 * projection A' of the patch (here its lateral box, the footprint), travels
 * along -wi, and at each hit on a smooth microfacet reflects or refracts:
 *   dielectric  Russian roulette with the Fresnel reflectance F_r (C5 §3.2),
 *               so every path carries weight 1;
 *   conductor   reflects, weight *= F_r(cos) per wavelength (tabulated);
 *   mirror      reflects, weight *= R.
 * A path ends when it leaves the slab upward (upper hemisphere) or downward
 * (lower hemisphere), leaves through a side (open boundary), passes the
 * depth or wrap limit, or (mode GS) meets the surface a second time.
 *
 * Plain C99 subset, compiled as OpenCL C 1.2 and as C++ on the host. Before
 * including it, define
 *   MS_SCENE_PARAMS  the parameter declarations of the scene (ray queries),
 *   MS_SCENE_ARGS    the same names as arguments,
 * and a function
 *   int MsIntersect(MS_SCENE_PARAMS, MsVec3 org, MsVec3 dir, float tfar,
 *                   float* t_hit, ms_u32* prim, float* b1, float* b2);
 * returning 1 and the nearest hit with 0 < t < tfar and its barycentric
 * coordinates (hit = (1-b1-b2) p0 + b1 p1 + b2 p2), or 0.
 */
#ifndef MICROSCATTER_BSDF_PATH_H
#define MICROSCATTER_BSDF_PATH_H

#if defined(__OPENCL_VERSION__) || defined(__OPENCL_C_VERSION__)
#define MS_GLOBAL __global
#define MS_INLINE inline
#define MS_SQRT sqrt
#define MS_FLOOR floor
#define MS_FABS fabs
typedef ulong ms_u64;
typedef uint ms_u32;
typedef int ms_i32;
#else
#include <math.h>
#include <stdint.h>
#define MS_GLOBAL
#define MS_INLINE static inline
#define MS_SQRT sqrtf
#define MS_FLOOR floorf
#define MS_FABS fabsf
typedef uint64_t ms_u64;
typedef uint32_t ms_u32;
typedef int32_t ms_i32;
#endif

/* Material kinds. */
#define MS_MATERIAL_DIELECTRIC 0
#define MS_MATERIAL_CONDUCTOR 1
#define MS_MATERIAL_MIRROR 2

/* Outcomes other than a bin index (bin >= 0). */
#define MS_LOST_SIDE (-1)    /* left through a side of an open patch */
#define MS_LOST_DEPTH (-2)   /* more interactions or wraps than allowed */
#define MS_MISSED (-3)       /* crossed the slab without meeting the surface */
#define MS_HIGHER_ORDER (-4) /* mode GS: met the surface a second time */

/* At most this many weight channels per path (wavelengths of a conductor). */
#define MS_MAX_WEIGHTS 64

/* Samples of a pass are strata of a grid x grid jittered grid over the
 * footprint, visited in 8x8 tiles so that consecutive samples are close on
 * the patch (rays in spatially coherent order, ../../shared/DEPS.md pitfall 3). */
#define MS_TILE 8

typedef struct {
    float x, y, z;
} MsVec3;

/* One slice (incident direction, wavelength group) of one pass. Shared with
 * the host as a kernel argument: only 4- and 8-byte members, sizes checked by
 * a static_assert on the host. */
typedef struct {
    ms_u64 key;       /* random stream of the slice (seed, slice) */
    float box_min[4]; /* lateral tile / slab box, µm (w unused) */
    float box_max[4];
    float wi[4];        /* unit direction toward the source (w unused) */
    float footprint[4]; /* x0, y0, x1, y1: where paths start (the tile), µm */
    float eta_outside;  /* dielectric: real index on the side normals point to */
    float eta_inside;   /* real index on the other side */
    float mirror_reflectance;
    float eps;        /* offset from a hit along its normal, µm */
    ms_i32 smooth;    /* normals hold 12 floats a triangle (face, 3 corners), else 3 */
    ms_i32 material;  /* MS_MATERIAL_* */
    ms_i32 periodic;  /* 1: wrap at the lateral box; 0: lost there */
    ms_i32 max_depth; /* interactions */
    ms_i32 max_wraps;
    ms_i32 single_bounce; /* mode GS: end at the second interaction */
    ms_i32 res_w;         /* outgoing bins per hemisphere, W x H */
    ms_i32 res_h;
    ms_i32 grid; /* strata per side of a pass (a multiple of MS_TILE) */
    ms_u32 pass;
    ms_i32 n_weights;    /* weight channels: 0 (weight 1), 1 (mirror), or one per wavelength */
    ms_i32 fresnel_size; /* conductor: entries per channel of the F_r(cos) table */
} MsSliceParams;

typedef struct {
    ms_i32 bin;   /* >= 0: 2 x W x H outgoing bin (upper hemisphere first); < 0: MS_* */
    ms_i32 depth; /* interactions along the path */
} MsPathOutcome;

MS_INLINE MsVec3 MsV3(float x, float y, float z) {
    MsVec3 v;
    v.x = x;
    v.y = y;
    v.z = z;
    return v;
}
MS_INLINE MsVec3 MsAdd(MsVec3 a, MsVec3 b) { return MsV3(a.x + b.x, a.y + b.y, a.z + b.z); }
MS_INLINE MsVec3 MsScale(MsVec3 a, float s) { return MsV3(a.x * s, a.y * s, a.z * s); }
MS_INLINE MsVec3 MsMadd(MsVec3 a, MsVec3 b, float s) {
    return MsV3(a.x + b.x * s, a.y + b.y * s, a.z + b.z * s);
}
MS_INLINE float MsDot(MsVec3 a, MsVec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
MS_INLINE MsVec3 MsNormalize(MsVec3 a) { return MsScale(a, 1.0f / MS_SQRT(MsDot(a, a))); }
MS_INLINE float MsComponent(MsVec3 a, int axis) {
    return axis == 0 ? a.x : (axis == 1 ? a.y : a.z);
}

/* SplitMix64 finaliser (Steele, Lea & Flood 2014): a counter-based generator,
 * so a sample's numbers depend on (key, counter) only, not on which thread or
 * work-item draws them. */
MS_INLINE ms_u64 MsMix64(ms_u64 z) {
    z += (ms_u64)0x9E3779B97F4A7C15UL;
    z = (z ^ (z >> 30)) * (ms_u64)0xBF58476D1CE4E5B9UL;
    z = (z ^ (z >> 27)) * (ms_u64)0x94D049BB133111EBUL;
    return z ^ (z >> 31);
}
/* Uniform in [0, 1): 24 random bits, exact in float. */
MS_INLINE float MsUniform(ms_u64 key, ms_u32 counter) {
    ms_u64 z = MsMix64(key ^ ((ms_u64)counter * (ms_u64)0xD1B54A32D192ED03UL));
    return (float)(ms_u32)(z >> 40) * (1.0f / 16777216.0f);
}
MS_INLINE ms_u64 MsSampleKey(ms_u64 slice_key, ms_u32 pass, ms_u32 sample) {
    return MsMix64(slice_key + MsMix64(((ms_u64)pass << 32) | (ms_u64)sample));
}

/* Unpolarised Fresnel reflectance of a smooth dielectric interface, eta =
 * n_transmitted / n_incident (Hecht §4.6.2); 1 under total internal reflection. */
MS_INLINE float MsFresnelDielectric(float cos_i, float eta) {
    float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);
    if (sin2_t >= 1.0f) return 1.0f;
    float cos_t = MS_SQRT(1.0f - sin2_t);
    float rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    float rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    return 0.5f * (rs * rs + rp * rp);
}

/* F_r(cos) of channel c, linear between the table's entries at cos = k/(size-1). */
MS_INLINE float MsFresnelTable(MS_GLOBAL const float* table, int size, int channel, float cos_i) {
    float x = cos_i * (float)(size - 1);
    int k = (int)x;
    if (k < 0) k = 0;
    if (k > size - 2) k = size - 2;
    float f = x - (float)k;
    MS_GLOBAL const float* row = table + channel * size;
    return row[k] + (row[k + 1] - row[k]) * f;
}

/* Outgoing bin of a unit direction: C5 Eq 11, the orthographic projection of
 * each hemisphere on a W x H image over direction cosines [-1, 1]^2; column
 * from x, row 0 at y = +1; the lower hemisphere follows the upper one. */
MS_INLINE ms_i32 MsOutgoingBin(MsVec3 d, int w, int h) {
    int ix = (int)MS_FLOOR((d.x + 1.0f) * 0.5f * (float)w);
    int iy = (int)MS_FLOOR((1.0f - d.y) * 0.5f * (float)h);
    if (ix < 0) ix = 0;
    if (ix > w - 1) ix = w - 1;
    if (iy < 0) iy = 0;
    if (iy > h - 1) iy = h - 1;
    return (d.z < 0.0f ? w * h : 0) + iy * w + ix;
}

/* Distance along dir to the face where the ray leaves the box; *face is
 * 2*axis + (1 if it leaves through the maximum side). */
MS_INLINE float MsBoxExit(const MsSliceParams* p, MsVec3 org, MsVec3 dir, int* face) {
    float best = 3.0e38f;
    *face = 4;
    for (int axis = 0; axis < 3; ++axis) {
        float d = MsComponent(dir, axis);
        if (d == 0.0f) continue;
        float o = MsComponent(org, axis);
        float bound = d > 0.0f ? p->box_max[axis] : p->box_min[axis];
        float t = (bound - o) / d;
        if (t < best) {
            best = t;
            *face = 2 * axis + (d > 0.0f ? 1 : 0);
        }
    }
    return best;
}

/* The start of sample `sample` of the slice's pass: a jittered stratum of the
 * footprint on the slab face toward the light (the top for light from above),
 * so the beam that falls on the footprint enters there; on an open patch,
 * what then leaves through a side without meeting the surface missed it.
 * Uses counters 0 and 1. */
MS_INLINE void MsStartRay(const MsSliceParams* p, ms_u64 key, ms_u32 sample, MsVec3* org,
                          MsVec3* dir) {
    ms_u32 g = (ms_u32)p->grid;
    ms_u32 tiles = g / MS_TILE;
    ms_u32 tile = sample / (MS_TILE * MS_TILE);
    ms_u32 in_tile = sample % (MS_TILE * MS_TILE); /* not `local`: an OpenCL C keyword */
    ms_u32 ix = (tile % tiles) * MS_TILE + in_tile % MS_TILE;
    ms_u32 iy = (tile / tiles) * MS_TILE + in_tile / MS_TILE;
    float fx = ((float)ix + MsUniform(key, 0)) / (float)g;
    float fy = ((float)iy + MsUniform(key, 1)) / (float)g;
    *org = MsV3(p->footprint[0] + fx * (p->footprint[2] - p->footprint[0]),
                p->footprint[1] + fy * (p->footprint[3] - p->footprint[1]),
                p->wi[2] > 0.0f ? p->box_max[2] : p->box_min[2]);
    *dir = MsV3(-p->wi[0], -p->wi[1], -p->wi[2]);
}

#endif /* MICROSCATTER_BSDF_PATH_H */

/* The tracer, once the includer has defined its scene queries. */
#if defined(MS_SCENE_PARAMS) && !defined(MICROSCATTER_BSDF_PATH_TRACER)
#define MICROSCATTER_BSDF_PATH_TRACER

/* Traces one path. face_normals: see MsSliceParams.smooth. weights[0 .. n_weights) receive its
 * weight per channel; *rays counts the ray queries it made. */
MS_INLINE void MsTracePath(MS_SCENE_PARAMS, MS_GLOBAL const float* face_normals,
                           MS_GLOBAL const float* fresnel, const MsSliceParams* p, ms_u32 sample,
                           MsPathOutcome* out, float* weights, ms_u32* rays) {
    ms_u64 key = MsSampleKey(p->key, p->pass, sample);
    ms_u32 counter = 2;
    int depth = 0;
    int wraps = 0;
    MsVec3 org, dir;
    for (int c = 0; c < p->n_weights; ++c) weights[c] = 1.0f;
    out->depth = 0;
    MsStartRay(p, key, sample, &org, &dir);
    for (;;) {
        int face;
        float t_exit = MsBoxExit(p, org, dir, &face);
        float t_hit, b1 = 0.0f, b2 = 0.0f;
        ms_u32 prim;
        *rays += 1;
        if (t_exit <= 0.0f ||
            !MsIntersect(MS_SCENE_ARGS, org, dir, t_exit, &t_hit, &prim, &b1, &b2)) {
            int axis = face / 2;
            if (axis == 2) {
                out->depth = depth;
                if (depth == 0) {
                    out->bin = MS_MISSED;
                    return;
                }
                /* On an open patch the box's sides are the footprint's (up to
                 * a margin), so a path going around the patch's edge leaves
                 * through a side first: lost below. */
                out->bin = MsOutgoingBin(dir, p->res_w, p->res_h);
                return;
            }
            if (!p->periodic) {
                out->bin = depth == 0 ? MS_MISSED : MS_LOST_SIDE;
                out->depth = depth;
                return;
            }
            if (++wraps > p->max_wraps) {
                out->bin = MS_LOST_DEPTH;
                out->depth = depth;
                return;
            }
            org = MsMadd(org, dir, t_exit);
            if (axis == 0)
                org.x = (face & 1) ? p->box_min[0] : p->box_max[0];
            else
                org.y = (face & 1) ? p->box_min[1] : p->box_max[1];
            continue;
        }
        ++depth;
        out->depth = depth;
        if (depth > p->max_depth) {
            out->bin = MS_LOST_DEPTH;
            return;
        }
        if (p->single_bounce && depth == 2) {
            out->bin = MS_HIGHER_ORDER;
            return;
        }
        int stride = p->smooth ? 12 : 3;
        MS_GLOBAL const float* tn = face_normals + (ms_u64)stride * (ms_u64)prim;
        MsVec3 n = MsV3(tn[0], tn[1], tn[2]);
        float cos_dn = MsDot(dir, n);
        int entering = cos_dn < 0.0f; /* arriving from the side the normal points to */
        MsVec3 geometric = entering ? n : MsScale(n, -1.0f); /* normal on the arrival side */
        /* Shading normal: interpolated corner normals (a tessellated curved
         * surface scatters as the smooth one), unless the path arrives from
         * behind it; the interaction is redone with the geometric normal if
         * the shading normal would send the path through the surface. */
        MsVec3 facing = geometric;
        if (p->smooth) {
            float b0 = 1.0f - b1 - b2;
            MsVec3 s = MsNormalize(MsV3(b0 * tn[3] + b1 * tn[6] + b2 * tn[9],
                                        b0 * tn[4] + b1 * tn[7] + b2 * tn[10],
                                        b0 * tn[5] + b1 * tn[8] + b2 * tn[11]));
            if (!entering) s = MsScale(s, -1.0f);
            if (MsDot(dir, s) < 0.0f) facing = s;
        }
        MsVec3 hit = MsMadd(org, dir, t_hit);
        float u_roulette = p->material == MS_MATERIAL_DIELECTRIC ? MsUniform(key, counter++) : 0.0f;
        float eta = 1.0f;
        if (p->material == MS_MATERIAL_DIELECTRIC)
            eta = entering ? p->eta_inside / p->eta_outside : p->eta_outside / p->eta_inside;
        MsVec3 next;
        int reflect = 1;
        float cos_i = 0.0f;
        for (int attempt = 0; attempt < 2; ++attempt) {
            cos_i = -MsDot(dir, facing);
            if (cos_i > 1.0f) cos_i = 1.0f;
            reflect = 1;
            if (p->material == MS_MATERIAL_DIELECTRIC)
                reflect = u_roulette < MsFresnelDielectric(cos_i, eta);
            if (reflect) {
                next = MsNormalize(MsMadd(dir, facing, 2.0f * cos_i));
            } else {
                /* Snell in vector form: t = d/eta + (cos_i/eta - cos_t) n_facing. */
                float inv = 1.0f / eta;
                float cos_t = MS_SQRT(1.0f - inv * inv * (1.0f - cos_i * cos_i));
                next = MsNormalize(MsMadd(MsScale(dir, inv), facing, inv * cos_i - cos_t));
            }
            float side = MsDot(next, geometric);
            if ((reflect && side > 0.0f) || (!reflect && side < 0.0f)) break;
            facing = geometric;
        }
        if (p->material == MS_MATERIAL_CONDUCTOR) {
            for (int c = 0; c < p->n_weights; ++c)
                weights[c] *= MsFresnelTable(fresnel, p->fresnel_size, c, cos_i);
        } else if (p->material == MS_MATERIAL_MIRROR) {
            for (int c = 0; c < p->n_weights; ++c) weights[c] *= p->mirror_reflectance;
        }
        dir = next;
        org = MsMadd(hit, geometric, reflect ? p->eps : -p->eps);
    }
}

#endif /* MICROSCATTER_BSDF_PATH_TRACER */
