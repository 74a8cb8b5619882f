// Escaping text for XML and SVG element content and attribute values: the
// one rule the SVG charts and the WINDOW XML BSDF writers share.
#pragma once

#include <string>
#include <string_view>

namespace microscatter {

// &, <, >, " and ' as their entities; everything else unchanged.
inline std::string XmlEscape(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (char c : text) {
        switch (c) {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            case '\'':
                out += "&apos;";
                break;
            default:
                out.push_back(c);
        }
    }
    return out;
}

}  // namespace microscatter
