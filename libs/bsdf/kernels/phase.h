/* The facet integral of the wave-optics first bounce (modes WS and WM, see
 * ../../../include/microscatter/bsdf/wave.h): the closed-form integral of a
 * plane-wave phase over a triangle, with the Gaussian coherence window
 * linearised across it, and the Kirchhoff amplitude of a facet as a linear
 * function of m·ωo. Shared verbatim by the host (wave.cpp, which shares each
 * vertex's phase between the facets that meet there) and the OpenCL kernel
 * (wave.cl, one work-item per bin direction and wavelength), so that both
 * evaluate exactly the same formulas.
 *
 * Plain C99 subset in double precision, compiled as OpenCL C 1.2 (with
 * cl_khr_fp64) and as C++ on the host. */
#ifndef MICROSCATTER_BSDF_PHASE_H
#define MICROSCATTER_BSDF_PHASE_H

#if defined(__OPENCL_VERSION__) || defined(__OPENCL_C_VERSION__)
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#define MS_PHASE_INLINE static inline
#define MS_PHASE_GLOBAL __global
typedef uint ms_phase_u32;
typedef int ms_phase_i32;
#else
#include <math.h>
#include <stdint.h>
typedef uint32_t ms_phase_u32;
typedef int32_t ms_phase_i32;
#define MS_PHASE_INLINE static inline
#define MS_PHASE_GLOBAL
#endif

/* A complex number. */
typedef struct {
    double re, im;
} MsCx;

MS_PHASE_INLINE MsCx MsCxMake(double re, double im) {
    MsCx c;
    c.re = re;
    c.im = im;
    return c;
}
MS_PHASE_INLINE MsCx MsCxAdd(MsCx a, MsCx b) { return MsCxMake(a.re + b.re, a.im + b.im); }
MS_PHASE_INLINE MsCx MsCxSub(MsCx a, MsCx b) { return MsCxMake(a.re - b.re, a.im - b.im); }
MS_PHASE_INLINE MsCx MsCxMul(MsCx a, MsCx b) {
    return MsCxMake(a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re);
}
MS_PHASE_INLINE MsCx MsCxScale(MsCx a, double s) { return MsCxMake(a.re * s, a.im * s); }
MS_PHASE_INLINE MsCx MsCxConj(MsCx a) { return MsCxMake(a.re, -a.im); }
MS_PHASE_INLINE MsCx MsCxTimesI(MsCx a) { return MsCxMake(-a.im, a.re); }
MS_PHASE_INLINE double MsCxNorm(MsCx a) { return a.re * a.re + a.im * a.im; }
/* a/b without inf/NaN handling (b is never zero or infinite here). */
MS_PHASE_INLINE MsCx MsCxDiv(MsCx a, MsCx b) {
    const double d = 1.0 / (b.re * b.re + b.im * b.im);
    return MsCxMake((a.re * b.re + a.im * b.im) * d, (a.im * b.re - a.re * b.im) * d);
}
/* e^{iθ}. */
MS_PHASE_INLINE MsCx MsCxPolar(double theta) {
#if defined(__OPENCL_VERSION__) || defined(__OPENCL_C_VERSION__)
    double c;
    const double s = sincos(theta, &c);
    return MsCxMake(c, s);
#else
    return MsCxMake(cos(theta), sin(theta));
#endif
}

/* E(γ) = ∫_0^1 e^{iγu} du = (e^{iγ} − 1)/(iγ) for complex γ given e^{iγ},
 * series below |γ| = 1e-3 (there the closed form loses digits; the terms
 * kept reach 1e-13). */
