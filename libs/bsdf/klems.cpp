// Radiance / WINDOW XML Klems matrices (klems.h, docs/formats/radiance-klems.md).
#include "microscatter/bsdf/klems.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <fstream>
#include <limits>
#include <sstream>

#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "microscatter/core/strings.h"
#include "microscatter/spectral/spectrum.h"
#include "window_xml.h"

namespace microscatter::bsdf {
namespace {

using window_xml::BlockKind;
using window_xml::HasSide;
using window_xml::kBlocks;
using window_xml::SingleAzimuth;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Radiance src/common/bsdf_m.c abase_list: band lower edges and azimuth counts.
const std::array<KlemsAngleBasis, 3>& Bases() {
    static const std::array<KlemsAngleBasis, 3> kBases = {
        KlemsAngleBasis{"LBNL/Klems Full",
                        "full",
                        {0, 5, 15, 25, 35, 45, 55, 65, 75, 90},
                        {1, 8, 16, 20, 24, 24, 24, 16, 12}},
        KlemsAngleBasis{"LBNL/Klems Half",
                        "half",
                        {0, 6.5, 19.5, 32.5, 46.5, 61.5, 76.5, 90},
                        {1, 8, 12, 16, 20, 12, 4}},
        KlemsAngleBasis{"LBNL/Klems Quarter", "quarter", {0, 9, 27, 46, 66, 90}, {1, 8, 12, 12, 8}},
    };
    return kBases;
}

constexpr const char* kComponents[] = {"Visible", "CIE-X", "CIE-Z"};

bool SameAngle(double a_deg, double b_deg) {
    double d = std::fmod(std::abs(a_deg - b_deg), 360.0);
    d = std::min(d, 360.0 - d);
    return d < 1e-6;
}

// The table slice behind a basis patch's column: its incident index and the
// rotation about z (degrees) that takes the slice's bins to the column's
// frame. Radiance's incident vector of the patch is (−x, −y, ±z) of its
// centre: light from the centre's θ at azimuth φ + 180°. A slice at exactly
// that direction is taken as it is; failing that, for a single-azimuth
// (isotropic) side, the slice at that θ, rotated. npos where there is none.
struct Column {
    std::size_t index = std::string::npos;
    double rotation_deg = 0.0;
};
std::vector<Column> IncidentColumns(const BsdfTable& table, const KlemsAngleBasis& basis,
                                    bool from_below) {
    std::vector<Column> out(basis.size());
    double single_phi = 0.0;
    const bool isotropic = SingleAzimuth(table, from_below, &single_phi);
    for (std::size_t p = 0; p < basis.size(); ++p) {
        const double theta = basis.CentreTheta(p);
        const double phi = basis.CentrePhi(p) + 180.0;
        for (std::size_t k = 0; k < table.incident.size(); ++k) {
            const IncidentDirection& d = table.incident[k];
            if (d.from_below != from_below || std::abs(d.theta_deg - theta) > 1e-6) continue;
            // The polar patch has no azimuth.
            if (theta == 0.0 || SameAngle(d.phi_deg, phi)) {
                out[p] = {k, 0.0};
                break;
            }
            if (isotropic) out[p] = {k, phi - d.phi_deg};
        }
    }
    return out;
}

// "0,10,20,...": the θ of each band's centre, as --theta-i takes it.
std::string BandCentres(const KlemsAngleBasis& basis) {
    std::string out;
    for (std::size_t b = 0; b < basis.bands(); ++b) {
        const double mid = b == 0 ? 0.0 : 0.5 * (basis.theta_deg[b] + basis.theta_deg[b + 1]);
        out += fmt::format("{}{:g}", out.empty() ? "" : ",", mid);
    }
    return out;
}

std::vector<bool> SidesToExport(const BsdfTable& table, const KlemsExportOptions& options) {
    using Sides = KlemsExportOptions::Sides;
    std::vector<bool> sides;
    if (options.sides != Sides::kBack) sides.push_back(false);
    if (options.sides != Sides::kFront) sides.push_back(true);
    if (options.sides == Sides::kBoth) {
        sides.erase(std::remove_if(sides.begin(), sides.end(),
                                   [&](bool below) { return !HasSide(table, below); }),
                    sides.end());
    }
    return sides;
}

// Per bin of one hemisphere: the patches its area falls into and their shares.
struct BinShare {
    std::uint32_t patch;
    float share;
};
// rotation_deg: the bins' directions are rotated by it about z first.
std::vector<std::vector<BinShare>> BinPatchShares(const OutgoingGrid& grid,
                                                  const KlemsAngleBasis& basis, int subsamples,
                                                  double rotation_deg) {
    const int s = std::max(1, subsamples);
    const double c = std::cos(rotation_deg * kDeg), sn = std::sin(rotation_deg * kDeg);
    std::vector<std::vector<BinShare>> out(grid.bins_per_hemisphere());
    std::vector<int> counts(basis.size(), 0);
    for (int j = 0; j < grid.height; ++j) {
        for (int i = 0; i < grid.width; ++i) {
            std::fill(counts.begin(), counts.end(), 0);
            bool any_inside = false;
            for (int v = 0; v < s; ++v) {
                for (int u = 0; u < s; ++u) {
                    const double x = -1.0 + 2.0 * (i + (u + 0.5) / s) / grid.width;
                    const double y = 1.0 - 2.0 * (j + (v + 0.5) / s) / grid.height;
                    any_inside |= x * x + y * y < 1.0;
                    ++counts[basis.PatchOf(c * x - sn * y, sn * x + c * y)];
                }
            }
            if (!any_inside) continue;  // never hit
            auto& shares = out[std::size_t(j) * grid.width + i];
            for (std::size_t p = 0; p < counts.size(); ++p) {
                if (counts[p] > 0) {
                    shares.push_back({std::uint32_t(p), float(double(counts[p]) / (s * s))});
                }
            }
        }
    }
    return out;
}

[[noreturn]] void Bad(const std::string& origin, const std::string& what) {
    throw DataError(fmt::format("{}: not a Radiance Klems BSDF (WINDOW XML): {}", origin, what));
}

}  // namespace

std::size_t KlemsAngleBasis::size() const {
    std::size_t n = 0;
    for (int k : n_phi) n += std::size_t(k);
    return n;
}

std::size_t KlemsAngleBasis::BandOf(std::size_t patch) const {
    for (std::size_t b = 0; b < n_phi.size(); ++b) {
        if (patch < std::size_t(n_phi[b])) return b;
        patch -= std::size_t(n_phi[b]);
    }
    throw InvalidArgument(fmt::format("patch index beyond the {} patches of {}", size(), name));
}

std::size_t KlemsAngleBasis::PatchOf(double x, double y) const {
    const double r = std::min(1.0, std::hypot(x, y));
    const double pol = std::asin(r) / kDeg;
    double azi = std::atan2(y, x) / kDeg;
    if (azi < 0.0) azi += 360.0;
    std::size_t band = 0;
    while (band + 1 < n_phi.size() && theta_deg[band + 1] <= pol) ++band;
    std::size_t index = std::size_t(azi * n_phi[band] / 360.0 + 0.5);
    if (index >= std::size_t(n_phi[band])) index = 0;
    for (std::size_t b = 0; b < band; ++b) index += std::size_t(n_phi[b]);
    return index;
}

double KlemsAngleBasis::CentreTheta(std::size_t patch) const {
    const std::size_t b = BandOf(patch);
    return b == 0 ? 0.0 : 0.5 * (theta_deg[b] + theta_deg[b + 1]);
}

double KlemsAngleBasis::CentrePhi(std::size_t patch) const {
    std::size_t b = BandOf(patch);
    for (std::size_t k = 0; k < b; ++k) patch -= std::size_t(n_phi[k]);
    return 360.0 * double(patch) / n_phi[b];
}

double KlemsAngleBasis::ProjectedSolidAngle(std::size_t patch) const {
    const std::size_t b = BandOf(patch);
    const double c0 = std::cos(theta_deg[b] * kDeg), c1 = std::cos(theta_deg[b + 1] * kDeg);
    return kPi * (c0 * c0 - c1 * c1) / n_phi[b];
}

const KlemsAngleBasis& FindKlemsBasis(std::string_view name) {
    std::string lower = ToLower(name);
    if (lower.rfind("klems-", 0) == 0) lower = lower.substr(6);
    for (const KlemsAngleBasis& b : Bases()) {
        if (lower == b.key || lower == ToLower(b.name)) return b;
    }
    throw InvalidArgument(fmt::format(
        "unknown Klems basis '{}': allowed full (145 patches), half (73), quarter (41)", name));
}

KlemsExportOptions::Sides ParseKlemsSides(std::string_view name) {
    const std::string lower = ToLower(name);
    if (lower == "front") return KlemsExportOptions::Sides::kFront;
    if (lower == "back") return KlemsExportOptions::Sides::kBack;
    if (lower == "both") return KlemsExportOptions::Sides::kBoth;
    throw InvalidArgument(fmt::format(
        "--side '{}': allowed front (light from above, +z), back (from below), both", name));
}

const KlemsMatrix* KlemsDocument::Find(std::string_view direction,
                                       std::string_view component) const {
    for (const KlemsMatrix& m : matrices) {
        if (m.direction == direction && m.component == component) return &m;
    }
    return nullptr;
}

void CheckKlemsExportable(const BsdfTable& table, const KlemsExportOptions& options) {
    const KlemsAngleBasis& basis = FindKlemsBasis(options.basis);
    if (options.subsamples < 1 || options.subsamples > 64) {
        throw InvalidArgument(
            fmt::format("Klems export: subsamples {} outside [1, 64]", options.subsamples));
    }
    const std::vector<bool> sides = SidesToExport(table, options);
    if (sides.empty()) throw InvalidArgument("Klems export: the table has no incident directions");
    for (bool below : sides) {
        if (!HasSide(table, below)) {
            throw InvalidArgument(fmt::format(
                "Klems export: --side {} asks for light from {}, but the table has none; run "
                "bsdfgen run --incident-basis klems-{} --side {}",
                below ? "back" : "front", below ? "below" : "above", basis.key,
                below ? "below" : "above"));
        }
        const std::vector<Column> columns = IncidentColumns(table, basis, below);
        std::size_t missing = 0, first = std::string::npos;
        for (std::size_t p = 0; p < columns.size(); ++p) {
            if (columns[p].index == std::string::npos) {
                ++missing;
                if (first == std::string::npos) first = p;
            }
        }
        if (missing > 0) {
            throw InvalidArgument(fmt::format(
                "Klems export ({}): the table has no slice for {} of the {} incident patches "
                "from {} (the first: patch {}, light from theta {} deg, phi {} deg); a Klems "
                "matrix needs every patch: run bsdfgen run --incident-basis klems-{} --side {} "
                "(the same surface and options), or for an isotropic surface the band centres "
                "at one azimuth, --theta-i {} --phi-i 0 --side {}",
                basis.name, missing, basis.size(), below ? "below" : "above", first,
                basis.CentreTheta(first), std::fmod(basis.CentrePhi(first) + 180.0, 360.0),
                basis.key, below ? "below" : "above", BandCentres(basis),
                below ? "below" : "above"));
        }
    }
}

KlemsDocument MakeKlemsDocument(const BsdfTable& table, const KlemsExportOptions& options) {
    CheckKlemsExportable(table, options);
    table.Validate();
    const KlemsAngleBasis& basis = FindKlemsBasis(options.basis);
    const std::size_t n = basis.size();
    const std::size_t nw = table.wavelengths_nm.size();
    const std::size_t per_hemi = table.grid.bins_per_hemisphere();
    const double bin_area = table.grid.projected_solid_angle();

    // Y, X, Z per wavelength: the matrices' order (Visible, CIE-X, CIE-Z).
    std::vector<std::array<double, 3>> weights = window_xml::XyzWeights(table, options.illuminant);
    for (auto& w : weights) std::swap(w[0], w[1]);

    // Bin-to-patch shares per rotation (one for a table on the basis itself,
    // one per azimuth for a rotated single-azimuth table).
    std::deque<std::pair<double, std::vector<std::vector<BinShare>>>> shares_by_rotation;
    auto shares_for = [&](double rotation_deg) -> const std::vector<std::vector<BinShare>>& {
        for (const auto& [r, sh] : shares_by_rotation) {
            if (SameAngle(r, rotation_deg)) return sh;
        }
        shares_by_rotation.emplace_back(
            rotation_deg, BinPatchShares(table.grid, basis, options.subsamples, rotation_deg));
        return shares_by_rotation.back().second;
    };
    std::vector<double> omega(n);
    for (std::size_t p = 0; p < n; ++p) omega[p] = basis.ProjectedSolidAngle(p);

    KlemsDocument doc;
    doc.basis_name = basis.name;
    doc.material_name = table.metadata.geometry_source.empty() ? "microscatter BSDF"
                                                               : table.metadata.geometry_source;
    doc.thickness_mm = table.metadata.height_um * 1e-3;
    doc.comment = fmt::format(
        "{} export of {} ({}, material {}, mode {}); patch values: the table's bins integrated "
        "over each patch; XYZ under illuminant {}",
        table.metadata.generator, table.metadata.geometry_source, table.metadata.geometry_hash,
        table.metadata.material, ModeName(table.metadata.mode),
        spectral::IlluminantName(options.illuminant));

    for (bool below : SidesToExport(table, options)) {
        const std::vector<Column> columns = IncidentColumns(table, basis, below);
        for (const BlockKind& kind : kBlocks) {
            if (kind.from_below != below) continue;
            const std::size_t offset = kind.out_upper ? 0 : per_hemi;
            std::array<KlemsMatrix, 3> m;
            for (int c = 0; c < 3; ++c) {
                m[c].direction = kind.direction;
                m[c].component = kComponents[c];
                m[c].values.assign(n * n, 0.0);
            }
            for (std::size_t i = 0; i < n; ++i) {
                const auto& shares = shares_for(columns[i].rotation_deg);
                for (std::size_t w = 0; w < nw; ++w) {
                    const Slice& s = table.At(columns[i].index, w);
                    for (std::size_t b = 0; b < per_hemi; ++b) {
                        if (shares[b].empty()) continue;
                        const double energy =
                            s.Value(offset + b) * s.normalisation_factor * bin_area;
                        if (energy == 0.0) continue;
                        for (const BinShare& sh : shares[b]) {
                            const double e = energy * sh.share / omega[sh.patch];
                            for (int c = 0; c < 3; ++c) {
                                m[c].values[sh.patch * n + i] += weights[w][c] * e;
                            }
                        }
                    }
                }
            }
            // Radiance clamps negative values to 0; write none (round-off only).
            for (auto& matrix : m) {
                for (double& v : matrix.values) v = std::max(v, 0.0);
                doc.matrices.push_back(std::move(matrix));
            }
        }
    }
    return doc;
}

std::string KlemsXml(const KlemsDocument& doc) {
    const KlemsAngleBasis& basis = FindKlemsBasis(doc.basis_name);
    std::string out = window_xml::Head(doc.material_name, doc.thickness_mm, doc.comment);
    out += "\t\t<IncidentDataStructure>Columns</IncidentDataStructure>\n\t\t<AngleBasis>\n";
    out += fmt::format("\t\t\t<AngleBasisName>{}</AngleBasisName>\n", basis.name);
    for (std::size_t b = 0; b < basis.bands(); ++b) {
        const double mid = b == 0 ? 0.0 : 0.5 * (basis.theta_deg[b] + basis.theta_deg[b + 1]);
        out += fmt::format(
            "\t\t\t<AngleBasisBlock>\n\t\t\t\t<Theta>{:g}</Theta>\n\t\t\t\t<nPhis>{}</nPhis>\n"
            "\t\t\t\t<ThetaBounds>\n\t\t\t\t\t<LowerTheta>{:g}</LowerTheta>\n"
            "\t\t\t\t\t<UpperTheta>{:g}</UpperTheta>\n\t\t\t\t</ThetaBounds>\n"
            "\t\t\t</AngleBasisBlock>\n",
            mid, basis.n_phi[b], basis.theta_deg[b], basis.theta_deg[b + 1]);
    }
    out += "\t\t</AngleBasis>\n\t</DataDefinition>\n";
    const std::size_t n = basis.size();
    for (const KlemsMatrix& m : doc.matrices) {
        out += "\t<WavelengthData>\n\t\t<LayerNumber>System</LayerNumber>\n";
        out += fmt::format("\t\t<Wavelength unit=\"Integral\">{}</Wavelength>\n", m.component);
        out += "\t\t<SourceSpectrum>CIE Illuminant</SourceSpectrum>\n";
        out += fmt::format("\t\t<DetectorSpectrum>{}</DetectorSpectrum>\n",
                           m.component == "Visible"
                               ? "ASTM E308 1931 Y.dsp"
                               : fmt::format("ASTM E308 1931 {}.dsp", m.component.back()));
        out += "\t\t<WavelengthDataBlock>\n";
        out += fmt::format("\t\t\t<WavelengthDataDirection>{}</WavelengthDataDirection>\n",
                           m.direction);
        out += fmt::format(
            "\t\t\t<ColumnAngleBasis>{0}</ColumnAngleBasis>\n"
            "\t\t\t<RowAngleBasis>{0}</RowAngleBasis>\n",
            basis.name);
        out += "\t\t\t<ScatteringDataType>BTDF</ScatteringDataType>\n\t\t\t<ScatteringData>\n";
        for (std::size_t o = 0; o < n; ++o) {
            for (std::size_t i = 0; i < n; ++i) {
                out += fmt::format("{}{:.6e}", i == 0 ? "" : " ", m.values[o * n + i]);
            }
            out += "\n";
        }
        out += "\t\t\t</ScatteringData>\n\t\t</WavelengthDataBlock>\n\t</WavelengthData>\n";
    }
    return out + window_xml::kTail;
}

void WriteKlemsFile(const std::string& path, const KlemsDocument& document) {
    WriteFileAtomically(path, KlemsXml(document));
}

KlemsDocument ParseKlemsXml(std::string_view text, const std::string& origin) {
    pugi::xml_document xml;
    const pugi::xml_node layer = window_xml::LoadLayer(xml, text, origin, "Radiance Klems BSDF");
    const pugi::xml_node def = layer.child("DataDefinition");
    if (std::string_view(def.child_value("IncidentDataStructure")) != "Columns") {
        Bad(origin, fmt::format("IncidentDataStructure is '{}'; this reader takes Columns",
                                def.child_value("IncidentDataStructure")));
    }
    const std::string basis_name = def.child("AngleBasis").child_value("AngleBasisName");
    const KlemsAngleBasis* basis = nullptr;
    for (const KlemsAngleBasis& b : Bases()) {
        if (ToLower(b.name) == ToLower(basis_name)) basis = &b;
    }
    if (basis == nullptr) {
        Bad(origin, fmt::format("angle basis '{}' is not one Radiance defines (LBNL/Klems Full, "
                                "Half, Quarter)",
                                basis_name));
    }
    KlemsDocument doc;
    doc.basis_name = basis->name;
    doc.material_name = layer.child("Material").child_value("Name");
    doc.thickness_mm = std::atof(layer.child("Material").child_value("Thickness"));
    const std::size_t n = basis->size();
    int index = 0;
    for (pugi::xml_node wd = layer.child("WavelengthData"); wd;
         wd = wd.next_sibling("WavelengthData"), ++index) {
        const std::string component = wd.child_value("Wavelength");
        const pugi::xml_node block = wd.child("WavelengthDataBlock");
        const std::string where = fmt::format("WavelengthData {} ({})", index, component);
        if (!block) Bad(origin, where + ": no <WavelengthDataBlock>");
        const std::string direction = block.child_value("WavelengthDataDirection");
        if (!window_xml::KnownDirection(direction)) {
            Bad(origin, fmt::format("{}: WavelengthDataDirection '{}' is none of Reflection "
                                    "Front/Back, Transmission Front/Back",
                                    where, direction));
        }
        for (const char* field : {"ColumnAngleBasis", "RowAngleBasis"}) {
            if (ToLower(block.child_value(field)) != ToLower(basis->name)) {
                Bad(origin, fmt::format("{}: {} is '{}', not the declared basis '{}'", where, field,
                                        block.child_value(field), basis->name));
            }
        }
        KlemsMatrix m;
        m.direction = direction;
        m.component = component;
        m.values.reserve(n * n);
        std::istringstream data(block.child_value("ScatteringData"));
        std::string token;
        while (data >> token) {
            // Values are separated by blanks, optionally commas (bsdf_m.c).
            std::size_t start = 0;
            while (start < token.size()) {
                std::size_t comma = token.find(',', start);
                if (comma == std::string::npos) comma = token.size();
                if (comma > start) {
                    const std::string item = token.substr(start, comma - start);
                    char* end = nullptr;
                    const double v = std::strtod(item.c_str(), &end);
                    if (end == item.c_str() || *end != '\0' || !std::isfinite(v) || v < 0.0) {
                        Bad(origin, fmt::format("{} {}: value {} is '{}', not a finite number "
                                                "≥ 0",
                                                where, direction, m.values.size(), item));
                    }
                    if (m.values.size() == n * n) {
                        Bad(origin, fmt::format("{} {}: more than the {} × {} values of {}", where,
                                                direction, n, n, basis->name));
                    }
                    m.values.push_back(v);
                }
                start = comma + 1;
            }
        }
        if (m.values.size() != n * n) {
            Bad(origin, fmt::format("{} {}: {} ScatteringData values, {} × {} = {} expected", where,
                                    direction, m.values.size(), n, n, n * n));
        }
        doc.matrices.push_back(std::move(m));
    }
    if (doc.matrices.empty()) Bad(origin, "no <WavelengthData> blocks");
    if (std::none_of(doc.matrices.begin(), doc.matrices.end(),
                     [](const KlemsMatrix& m) { return m.component == "Visible"; })) {
        Bad(origin, "no Visible block (Radiance reads Visible, CIE-X and CIE-Z only)");
    }
    return doc;
}

KlemsDocument ReadKlemsFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(fmt::format("cannot open '{}'", path));
    std::ostringstream buffer;
    buffer << in.rdbuf();
    if (!in && !in.eof()) throw IoError(fmt::format("cannot read '{}'", path));
    return ParseKlemsXml(buffer.str(), path);
}

