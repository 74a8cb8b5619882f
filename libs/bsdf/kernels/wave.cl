/* OpenCL C 1.2 kernel of the wave-optics facet integral (modes WS and WM):
 * one work-item per row, direction and wavelength of a WaveRows batch
 * (../wave_internal.h) sums the Kirchhoff amplitude times the phase integral
 * over the row's facets, with the shared formulas of phase.h. Unlike the
 * host, which shares each corner's phase between the facets that meet there,
 * a work-item computes the three corner phases of every facet it visits.
 *
 * Double precision (cl_khr_fp64): phases reach 10^3-10^4 rad on patches of
 * tens of µm, and the series branches of phase.h need the closed form's
 * digits. The host replaces `#include "phase.h"` with that file's text. */
#include "phase.h"

/* Rounding as the host's code, which does not contract a * b + c. */
#pragma OPENCL FP_CONTRACT OFF

static inline double MsDot3(__global const double* v, double x, double y, double z) {
    return v[0] * x + v[1] * y + v[2] * z;
}

/* Σ a·term over the row's facets for the corner phases θ(v) = q·v (full
 * wave vector; window 1), q_z·v_z (mean field; window 2 on an open patch, 0
 * on a tile), or G·v_t + q_z·v_z (one reciprocal-lattice order; window 0). */
static inline void MsRowSum(__global const MsWaveFacet* facets,
                            __global const MsWaveAmplitude* table, __global const uint* list,
                            uint count, double px, double py, double pz, double wx, double wy,
                            double wz, int window, MsCx* sum_s, MsCx* sum_p) {
    MsCx s = MsCxMake(0.0, 0.0), p = MsCxMake(0.0, 0.0);
    for (uint idx = 0; idx < count; ++idx) {
        const uint fi = list[idx];
        __global const MsWaveFacet* f = facets + fi;
        const double t0 = MsDot3(f->a, px, py, pz);
        const double t1 = MsDot3(f->b, px, py, pz);
        const double t2 = MsDot3(f->c, px, py, pz);
        const MsCx term = MsFacetTerm(t0, t1, t2, MsCxPolar(t0), MsCxPolar(t1), MsCxPolar(t2),
                                      f->envelope, f->ge1, f->ge2, f->exp1, f->exp2, window);
        const double mo = MsDot3(f->m, wx, wy, wz);
        MsCx as, ap;
        MsAmplitudeAt(table[fi], mo, &as, &ap);
        s = MsCxAdd(s, MsCxMul(as, term));
        p = MsCxAdd(p, MsCxMul(ap, term));
    }
    *sum_s = s;
    *sum_p = p;
}

/* Item id = (row·n_sub² + k)·n_lambda + l of n_items; the global size is
 * n_items rounded up to the local size, so the ids past it return at once.
 * Writes out[2·id] (s) and out[2·id + 1] (p); zero outside the unit disk. */