MS_PHASE_INLINE MsCx MsPhaseSegment(MsCx g, MsCx eg) {
    if (MsCxNorm(g) < 1e-6) {
        const MsCx ig = MsCxTimesI(g);
        const MsCx ig2 = MsCxMul(ig, ig);
        return MsCxAdd(MsCxAdd(MsCxMake(1.0 + 0.5 * ig.re, 0.5 * ig.im), MsCxScale(ig2, 1.0 / 6.0)),
                       MsCxScale(MsCxMul(ig2, ig), 1.0 / 24.0));
    }
    return MsCxDiv(MsCxSub(eg, MsCxMake(1.0, 0.0)), MsCxTimesI(g));
}

/* J(α, β) = ∫ e^{i(αu + βv)} over the unit simplex (u, v ≥ 0, u + v ≤ 1)
 * for complex α, β all below 1e-3: Σ i^n h_n(α, β)/(n + 2)!, h_n the
 * complete homogeneous polynomial (∫ u^a v^b over the simplex =
 * a! b!/(a + b + 2)!). */
MS_PHASE_INLINE MsCx MsTriangleSeries(MsCx a, MsCx b) {
    const MsCx h1 = MsCxAdd(a, b);
    const MsCx h2 = MsCxAdd(MsCxAdd(MsCxMul(a, a), MsCxMul(a, b)), MsCxMul(b, b));
    const MsCx h3 = MsCxMul(h1, MsCxAdd(MsCxMul(a, a), MsCxMul(b, b)));
    /* 1/2 + i h1/6 − h2/24 − i h3/120 */
    MsCx r = MsCxMake(0.5, 0.0);
    r = MsCxAdd(r, MsCxScale(MsCxTimesI(h1), 1.0 / 6.0));
    r = MsCxSub(r, MsCxScale(h2, 1.0 / 24.0));
    r = MsCxSub(r, MsCxScale(MsCxTimesI(h3), 1.0 / 120.0));
    return r;
}

/* J(α + i·g1, β + i·g2) given the envelopes e1 = e^{−g1}, e2 = e^{−g2} and
 * the unit phasors ua = e^{iα}, ub = e^{iβ}: no sincos and no complex exp.
 * Symmetric in its two arguments: ordered so |b| ≥ |a|; then |b| ≥ |a − b|/2
 * and J = (e^{ib} E(a − b) − E(a)) / (ib) divides by the largest of the three. */
MS_PHASE_INLINE MsCx MsFacetPhaseIntegral(double alpha, double beta, double g1, double g2,
                                          double e1, double e2, MsCx ua, MsCx ub) {
    MsCx a = MsCxMake(alpha, g1), b = MsCxMake(beta, g2);
    if (MsCxNorm(a) > MsCxNorm(b)) {
        MsCx t = a;
        a = b;
        b = t;
        double te = e1;
        e1 = e2;
        e2 = te;
        t = ua;
        ua = ub;
        ub = t;
    }
    if (MsCxNorm(b) < 1e-6) return MsTriangleSeries(a, b);
    const MsCx ea = MsCxScale(ua, e1), eb = MsCxScale(ub, e2);
    /* e^{i(a − b)} = e^{ia}·e^{−ib}: unit parts multiply, envelopes divide. */
    const MsCx eab = MsCxScale(MsCxMul(ua, MsCxConj(ub)), e1 / e2);
    return MsCxDiv(MsCxSub(MsCxMul(eb, MsPhaseSegment(MsCxSub(a, b), eab)), MsPhaseSegment(a, ea)),
                   MsCxTimesI(b));
}

/* One facet's term a-less: ∫ w·e^{iθ} dA / (2·area) for corner phases
 * t0, t1, t2 (and their phasors p = e^{it}), under no window (window 0), the
 * window w linearised across the facet (1) or w² (2): envelope·e^{−(ge1·u +
 * ge2·v)} in barycentric coordinates, exp1 = e^{−ge1}, exp2 = e^{−ge2}. */
