// The materials of C2 (thesis contribution 2): particle indices and the
// Nelder–Mead initial guesses of its Table 2, in water (Quan & Fry 1995).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "microscatter/mie/distribution.h"

namespace microscatter::mie {

struct MaterialPreset {
    std::string name;
    std::string description;
    std::vector<LognormalMode> modes;  // C2 Table 2 guesses with their indices
};

// Presets (names case-insensitive):
//   "emulsion" (alias "emulsion-a", "emulsion-c", "emulsion-d", "emulsion-e"):
//       oil n = 1.50: v 0.03, µ 0.3 µm, σ 0.05 µm
//   "emulsion-b": oil1 0.03, 0.1, 0.03; oil2 0.002, 0.8, 0.4
//   "emulsion-f": oil1 0.002, 0.05, 0.03; oil2 0.03, 0.5, 0.4
//   dairy (casein n = 1.503: 0.04, 0.1, 0.03; milk fat n = 1.462: v = the fat
//   wt.% of C2 Table 1, 0.5, 0.4): "low-fat-milk" (fat 0.005),
//   "reduced-fat-milk" (0.015), "whole-milk" (0.035), "low-fat-yogurt"
//   (0.005), "reduced-fat-yogurt" (0.015), "whole-yogurt" (0.035), and
//   "milk" = "reduced-fat-milk".
// InvalidArgument listing the names for an unknown one.
MaterialPreset FindPreset(std::string_view name);
std::vector<std::string> PresetNames();

// The refractive index a mode named `name` gets by default: "casein" →
// casein (1.503), "fat" or "milk-fat" → milk fat (1.462), "oil" followed by
// digits → oil (1.50); otherwise spectral::ParseIorSpec(name), whose error
// lists the valid names.
std::shared_ptr<const spectral::IorModel> DefaultIndexForMode(std::string_view name);

}  // namespace microscatter::mie
