// The cure curve of a photopolymer and its inversion (thesis C4 §3.1), and
// the quantisation of layer images to the projector's bit depth.
//
// C4 Eq 1: a pixel of intensity I ∈ [0, 1] cures a height
//     τ·f(I) = α + β·ln(I − γ)   for I > e^(−α/β) + γ,   else 0,
// so the gray value that cures a fraction h ∈ [0, 1] of the layer is (Eq 2)
//     f⁻¹(h) = e^((τh − α)/β) + γ   for h > 0,   0 for h = 0.
// Projecting f⁻¹(coverage) makes the printed height proportional to the
// voxel coverage. C4's fit for its resin (Fig. 9, τ = 18 µm): α = 17.71 µm,
// β = 10.24 µm, γ = −0.01.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

namespace microscatter::dlp {

struct CureCurve {
    double alpha_um = 17.71;
    double beta_um = 10.24;
    double gamma = -0.01;
};

// InvalidArgument unless α, γ finite, β finite and > 0.
void CheckCureCurve(const CureCurve& curve);

// Eq 1: the cured fraction of a layer of `layer_um` at intensity I ∈ [0, 1],
// clamped to [0, 1] (the layer below stops the growth).
double CuredFraction(const CureCurve& curve, double intensity, double layer_um);

// Eq 2: the intensity that cures `fraction` ∈ [0, 1] of the layer; 0 for 0.
// Clamped to 1: where the curve needs more than full intensity (C4's fit
// reaches α + β·ln(1 − γ) = 17.81 µm of 18 at I = 1) the brightest pixel is
// the best the resin can do.
double CureIntensity(const CureCurve& curve, double fraction, double layer_um);

// "c4" (C4's fit), "none" (no inversion: gray = coverage) or
// "alpha,beta,gamma" (µm, µm, 1). InvalidArgument naming the text otherwise.
std::optional<CureCurve> ParseCureCurve(std::string_view text);

// How coverage becomes the bytes of a layer image.
struct GrayOptions {
    std::optional<CureCurve> cure = CureCurve{};  // nullopt: project the coverage itself
    int bits = 8;                                 // 1..8: the projector's gray levels, 2^bits
    bool dither = false;  // Floyd–Steinberg error diffusion of the quantisation error
    // Coverage at or below this is empty: exact coverage carries round-off of
    // ~1e-12, which the curve would otherwise turn into its threshold intensity.
    double empty_below = 1e-9;
};

void CheckGrayOptions(const GrayOptions& options);

// width × height coverage values (row by row) to 8-bit gray: intensity from
// the cure curve, rounded to one of 2^bits levels (optionally dithered),
// written as round(level·255/(2^bits − 1)).
std::vector<std::uint8_t> QuantizeLayer(const std::vector<float>& coverage, int width, int height,
                                        const GrayOptions& options, double layer_um);

// The fraction of the layer an 8-bit gray value cures (Eq 1; the coverage
// itself without a cure curve).
double PrintedFraction(const GrayOptions& options, std::uint8_t gray, double layer_um);

}  // namespace microscatter::dlp