MS_PHASE_INLINE MsCx MsFacetTerm(double t0, double t1, double t2, MsCx p0, MsCx p1, MsCx p2,
                                 double envelope, double ge1, double ge2, double exp1, double exp2,
                                 int window) {
    const MsCx ua = MsCxMul(p1, MsCxConj(p0));
    const MsCx ub = MsCxMul(p2, MsCxConj(p0));
    const double alpha = t1 - t0, beta = t2 - t0;
    MsCx j;
    double scale = 1.0;
    if (window == 0) {
        j = MsFacetPhaseIntegral(alpha, beta, 0.0, 0.0, 1.0, 1.0, ua, ub);
    } else if (window == 1) {
        j = MsFacetPhaseIntegral(alpha, beta, ge1, ge2, exp1, exp2, ua, ub);
        scale = envelope;
    } else {
        j = MsFacetPhaseIntegral(alpha, beta, 2.0 * ge1, 2.0 * ge2, exp1 * exp1, exp2 * exp2, ua,
                                 ub);
        scale = envelope * envelope;
    }
    return MsCxScale(MsCxMul(p0, j), scale);
}

/* One facet as the facet integral sees it: its corners (µm), face normal
 * toward the light, and the coherence window linearised across it (see
 * wave.cpp's Copy: w ≈ envelope·e^{−(ge1·u + ge2·v)} in the facet's
 * barycentric coordinates; envelope 1, ge 0 without a window). Only 8-byte
 * members: the host checks the size against the OpenCL layout. */
typedef struct {
    double a[3], b[3], c[3], m[3];
    double envelope, ge1, ge2, exp1, exp2;
    double pad;
} MsWaveFacet;

/* The Kirchhoff amplitude of a facet for one wavelength and side, times twice
 * its area, per polarisation (s, p): a(mo) = A + B·mo with mo = m·ωo
 * (reflection: A = (1 − r)·cos_i/2, B = −(1 + r)/2; transmission: real,
 * √T·√(cos_i/cos_t)·(cos_t − mo)/2). */
typedef struct {
    MsCx a_s, b_s, a_p, b_p;
} MsWaveAmplitude;

/* One row of the facet integral: the facets list[begin, begin + count) seen
 * (or masked, see wave.cpp) toward the bin of lower-left corner (x0, y0) and
 * size (dx, dy) in direction cosines, hemisphere zsign, evaluated at n_sub²
 * directions inside it. */
typedef struct {
    double x0, y0, dx, dy, zsign;
    ms_phase_u32 begin, count;
    ms_phase_i32 kind;       /* MS_WAVE_FULL or MS_WAVE_MEAN */
    ms_phase_i32 reflection; /* 1: the observer is on the light's side */
} MsWaveRow;

/* What every row of a slice shares. Wave vector Q = c1·ωi + c2·ωo with, per
 * wavelength l, c1 = k[3l], c2 = k[3l + 1] (reflection) or k[3l + 2]
 * (transmission). lattice: the plane integral of a periodic tile under the
 * window is the Poisson sum over its reciprocal lattice (gx0, gy0), orders
 * within `reach` of q_t, weighted 2πσ²/area·e^{iκ·c}·e^{−σ²|κ|²/2}. */
typedef struct {
    double wi[3];
    double sigma, reach, gx0, gy0, area, cx, cy;
    ms_phase_i32 n_sub, n_lambda, n_facets, lattice;
} MsWaveParams;

/* Direction (sx, sy) of the n_sub × n_sub lattice inside a bin of lower-left
 * corner (x0, y0) and size (dx, dy) in direction cosines, in hemisphere
 * zsign: w = its unit vector. 0 (w untouched) outside the unit disk. */
MS_PHASE_INLINE int MsSubDirection(double x0, double y0, double dx, double dy, double zsign,
                                   int n_sub, int sx, int sy, double* w) {
    const double x = x0 + (sx + 0.5) * dx / n_sub;
    const double y = y0 + (sy + 0.5) * dy / n_sub;
    const double r2 = x * x + y * y;
    if (r2 >= 1.0) return 0;
    w[0] = x;
    w[1] = y;
    w[2] = zsign * sqrt(1.0 - r2);
    return 1;
}

