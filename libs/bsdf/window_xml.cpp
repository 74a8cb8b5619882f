#include "window_xml.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "microscatter/core/error.h"
#include "microscatter/core/xml.h"
#include "microscatter/spectral/spectrum.h"

namespace microscatter::bsdf::window_xml {

bool KnownDirection(std::string_view direction) {
    return std::any_of(std::begin(kBlocks), std::end(kBlocks),
                       [&](const BlockKind& k) { return direction == k.direction; });
}

bool HasSide(const BsdfTable& table, bool from_below) {
    return std::any_of(table.incident.begin(), table.incident.end(),
                       [&](const IncidentDirection& d) { return d.from_below == from_below; });
}

bool SingleAzimuth(const BsdfTable& table, bool from_below, double* phi_deg) {
    bool found = false;
    double phi = 0.0;
    for (const IncidentDirection& d : table.incident) {
        if (d.from_below != from_below || d.theta_deg == 0.0) continue;
        double diff = std::fmod(std::abs(d.phi_deg - phi), 360.0);
        diff = std::min(diff, 360.0 - diff);
        if (found && diff > 1e-6) return false;
        phi = d.phi_deg;
        found = true;
    }
    if (phi_deg != nullptr) *phi_deg = phi;
    return found;
}

std::vector<std::array<double, 3>> XyzWeights(const BsdfTable& table,
                                              spectral::Illuminant illuminant) {
    const std::size_t nw = table.wavelengths_nm.size();
    std::vector<std::array<double, 3>> weights(nw);
    if (table.metadata.achromatic || nw == 1) {
        const spectral::Xyz white = spectral::WhitePoint(illuminant);
        for (auto& w : weights) {
            w = {white.x / double(nw), white.y / double(nw), white.z / double(nw)};
        }
        return weights;
    }
    const spectral::SpectralColourMatrix m = spectral::SpectralToXyzMatrix(
        spectral::SpectralSampling::FromWavelengths(
            table.wavelengths_nm, std::min(spectral::kVisibleMinNm, table.wavelengths_nm.front()),
            std::max(spectral::kVisibleMaxNm, table.wavelengths_nm.back())),
        illuminant);
    for (std::size_t w = 0; w < nw; ++w) weights[w] = {m(0, w), m(1, w), m(2, w)};
    return weights;
}

std::string Head(const std::string& material_name, double thickness_mm,
                 const std::string& comment) {
    std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    if (!comment.empty()) {
        // XML comments may not hold "--".
        std::string c = comment;
        for (std::size_t p; (p = c.find("--")) != std::string::npos;) c.replace(p, 2, "- -");
        out += "<!-- " + c + " -->\n";
    }
    out +=
        "<WindowElement xmlns=\"http://windows.lbl.gov\" "
        "xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
        "xsi:schemaLocation=\"http://windows.lbl.gov/BSDF-v1.4.xsd\">\n"
        "<WindowElementType>System</WindowElementType>\n<FileType>BSDF</FileType>\n"
        "<Optical>\n<Layer>\n\t<Material>\n";
    out += fmt::format("\t\t<Name>{}</Name>\n", XmlEscape(material_name));
    out += "\t\t<Manufacturer>microscatter</Manufacturer>\n\t\t<DeviceType>Other</DeviceType>\n";
    out += fmt::format("\t\t<Thickness unit=\"millimeter\">{:.9g}</Thickness>\n", thickness_mm);
    out += "\t</Material>\n\t<DataDefinition>\n";
    return out;
}

pugi::xml_node LoadLayer(pugi::xml_document& xml, std::string_view text, const std::string& origin,
                         const std::string& what) {
    auto bad = [&](const std::string& why) {
        return DataError(fmt::format("{}: not a {} (WINDOW XML): {}", origin, what, why));
    };
    const pugi::xml_parse_result parsed = xml.load_buffer(text.data(), text.size());
    if (!parsed) {
        throw bad(fmt::format("XML error at byte {}: {}", parsed.offset, parsed.description()));
    }
    const pugi::xml_node root = xml.document_element();
    if (std::string_view(root.name()) != "WindowElement") {
        throw bad(fmt::format("the root element is <{}>, not <WindowElement>", root.name()));
    }
    if (std::string_view(root.attribute("xmlns").value()) != "http://windows.lbl.gov") {
        throw bad("<WindowElement> lacks xmlns=\"http://windows.lbl.gov\"");
    }
    if (std::string_view(root.child_value("FileType")) != "BSDF") {
        throw bad(fmt::format("FileType is '{}', not BSDF", root.child_value("FileType")));
    }
    const pugi::xml_node layer = root.child("Optical").child("Layer");
    if (!layer) throw bad("no <Optical><Layer>");
    return layer;
}

}  // namespace microscatter::bsdf::window_xml