double KlemsHemispherical(const KlemsDocument& document, const KlemsMatrix& matrix,
                          std::size_t incident_patch) {
    const KlemsAngleBasis& basis = FindKlemsBasis(document.basis_name);
    const std::size_t n = basis.size();
    double sum = 0.0;
    for (std::size_t o = 0; o < n; ++o) {
        sum += matrix.values[o * n + incident_patch] * basis.ProjectedSolidAngle(o);
    }
    return sum;
}

std::string DescribeKlems(const KlemsDocument& doc) {
    const KlemsAngleBasis& basis = FindKlemsBasis(doc.basis_name);
    const std::size_t n = basis.size();
    std::string out = fmt::format(
        "Radiance / WINDOW XML BSDF: {} ({} patches), material '{}', thickness {:g} mm\n",
        basis.name, n, doc.material_name, doc.thickness_mm);
    // Patch reflected through the pole: the reverse direction's index.
    std::vector<std::size_t> opposite(n);
    for (std::size_t p = 0; p < n; ++p) {
        const double t = basis.CentreTheta(p) * kDeg, f = (basis.CentrePhi(p) + 180.0) * kDeg;
        opposite[p] = basis.PatchOf(std::sin(t) * std::cos(f), std::sin(t) * std::sin(f));
    }
    for (const BlockKind& kind : kBlocks) {
        const KlemsMatrix* m = doc.Find(kind.direction, "Visible");
        if (m == nullptr) continue;
        double lo = std::numeric_limits<double>::infinity(), hi = 0.0, mean = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            const double h = KlemsHemispherical(doc, *m, i);
            lo = std::min(lo, h);
            hi = std::max(hi, h);
            mean += h / double(n);
        }
        out += fmt::format(
            "  {:<19} (light from {}): hemispherical Y min {:.4f} mean {:.4f} "
            "max {:.4f}{}{}\n",
            kind.direction, kind.from_below ? "-Z" : "+Z", lo, mean, hi,
            doc.Find(kind.direction, "CIE-X") && doc.Find(kind.direction, "CIE-Z")
                ? ", colour (CIE-X, CIE-Z)"
                : "",
            hi > 1.01 ? "  [exceeds 1: Radiance's loader refuses it]" : "");
        // checkBSDF's reciprocity: value(i → o) against the reverse query,
        // whose incident patch is o's opposite and outgoing patch i's; for
        // transmission the reverse lies in the other transmission matrix.
        const KlemsMatrix* reverse = m;
        if (std::string_view(kind.direction).rfind("Transmission", 0) == 0) {
            reverse =
                doc.Find(kind.from_below ? "Transmission Back" : "Transmission Front", "Visible");
        }
        if (reverse == nullptr) continue;
        double rmin = std::numeric_limits<double>::infinity(), rmax = 0.0, rsum = 0.0;
        std::size_t count = 0;
        for (std::size_t i = 0; i < n; ++i) {
            for (std::size_t o = 0; o < n; ++o) {
                const double fwd = m->values[o * n + i];
                const double rev = reverse->values[opposite[i] * n + opposite[o]];
                if (fwd <= 1e-4 || rev <= 1e-4) continue;
                const double d = std::abs(fwd - rev) / std::max(fwd, rev);
                rmin = std::min(rmin, d);
                rmax = std::max(rmax, d);
                rsum += d;
                ++count;
            }
        }
        if (count > 0) {
            out += fmt::format(
                "  {:<19} reciprocity error (checkBSDF): min {:.1f} % mean {:.1f} "
                "% max {:.1f} % over {} pairs\n",
                "", 100.0 * rmin, 100.0 * rsum / double(count), 100.0 * rmax, count);
        }
    }
    return out;
}

}  // namespace microscatter::bsdf
