// What the two WINDOW XML writers and readers (klems.cpp, ttree.cpp) share:
// the four blocks and their sides, the document's frame, the loader's root
// checks, and the table questions both ask.
#pragma once

#include <array>
#include <pugixml.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "microscatter/bsdf/table.h"
#include "microscatter/spectral/colour.h"

namespace microscatter::bsdf::window_xml {

// Radiance's block names (WINDOW's, whose "front" is the exterior: see
// docs/formats/radiance-klems.md), the side the light comes from in our
// frame and the hemisphere it leaves into.
struct BlockKind {
    const char* direction;
    bool from_below;
    bool out_upper;
};
inline constexpr BlockKind kBlocks[] = {
    {"Reflection Back", false, true},
    {"Transmission Back", false, false},
    {"Transmission Front", true, true},
    {"Reflection Front", true, false},
};
bool KnownDirection(std::string_view direction);

bool HasSide(const BsdfTable& table, bool from_below);
// Whether every incident direction of a side with θ > 0 shares one azimuth
// (returned in phi_deg when there is one): an isotropic table as
// TabulatedBsdf reads it.
bool SingleAzimuth(const BsdfTable& table, bool from_below, double* phi_deg = nullptr);

// CIE X, Y, Z weights per wavelength of the table (each wavelength standing
// for its band, as the slice pictures colour it; an achromatic table is one
// flat spectrum): XYZ = Σ_w weights[w]·f_w.
std::vector<std::array<double, 3>> XyzWeights(const BsdfTable& table,
                                              spectral::Illuminant illuminant);

// The document up to and including <DataDefinition>'s opening tag, and its
// end; `comment` becomes an XML comment.
std::string Head(const std::string& material_name, double thickness_mm, const std::string& comment);
inline constexpr const char* kTail = "</Layer>\n</Optical>\n</WindowElement>\n";

// Parses and checks what Radiance's loader checks first (well-formed XML,
// root <WindowElement xmlns="http://windows.lbl.gov">, FileType BSDF) and
// returns <Optical><Layer>; DataError "origin: not a <what> ...: ..." else.
pugi::xml_node LoadLayer(pugi::xml_document& xml, std::string_view text, const std::string& origin,
                         const std::string& what);

}  // namespace microscatter::bsdf::window_xml
