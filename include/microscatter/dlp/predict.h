// Predicting the printed top surface of a layer (thesis C4 §5).
//
// The height a pixel cures is the cure curve of its gray value (Eq 1); the
// printer adds what C4 calls ground noise, modelled as
//     ground(x) = 2/3 noise(x / 50 µm) + 1/9 noise(x / 25 µm) + 1/12 noise(x / 2 µm)
// (microgeom::PrinterGroundNoise), added to the input gray values, and the
// result is flattened by clamping to the layer (C4: "flatten the result a bit
// by clamping to include the membrane"):
//     z(x) = τ · clamp(f(I(x)) + s·ground(x), 0, 1),
// s the ground noise's amplitude in gray units (1: C4's model as written).
#pragma once

#include <cstdint>
#include <vector>

#include "microscatter/dlp/cure.h"
#include "microscatter/dlp/pattern.h"
#include "microscatter/microgeom/heightmap.h"

namespace microscatter::dlp {

struct PredictOptions {
    GrayOptions gray;           // the cure curve the image was made with
    double ground_scale = 1.0;  // s; 0: the input alone
    std::uint64_t seed = 1;     // of the ground noise
};

// The top-layer image of a flat face carrying `pattern`: each pixel's gray
// value for the pattern's wanted fraction P (with its depth), through the
// cure curve and quantisation of `gray`. width × height pixels of `pitch_um`.
std::vector<std::uint8_t> PatternLayer(const Pattern& pattern, int width, int height,
                                       double pitch_um, double layer_um, const GrayOptions& gray);

// The surface heights (µm above the layer's bottom) a gray image prints.
// InvalidArgument for a size that does not match, a pitch or layer ≤ 0, or a
// negative or non-finite ground scale.
microgeom::Heightmap PredictSurface(const std::vector<std::uint8_t>& image, int width, int height,
                                    double pitch_um, double layer_um,
                                    const PredictOptions& options);

// Root-mean-square slope (ISO 25178 Sdq) of a heightmap, by central
// differences over the interior samples.
double RmsSlope(const microgeom::Heightmap& heightmap);

}  // namespace microscatter::dlp