__kernel void wave_rows(const MsWaveParams params, __global const MsWaveFacet* facets,
                        __global const MsWaveAmplitude* amplitudes, __global const double* kf,
                        __global const uint* list, __global const MsWaveRow* rows,
                        const uint n_items, __global MsCx* out) {
    const uint id = (uint)get_global_id(0);
    if (id >= n_items) return;
    const uint n_lambda = (uint)params.n_lambda;
    const uint n_sub = (uint)params.n_sub;
    const uint l = id % n_lambda;
    const uint k = (id / n_lambda) % (n_sub * n_sub);
    const uint r = id / n_lambda / (n_sub * n_sub);
    const MsWaveRow row = rows[r];
    const uint sx = k % n_sub, sy = k / n_sub;
    double w[3];
    MsCx sum_s = MsCxMake(0.0, 0.0), sum_p = MsCxMake(0.0, 0.0);
    if (MsSubDirection(row.x0, row.y0, row.dx, row.dy, row.zsign, (int)n_sub, (int)sx, (int)sy,
                       w)) {
        const double x = w[0], y = w[1], wz = w[2];
        const uint side = row.reflection ? 0u : 1u;
        const double c1 = kf[3 * l], c2 = kf[3 * l + 1 + side];
        const double qx = c1 * params.wi[0] + c2 * x;
        const double qy = c1 * params.wi[1] + c2 * y;
        const double qz = c1 * params.wi[2] + c2 * wz;
        __global const MsWaveAmplitude* table =
            amplitudes + (size_t)(l * 2 + side) * (size_t)params.n_facets;
        __global const uint* facet_list = list + row.begin;
        if (row.kind == MS_WAVE_MEAN) {
            MsRowSum(facets, table, facet_list, row.count, 0.0, 0.0, qz, x, y, wz,
                     params.lattice ? 0 : 2, &sum_s, &sum_p);
        } else if (!params.lattice) {
            MsRowSum(facets, table, facet_list, row.count, qx, qy, qz, x, y, wz, 1, &sum_s, &sum_p);
        } else {
            /* Poisson summation over the tile's reciprocal lattice (see wave.cpp). */
            const double sigma = params.sigma, reach = params.reach;
            const long i0 = (long)ceil((qx - reach) / params.gx0);
            const long i1 = (long)floor((qx + reach) / params.gx0);
            const long j0 = (long)ceil((qy - reach) / params.gy0);
            const long j1 = (long)floor((qy + reach) / params.gy0);
            for (long i = i0; i <= i1; ++i) {
                for (long j = j0; j <= j1; ++j) {
                    const double gx = (double)i * params.gx0, gy = (double)j * params.gy0;
                    const double kx = qx - gx, ky = qy - gy;
                    const double k2 = kx * kx + ky * ky;
                    if (k2 > reach * reach) continue;
                    const MsCx weight =
                        MsPoissonWeight(kx, ky, sigma, params.area, params.cx, params.cy);
                    MsCx ts, tp;
                    MsRowSum(facets, table, facet_list, row.count, gx, gy, qz, x, y, wz, 0, &ts,
                             &tp);
                    sum_s = MsCxAdd(sum_s, MsCxMul(weight, ts));
                    sum_p = MsCxAdd(sum_p, MsCxMul(weight, tp));
                }
            }
        }
    }
    out[2 * (size_t)id] = sum_s;
    out[2 * (size_t)id + 1] = sum_p;
}

/* The per-order evaluator's sums (phase.h's MsOrderItem): one work-item per
 * order and node sums over the facets its visibility row flags; writes
 * MS_ORDER_SUMS values at out[MS_ORDER_SUMS·id]. flags: rows × n_facets. */
__kernel void order_sums(__global const MsOrderItem* items, const uint n_items,
                         __global const MsWaveFacet* facets,
                         __global const MsWaveAmplitude* amplitudes, __global const uchar* flags,
                         const uint n_facets, __global MsCx* out) {
    const uint id = (uint)get_global_id(0);
    if (id >= n_items) return;
    const MsOrderItem it = items[id];
    __global const uchar* row = flags + (size_t)it.row * (size_t)n_facets;
    __global const MsWaveAmplitude* table = amplitudes + (size_t)it.table * (size_t)n_facets;
    MsCx acc[MS_ORDER_SUMS];
    for (int k = 0; k < MS_ORDER_SUMS; ++k) acc[k] = MsCxMake(0.0, 0.0);
    for (uint f = 0; f < n_facets; ++f) {
        const int flag = row[f];
        if (flag == 0) continue;
        __global const MsWaveFacet* fc = facets + f;
        const double t0 = MsOrderPhase(it.gx, it.gy, it.q, it.z_c, fc->a[0], fc->a[1], fc->a[2]);
        const double t1 = MsOrderPhase(it.gx, it.gy, it.q, it.z_c, fc->b[0], fc->b[1], fc->b[2]);
        const double t2 = MsOrderPhase(it.gx, it.gy, it.q, it.z_c, fc->c[0], fc->c[1], fc->c[2]);
        const MsCx j = MsFacetTerm(t0, t1, t2, MsCxPolar(t0), MsCxPolar(t1), MsCxPolar(t2), 1.0,
                                   0.0, 0.0, 1.0, 1.0, 0);
        MsOrderAccumulate(table[f], fc->m[0], fc->m[1], fc->m[2], j, flag, acc);
    }
    for (int k = 0; k < MS_ORDER_SUMS; ++k) out[(size_t)MS_ORDER_SUMS * id + k] = acc[k];
}