/* The Kirchhoff amplitudes of a facet toward ωo, s and p: A + B·mo, mo = m·ωo. */
MS_PHASE_INLINE void MsAmplitudeAt(MsWaveAmplitude amp, double mo, MsCx* a_s, MsCx* a_p) {
    *a_s = MsCxAdd(amp.a_s, MsCxScale(amp.b_s, mo));
    *a_p = MsCxAdd(amp.a_p, MsCxScale(amp.b_p, mo));
}

/* The Poisson sum's weight of a reciprocal-lattice order G at the transverse
 * wave vector q_t, κ = q_t − G: the window's transform over the cell's
 * area, W̃(κ)/area = 2πσ²/area·e^{iκ·c}·e^{−σ²|κ|²/2} (c the window's centre). */
MS_PHASE_INLINE MsCx MsPoissonWeight(double kx, double ky, double sigma, double area, double cx,
                                     double cy) {
    const double s2 = sigma * sigma;
    return MsCxScale(MsCxPolar(kx * cx + ky * cy), 2.0 * 3.14159265358979323846 * s2 / area *
                                                       exp(-0.5 * s2 * (kx * kx + ky * ky)));
}

/* One work item of the per-order evaluator (WaveIntegrator::kOrders): the
 * tile integral of the reciprocal-lattice order (gx, gy) at the node q_z = q,
 * over the facets whose flag in visibility row `row` is 1 (seen) or 2
 * (masked), with the amplitudes of table `table` (wavelength·2 + side); the
 * heights relative to z_c. */
typedef struct {
    double gx, gy, q, z_c;
    ms_phase_u32 row, table;
    ms_phase_u32 pad[2];
} MsOrderItem;

/* The sums of an order item (MS_ORDER_SUMS of them): seen s (A, B·m_x, B·m_y,
 * B·m_z), seen p, masked s, masked p — so that the tile integral toward ωo is
 * S_A + ωo·S_B, exactly (the amplitude is linear in m·ωo). Adds one facet's
 * share, its phase integral j (MsFacetTerm) times the amplitude, to them. */
#define MS_ORDER_SUMS 16
MS_PHASE_INLINE void MsOrderAccumulate(MsWaveAmplitude amp, double mx, double my, double mz, MsCx j,
                                       int flag, MsCx* acc) {
    MsCx* a = acc + (flag == 1 ? 0 : 8);
    const MsCx bs = MsCxMul(amp.b_s, j), bp = MsCxMul(amp.b_p, j);
    a[0] = MsCxAdd(a[0], MsCxMul(amp.a_s, j));
    a[1] = MsCxAdd(a[1], MsCxScale(bs, mx));
    a[2] = MsCxAdd(a[2], MsCxScale(bs, my));
    a[3] = MsCxAdd(a[3], MsCxScale(bs, mz));
    a[4] = MsCxAdd(a[4], MsCxMul(amp.a_p, j));
    a[5] = MsCxAdd(a[5], MsCxScale(bp, mx));
    a[6] = MsCxAdd(a[6], MsCxScale(bp, my));
    a[7] = MsCxAdd(a[7], MsCxScale(bp, mz));
}

/* The corner phase of the per-order evaluator at vertex (x, y, z). */
MS_PHASE_INLINE double MsOrderPhase(double gx, double gy, double q, double z_c, double x, double y,
                                    double z) {
    return gx * x + gy * y + q * (z - z_c);
}

/* What a row of facets integrates: the plane wave of the full wave vector Q
 * under the window w (MS_WAVE_FULL), or only its normal part q_z, under w²
 * (MS_WAVE_MEAN: the window-weighted mean field of the coherent part). */
#define MS_WAVE_FULL 0
#define MS_WAVE_MEAN 1

#endif /* MICROSCATTER_BSDF_PHASE_H */
