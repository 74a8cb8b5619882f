// Procedural microgeometries: the modelled surfaces of the thesis (flat,
// C3's ridges, C4's sinusoid, C5's HEMISPHERES, OVERHANG and AXICON) and 1D
// diffraction gratings (sinusoidal, binary, blazed). The
// sparse-convolution noise surface and ground noise live in noise.h: a
// "rough" variant is a smooth surface from here, subdivided (subdivide.h) and
// displaced along its normals with DisplaceAlongNormals (noise.h), as C5 does.
//
// Every generator takes a parameter struct with the thesis' values as
// defaults, validates it (InvalidArgument naming the parameter, its value and
// the allowed range) before allocating anything, and returns a Mesh that
//   - is indexed (every position appears once; neighbouring faces share it),
//   - is consistently oriented, counter-clockwise seen from outside, so face
//     normals point up from the base plane and out of caps,
//   - is one open 2-manifold disk whose only border is the tile border,
//   - has no degenerate triangles, no unreferenced vertices, and
//   - when `resolution_um` > 0, has no edge (3-D length) longer than it.
// Lengths are µm and angles degrees (interfaces); the patch covers
// [0, width] × [0, height] with z up, and `tiling` says so.
//
// Tiling: a periodic shape is generated over a whole number of periods, so
// copies of the tile join without seams (the vertices on x = 0 and x = width,
// and on y = 0 and y = height, coincide after the shift). A requested size that
// is not a whole number of periods is rounded to the nearest whole number (at
// least one); the Mesh's `tiling.tile` is then the size actually made and its
// `source` ends with "; size rounded from WxH um". A period larger than the
// requested size is an error.
//
// Generic entry point for the CLI: `ParseProceduralKind(name)` gives the kind,
// `DefaultProceduralParams(kind)` a variant holding that kind's parameter
// struct with its defaults; the CLI binds its flags to the struct's fields
// (std::visit), then calls `Generate(params)`.
#pragma once

#include <string_view>
#include <variant>

#include "microscatter/microgeom/mesh.h"

