#include "microscatter/mie/presets.h"

#include <fmt/format.h>

#include <cctype>

#include "microscatter/core/error.h"
#include "microscatter/core/strings.h"

namespace microscatter::mie {

namespace {

LognormalMode Mode(const char* name, const char* index, double v, double mean, double std) {
    LognormalMode m;
    m.name = name;
    m.index = spectral::ParseIorSpec(index);
    m.volume_fraction = v;
    m.mean_um = mean;
    m.std_um = std;
    return m;
}

MaterialPreset Dairy(std::string name, const char* product, double fat) {
    // C2 Table 2 "dairy product": casein 0.04, 0.1, 0.03; fat (wt.%), 0.5, 0.4.
    return {std::move(name),
            fmt::format("{} (C2 Tables 1–2): casein n = 1.503, milk fat n = 1.462 with v = {} (fat "
                        "wt.%), in water",
                        product, fat),
            {Mode("casein", "casein", 0.04, 0.1, 0.03), Mode("fat", "milk-fat", fat, 0.5, 0.4)}};
}

}  // namespace

std::vector<std::string> PresetNames() {
    return {"emulsion",           "emulsion-a",       "emulsion-b", "emulsion-c",
            "emulsion-d",         "emulsion-e",       "emulsion-f", "milk",
            "low-fat-milk",       "reduced-fat-milk", "whole-milk", "low-fat-yogurt",
            "reduced-fat-yogurt", "whole-yogurt"};
}

MaterialPreset FindPreset(std::string_view name_in) {
    const std::string name = ToLower(name_in);
    if (name == "emulsion" || name == "emulsion-a" || name == "emulsion-c" ||
        name == "emulsion-d" || name == "emulsion-e") {
        return {name,
                "oil-in-water emulsion A, C–E (C2 Table 2): oil n = 1.50, one mode",
                {Mode("oil", "oil", 0.03, 0.3, 0.05)}};
    }
    if (name == "emulsion-b") {
        return {name,
                "oil-in-water emulsion B (C2 Table 2): oil n = 1.50, two modes",
                {Mode("oil1", "oil", 0.03, 0.1, 0.03), Mode("oil2", "oil", 0.002, 0.8, 0.4)}};
    }
    if (name == "emulsion-f") {
        return {name,
                "oil-in-water emulsion F (C2 Table 2): oil n = 1.50, two modes",
                {Mode("oil1", "oil", 0.002, 0.05, 0.03), Mode("oil2", "oil", 0.03, 0.5, 0.4)}};
    }
    if (name == "milk" || name == "reduced-fat-milk") return Dairy(name, "reduced fat milk", 0.015);
    if (name == "low-fat-milk") return Dairy(name, "low fat milk", 0.005);
    if (name == "whole-milk") return Dairy(name, "whole milk", 0.035);
    if (name == "low-fat-yogurt") return Dairy(name, "low fat plain yogurt", 0.005);
    if (name == "reduced-fat-yogurt") return Dairy(name, "reduced fat plain yogurt", 0.015);
    if (name == "whole-yogurt") return Dairy(name, "whole milk plain yogurt", 0.035);
    std::string names;
    for (const auto& n : PresetNames()) names += (names.empty() ? "" : ", ") + n;
    throw InvalidArgument(fmt::format("unknown preset '{}' (known: {})", name_in, names));
}

std::shared_ptr<const spectral::IorModel> DefaultIndexForMode(std::string_view name_in) {
    std::string name = ToLower(name_in);
    if (name == "casein") return spectral::ParseIorSpec("casein");
    if (name == "fat" || name == "milk-fat") return spectral::ParseIorSpec("milk-fat");
    std::string stem = name;
    while (!stem.empty() && std::isdigit(static_cast<unsigned char>(stem.back()))) stem.pop_back();
    if (stem == "oil") return spectral::ParseIorSpec("oil");
    try {
        return spectral::ParseIorSpec(name);
    } catch (const InvalidArgument& e) {
        throw InvalidArgument(fmt::format(
            "mode '{}': no refractive index known by that name (give one with --index {}=SPEC): "
            "{}",
            name_in, name_in, e.what()));
    }
}

}  // namespace microscatter::mie
