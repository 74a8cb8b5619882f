// Small string helpers the libraries share (names and file extensions are
// matched without regard to case).
#pragma once

#include <cctype>
#include <filesystem>
#include <string>
#include <string_view>

namespace microscatter {

// ASCII lower case.
inline std::string ToLower(std::string_view text) {
    std::string out(text);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

// The extension of `path` with its dot, lower case (".png"), or "".
inline std::string LowerExtension(const std::string& path) {
    return ToLower(std::filesystem::path(path).extension().string());
}

}  // namespace microscatter