namespace microscatter::microgeom {

// Lateral extent of a patch (µm); both > 0.
struct PatchSize {
    double width_um = 0.0;   // along x
    double height_um = 0.0;  // along y
};

// A plane z = 0. Periodic in x and y for any size.
struct FlatParams {
    PatchSize size{10.0, 10.0};
    // Longest edge (µm), >= 0. 0: two triangles (exact for a plane).
    double resolution_um = 0.0;
};

// The direction u the ridges run along. v = n × u is the pitch direction, so
// (u, v, n) is right-handed: kX gives u = +x, v = +y; kY gives u = +y, v = -x.
enum class RidgeAxis { kX, kY };

// Parallel ridges (thesis C3, Fig. 1 and Appendix A; C4 prints them with
// θr = 10°, p = 100 µm): a sawtooth profile across the ridges, extruded along
// u. Each pitch is a planar "pitch face" rising at the ridge angle θr towards
// +v, with normal m = cos θr n − sin θr v, followed by a steep back wall at
// back_wall_angle (90°: vertical, as in C3, where the ridge height is
// r = p tan θr, Eq 8). Valleys are at z = 0, crests at the ridge height; the
// tile border across the ridges cuts pitch faces at mid-height, so the tile
// is periodic. Periodic in u for any length, in v over whole pitches.
struct RidgedParams {
    double ridge_angle_deg = 10.0;      // θr, (0, 90)
    double pitch_um = 100.0;            // p, period along v, > 0
    double back_wall_angle_deg = 90.0;  // slope of the back wall, [θr, 90]
    RidgeAxis ridge_axis = RidgeAxis::kX;
    PatchSize size{400.0, 400.0};
    // Longest edge (µm), >= 0. 0: each planar face as two long triangles.
    double resolution_um = 0.0;
};

// The height of a ridged profile, p / (cot θr + cot θwall) (= p tan θr for a
// vertical wall). InvalidArgument as GenerateRidged for out-of-range angles
// or pitch.
double RidgeHeightUm(const RidgedParams& params);

// z = A sin(2πx/λu) sin(2πy/λv): the surface of thesis C4 Eq 3 (there as the
// grey level I = ½ sin(2πu/λu) sin(2πv/λv) + ½ that a printer turns into
// depth) with the amplitude of C4 Appendix B. Mean height 0, Sq = A/2 over
// whole periods. Periodic over whole wavelengths.
struct SinusoidParams {
    double amplitude_um = 1.0;      // A, >= 0
    double wavelength_u_um = 10.0;  // λu along x, > 0
    double wavelength_v_um = 10.0;  // λv along y, > 0
    PatchSize size{40.0, 40.0};
    // Longest edge (µm), >= 0. 0: min(λu, λv) / 32. Vertices lie on a regular
    // grid, spaced finely enough that the steepest edge is within the bound,
    // with a multiple of 4 cells per wavelength (crests and troughs are vertices).
    double resolution_um = 0.0;
};

// A square array of hemispherical caps on the plane z = 0 (thesis C5 §6,
// HEMISPHERES, Fig. 1 left and Fig. 11; the thesis does not give dimensions,
// the defaults here are an assumption). Cap centres at ((i+½)s, (j+½)s); the
// caps join the plane along their base circle through shared vertices.
// "Rough" (Fig. 11 g–l): add ground noise with S*q = 13.57 nm (noise.h).
// Periodic over whole spacings.
struct HemispheresParams {
    double radius_um = 2.0;   // r, > 0
    double spacing_um = 5.0;  // centre-to-centre distance s, > 2r (caps must not touch)
    PatchSize size{20.0, 20.0};
    // Longest edge (µm), >= 0. 0: r / 8 (the facets deviate from the sphere by at most r/512).
    double resolution_um = 0.0;
};

// Caps with undercuts that no height map can represent (thesis C5 §6,
// OVERHANG, Fig. 1 right; ch. 4 Fig. 4.11: features of ~3 µm): spheres of
// radius R whose centres lie `center_height_um` above the plane z = 0, so more
// than a hemisphere stands above the plane and the cap overhangs its base
// circle (radius √(R² − h²)) by R − √(R² − h²), meeting the plane at an acute
// angle: a light trap. A vertical line near the rim crosses the surface three
// times. Square array, centres at ((i+½)s, (j+½)s). Periodic over whole
// spacings.
struct OverhangParams {
    double radius_um = 1.5;          // R, > 0 (3 µm features)
    double center_height_um = 0.75;  // h, (0, R)
    double spacing_um = 4.0;         // s, > 2R
    PatchSize size{12.0, 12.0};
    // Longest edge (µm), >= 0. 0: R / 8.
    double resolution_um = 0.0;
};

// Elongated half-ellipsoids on the plane z = 0 (thesis C5 §6, AXICON,
// Fig. 12 bottom: "regularly arranged elongated half ellipsoids of radii 0.4,
// 0.45, and 0.3 µm"; ch. 3.3.1: "the nine prolonged hemispheres"). Assumed
// here: semi-axes 0.4 µm along x, 0.45 µm along y and 0.3 µm high, on a
// rectangular lattice of 1 µm, a 3 × 3 tile of nine (the thesis gives neither
// the spacing nor the orientation). Periodic over whole spacings.
struct AxiconParams {
    double radius_x_um = 0.4;   // semi-axis along x, > 0
    double radius_y_um = 0.45;  // semi-axis along y, > 0
    double height_um = 0.3;     // semi-axis along z (cap height), > 0
    double spacing_x_um = 1.0;  // > 2 radius_x
    double spacing_y_um = 1.0;  // > 2 radius_y
    PatchSize size{3.0, 3.0};
    // Longest edge (µm), >= 0. 0: min(radius_x, radius_y, height) / 8.
    double resolution_um = 0.0;
};

// The cross-section of a 1D grating (GratingParams).
enum class GratingProfile { kSinusoidal, kBinary, kBlazed };

// "sinusoidal", "binary", "blazed".
std::string_view ToString(GratingProfile profile);
// The inverse of ToString (exact, lower case); InvalidArgument listing the
// names otherwise.
GratingProfile ParseGratingProfile(std::string_view name);

// A 1D grating: a profile z(x) of period Λ along x, extruded along y. Valleys
// lie at z = 0 and crests at the depth d (peak to valley) over one period:
//   sinusoidal: z = d/2 (1 − cos 2πx/Λ), a polyline of `chords_per_period`
//               chords (troughs on the tile border, crests at (k+½)Λ);
//   binary:     lands z = d of width duty·Λ centred at (k+½)Λ, grooves z = 0
//               between them, joined by vertical walls (a wall is a column of
//               the grid whose two vertices share x, as a ridged back wall);
//   blazed:     facets rising towards +x at the blaze angle θb (normal
//               (−sin θb, 0, cos θb)), d = Λ tan θb, each followed by a
//               vertical back wall facing +x at x = (k+½)Λ; the tile border
//               cuts facets at mid-height (z = d/2), as for the ridged surface.
// No wall lies on the tile border, so copies join without a doubled wall.
// Periodic along x over whole periods (the width is rounded, see above) and
// along y for any height.
struct GratingParams {
    GratingProfile profile = GratingProfile::kSinusoidal;
    double period_um = 4.0;  // Λ, > 0
    // Peak to valley d (µm), > 0. Blazed: used only when blaze_deg is 0 (it
    // then gives θb = atan(d/Λ)); with blaze_deg > 0 the depth is Λ tan θb.
    double depth_um = 0.125;
    double duty = 0.5;           // binary: land width / period, (0, 1)
    double blaze_deg = 0.0;      // blazed: θb, [0, 90); 0: from depth_um
    int chords_per_period = 24;  // sinusoidal: chords of the polyline, even, >= 4
    int rows = 1;                // cells along y, >= 1 (the profile does not vary along y)
    PatchSize size{40.0, 40.0};
    // Longest edge (µm), >= 0. 0: no limit (each chord or face one cell
    // across, `rows` along y). Splits chords, faces and rows further without
    // changing the profile.
    double resolution_um = 0.0;
};

// The blaze angle θb of a blazed grating (deg): blaze_deg when > 0, else
// atan(depth/period). InvalidArgument as GenerateGrating for bad values.
double GratingBlazeDeg(const GratingParams& params);
// The peak-to-valley depth (µm): Λ tan θb for a blazed grating with
// blaze_deg > 0, depth_um otherwise.
double GratingDepthUm(const GratingParams& params);

Mesh GenerateFlat(const FlatParams& params);
Mesh GenerateRidged(const RidgedParams& params);
Mesh GenerateSinusoid(const SinusoidParams& params);
Mesh GenerateHemispheres(const HemispheresParams& params);
Mesh GenerateOverhang(const OverhangParams& params);
Mesh GenerateAxicon(const AxiconParams& params);
Mesh GenerateGrating(const GratingParams& params);

// Generic entry point (the `microgeom generate <kind>` subcommand). The noise
// surface is not here: it is generated by noise.h.
enum class ProceduralKind { kFlat, kRidged, kSinusoid, kHemispheres, kOverhang, kAxicon, kGrating };

using ProceduralParams = std::variant<FlatParams, RidgedParams, SinusoidParams, HemispheresParams,
                                      OverhangParams, AxiconParams, GratingParams>;

// "flat", "ridged", "sinusoid", "hemispheres", "overhang", "axicon", "grating".
std::string_view ToString(ProceduralKind kind);
// The inverse of ToString (exact, lower case); InvalidArgument listing the
// names otherwise.
ProceduralKind ParseProceduralKind(std::string_view name);
ProceduralKind KindOf(const ProceduralParams& params);
ProceduralParams DefaultProceduralParams(ProceduralKind kind);
Mesh Generate(const ProceduralParams& params);

}  // namespace microscatter::microgeom
