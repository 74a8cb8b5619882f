// Surface metrics of microgeometry meshes and heightmaps: areas, bounds, the
// bounding sphere of C5 Appendix A, ISO 25178-2 height parameters, the
// heightfield test, a smallest-feature estimate, and power spectra (thesis
// Fig. 3.10).
//
// Frame: z is the macro-surface normal, the reference plane is the xy-plane
// (../../docs/architecture.md). Heights are measured from the horizontal
// mean plane z = mean: no form or tilt is removed (the patch's tilt is part of
// the microgeometry; level the data first if it should not be).
#pragma once

#include <cstddef>
#include <vector>

#include "microscatter/microgeom/heightmap.h"
#include "microscatter/microgeom/mesh.h"

namespace microscatter::microgeom {

// ---------------------------------------------------------------------------
// Areas and bounds

// Total surface area A = Σ |triangle|, µm².
double SurfaceArea(const Mesh& mesh);

// The projected area A′ of C5 §5 (Eq. 21, dA′ = |m·n| V(x, n) dA): the area of
// the orthographic projection of the microgeometry onto the reference plane,
// which the BSDF generator samples uniformly (Appendix A). Computed as the net
// signed projected area Σ ½ (e₁ × e₂)·z over all triangles (up-facing
// triangles count +, down-facing −). For a heightfield this is the footprint
// exactly (= the tile area of a heightmap mesh). For a surface with overhangs
// it is still the footprint when the mesh is a consistently oriented sheet
// over the tile (an open surface whose boundary runs round the footprint:
// every vertical line through the footprint crosses it an odd number of
// times, alternately up- and down-facing, so its contributions sum to one)
// plus any closed, outward-oriented bodies (these contribute zero net). It is
// not the footprint of closed bodies alone (0) or of inconsistently oriented
// meshes.
double ProjectedArea(const Mesh& mesh);

// Σ over up-facing triangles (normal z > 0) of their projected area, µm²:
// the footprint for a heightfield; larger than A′ where layers overlap.
double UpwardProjectedArea(const Mesh& mesh);

// The sphere that the BSDF generator starts paths outside of (C5 Appendix A:
// "find the radius r of the bounding sphere"). Two enclosing spheres are
// computed and the smaller one kept: the centre of the bounding box with the
// largest vertex distance, and Ritter's (1990) sphere (grown from an
// approximately farthest pair until it holds every vertex). Both contain
// every vertex (and so every triangle); neither is guaranteed minimal
// (Ritter's is typically within ~5-20 % of it).
struct BoundingSphere {
    double center_um[3] = {0.0, 0.0, 0.0};
    double radius_um = 0.0;
};
BoundingSphere ComputeBoundingSphere(const Mesh& mesh);

// ---------------------------------------------------------------------------
// Height parameters (ISO 25178-2)

// mean: the mean height; sa = mean |z − mean| (Sa), sq = sqrt(mean (z − mean)²)
// (Sq); min and max heights; area: the projected area the means are taken
// over (µm²). All in µm.
struct HeightStats {
    double mean_um = 0.0;
    double sa_um = 0.0;
    double sq_um = 0.0;
    double min_um = 0.0;
    double max_um = 0.0;
    double area_um2 = 0.0;
};

// ISO 25178-2 on a mesh: Sa and Sq as integrals over the projected surface,
// Sq² = (1/A′) ∫ (z − mean)² dA′. Each triangle carries z linearly, so the
// integrals are exact per triangle (for a triangle with corner heights
// z₀, z₁, z₂ about the mean: mean z = (z₀+z₁+z₂)/3, mean z² = (z₀²+z₁²+z₂²+
// z₀z₁+z₁z₂+z₂z₀)/6, mean |z| from splitting the triangle along its zero line).
// Only up-facing triangles (normal z > 0) are integrated, weighted by their
// projected area; vertical and down-facing ones carry no projected area of the
// top surface and are left out. For a heightfield this is exactly the
// parameter of the piecewise-linear surface. For a surface with overhangs it
// is the parameter of all up-facing surface, hidden layers included (e.g. the
// ground under a cap): not what an areal profilometer would report.
// InvalidArgument for a mesh without up-facing area.
HeightStats MeshHeightStats(const Mesh& mesh);

// ISO 25178-2 discrete form on a heightmap: every sample weighs the same
// (the sampled map read as one period of a periodic surface, which is how
// instruments report Sa and Sq). It differs from MeshHeightStats of the
// non-periodic mesh, which integrates the interpolated surface and weighs
// border pixels half.
HeightStats HeightmapHeightStats(const Heightmap& heightmap);

// ---------------------------------------------------------------------------
// Heightfield test

// A mesh is a heightfield when it is the graph of a function z(x, y) with
// upward normals: every vertical line meets the surface at most once, apart
// from lines of zero area measure. Precisely: (1) no triangle faces down
// (unit normal z < −1e-6), and (2) the projections onto the xy-plane of the
// up-facing triangles have pairwise disjoint interiors (checked on a uniform
// grid; a pair overlaps when no separating axis with a margin of 1e-6 of the
// patch extent exists). Vertical triangles (|normal z| ≤ 1e-6, e.g. the
// steep walls of a ridged surface) and degenerate ones are allowed: they
// project to segments.
struct HeightfieldReport {
    bool is_heightfield = true;
    std::size_t downward_triangles = 0;
    std::size_t vertical_triangles = 0;  // including degenerate ones
    std::size_t overlapping_pairs = 0;   // pairs of up-facing triangles found overlapping
    long long first_downward = -1;       // a triangle index, or −1
    long long first_overlap[2] = {-1, -1};
};
HeightfieldReport CheckHeightfield(const Mesh& mesh);

// ---------------------------------------------------------------------------
// Smallest feature size

// From curvature: every edge (a, b) gives a local radius of curvature
// R = c / (2·sin(θ/2)), θ = angle(n_a, n_b), with n the angle-weighted vertex
// normals and c = |(p_b − p_a)·t̂| the chord along the direction t̂ ∝ n_b − n_a
// the normal turns in (exact for two points on a circle and their normals, and
// for any edge of a cylinder: an edge slanted across a 1D profile's grooves
// turns the normal only as much as its projection across them). Among the
// edges that turn at all (θ > 1e-6 rad), `quantile` (in (0, 1)) of the chord
// length c has a radius ≤ R_q; the smallest feature is
// 2·R_q (a sphere of radius r gives its diameter 2r; z = A·sin(kx) gives
// about 2/(A k²), the diameter of curvature at its crests, a few per cent
// more because the quantile lies above the minimum). Small R means the
// surface turns over a short distance: the Kirchhoff tangent-plane
// approximation, for one, needs R large against the wavelength. A sharp
// crease turns within one edge, so creased surfaces report a feature of the
// order of their edge length. R is binned at 100 bins per decade (interpolated
// within the bin). +infinity for a flat mesh. InvalidArgument for an empty
// mesh or a quantile outside (0, 1).
double SmallestFeatureFromCurvature(const Mesh& mesh, double quantile = 0.05);

// ---------------------------------------------------------------------------
// All of the above at once (what `microgeom info` prints).

struct MeshMetrics {
    std::size_t vertices = 0;
    std::size_t triangles = 0;
    double area_um2 = 0.0;                   // A
    double projected_area_um2 = 0.0;         // A′ (ProjectedArea)
    double upward_projected_area_um2 = 0.0;  // UpwardProjectedArea
    Box3 bounds;
    BoundingSphere sphere;  // r = sphere.radius_um
    HeightStats heights;    // MeshHeightStats (Sa, Sq); all 0 without up-facing area
    HeightfieldReport heightfield;
    double smallest_feature_um = 0.0;  // SmallestFeatureFromCurvature (default quantile)
    double min_edge_um = 0.0;          // shortest and longest triangle edge
    double max_edge_um = 0.0;
};
// InvalidArgument for an empty mesh or indices out of range.
MeshMetrics ComputeMeshMetrics(const Mesh& mesh);

// ---------------------------------------------------------------------------
// Power spectra (thesis Fig. 3.10: the 2D FFT of a heightmap)

enum class SpectrumWindow {
    kNone,  // the map read as one period: Parseval holds exactly
    kHann,  // separable Hann window, rescaled by 1/mean(w²) so that the total
            // power of a stationary surface is kept on average; reduces the
            // leakage from the step at the borders of a non-periodic map
};

// The two-sided power spectral density of the heights about their mean, in
// µm⁴ (µm² of height variance per (1/µm)² of spatial frequency):
//   PSD(f_x, f_y) = Δx·Δy/(W·H) · |Σ_{i,k} (z_{i,k} − mean) e^{−2πi(i·m/W + k·n/H)}|²,
// with i the column, k = H − 1 − j the row counted from y = 0 (y up, so
// frequencies follow the xy frame). Frequencies are f_x = m·Δf_x,
// f_y = n·Δf_y with Δf_x = 1/(W·Δx), Δf_y = 1/(H·Δy) in 1/µm. Parseval:
// Σ PSD·Δf_x·Δf_y = mean (z − mean)² = Sq² (of HeightmapHeightStats).
// Stored centred: element (c, r), index r·W + c, is m = c − ⌊W/2⌋,
// n = r − ⌊H/2⌋, so the zero frequency is at (⌊W/2⌋, ⌊H/2⌋) and y grows
// with r (a picture of it must be flipped to be shown with y up).
struct PowerSpectrum2D {
    int width = 0;
    int height = 0;
    double df_x_per_um = 0.0;
    double df_y_per_um = 0.0;
    std::vector<double> psd_um4;

