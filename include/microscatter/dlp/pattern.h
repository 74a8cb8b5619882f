// Grayscale patterns on the surface voxels the projector faces (thesis C4
// §3.2): the pattern sets how much of each such voxel cures, so that the
// printed surface carries a microstructure below the layer thickness.
//
// Which voxels: those of layer k with coverage > 0 whose voxel above (layer
// k + 1, towards the projector) is not full (the surface faces +z) and whose
// voxel below (layer k − 1) is full: gray only grows from cured material, a
// partial voxel with nothing cured under it would not hold on. Their coverage c
// becomes c·(1 − d·(1 − P)), with P ∈ [0, 1] the pattern's value at the
// voxel's centre and d ∈ (0, 1] its depth as a fraction of the layer.
//
// Patterns, in a planar projection onto the build plane (u = x, v = y in µm,
// rotated by `angle_deg`), or the solid noise at the voxel's 3D centre:
//   sinusoid  P = ½·sin(2πu/λu)·sin(2πv/λv) + ½               (C4 Eq 3)
//   noise     P = min(max(0, A/2·noise(B·p) + ½), 1), p in mm  (C4 App. A; C4
//             does not give p's unit: in mm, B = 16–32 (C4 Table 1) gives
//             features 30–60 µm across, the scale of its printed samples)
//   ridges    P = (u mod pitch)·tan θ / τ                        (C3's sawtooth
//             ridges of angle θ, pitch along u; the ridge height pitch·tan θ
//             must fit in the layer)
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "microscatter/dlp/printer.h"
#include "microscatter/dlp/slice.h"

namespace microscatter::dlp {

enum class PatternKind { kNone, kSinusoid, kNoise, kRidges };

struct Pattern {
    PatternKind kind = PatternKind::kNone;
    double wavelength_u_um = 50.0, wavelength_v_um = 150.0;  // sinusoid
    double amplitude = 0.625, frequency = 32.0;              // noise: A, B
    double ridge_angle_deg = 10.0, ridge_pitch_um = 100.0;   // ridges (C4 §5: 10°, 100 µm)
    double depth = 1.0;      // d: the pattern's depth as a fraction of the layer
    double angle_deg = 0.0;  // rotates (u, v) about z
    std::uint64_t seed = 0;  // noise
};

// "sinusoid:λu,λv", "noise:A=0.625,B=32" (or "noise:0.625,32"),
// "ridges:angle,pitch", each optionally followed by ",depth=D" and
// ",angle=DEG"; "none". InvalidArgument naming the text for anything else.
Pattern ParsePattern(std::string_view text);

// InvalidArgument unless the parameters are finite and in range (wavelengths,
// pitch, B > 0; A ≥ 0; θ in (0, 90); depth in (0, 1]); and for ridges, unless
// the ridge height pitch·tan θ fits in a layer of `layer_um` (naming both).
void CheckPattern(const Pattern& pattern, double layer_um);

// P at the point (µm).
double PatternValue(const Pattern& pattern, double x_um, double y_um, double z_um, double layer_um);

// Applies the pattern to layer `index` given its neighbours' coverage (either
// may be empty: an empty layer above counts as empty, an empty one below as
// not cured). Regions are those of Slicer::Layer for the same printer.
void ApplyPattern(const Pattern& pattern, const PrinterProfile& printer, int index,
                  LayerRegion& layer, const LayerRegion& below, const LayerRegion& above);

std::string DescribePattern(const Pattern& pattern);

}  // namespace microscatter::dlp