    double FrequencyX(int c) const { return (c - width / 2) * df_x_per_um; }
    double FrequencyY(int r) const { return (r - height / 2) * df_y_per_um; }
    double at(int c, int r) const {
        return psd_um4[static_cast<std::size_t>(r) * static_cast<std::size_t>(width) +
                       static_cast<std::size_t>(c)];
    }
};
// Eigen's FFT (kissfft), rows then columns, in parallel. Any size works;
// sizes with large prime factors are slower.
PowerSpectrum2D PowerSpectrum(const Heightmap& heightmap,
                              SpectrumWindow window = SpectrumWindow::kNone);

// The radially averaged PSD: bin b holds the mean PSD over the frequencies
// with b·Δf − Δf/2 ≤ |f| < b·Δf + Δf/2, Δf = max(Δf_x, Δf_y), up to the
// largest |f| present; frequency_per_um[b] = b·Δf. counts[b] is the number
// of 2D samples averaged, so Σ_b psd·counts·Δf_x·Δf_y = Sq² still holds.
// Empty bins (possible for anisotropic pitches) hold 0.
struct RadialSpectrum {
    double df_per_um = 0.0;
    std::vector<double> frequency_per_um;
    std::vector<double> psd_um4;
    std::vector<std::size_t> counts;
};
RadialSpectrum RadialAverage(const PowerSpectrum2D& spectrum);

// From the spectrum: the smallest radial frequency f_q with `power_fraction`
// (in (0, 1]) of the height variance at |f| ≤ f_q; the smallest feature is
// half the shortest significant wavelength, 1/(2·f_q) (a hump or a groove is
// half a period: a sinusoid of wavelength λ gives λ/2). Uses the unwindowed
// spectrum. +infinity for a flat map; InvalidArgument for a fraction outside
// (0, 1].
double SmallestFeatureFromSpectrum(const Heightmap& heightmap, double power_fraction = 0.99);

}  // namespace microscatter::microgeom
