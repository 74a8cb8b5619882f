// Radiance tensor trees, TensorTree3 (ttree.h, docs/formats/radiance-ttree.md).
#include "microscatter/bsdf/ttree.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "displaced.h"
#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "microscatter/core/strings.h"
#include "microscatter/spectral/spectrum.h"
#include "window_xml.h"

namespace microscatter::bsdf {
namespace {

constexpr double kPi = 3.14159265358979323846;
// bsdf_t.c's FTINY: the incident coordinate stays just below 0.5.
constexpr double kTiny = 1e-6;

using window_xml::BlockKind;
using window_xml::HasSide;
using window_xml::kBlocks;

[[noreturn]] void Bad(const std::string& origin, const std::string& what) {
    throw DataError(
        fmt::format("{}: not a Radiance tensor-tree BSDF (WINDOW XML): {}", origin, what));
}

// Incident directions with θ > 0 at more than one azimuth on a side.
bool SeveralAzimuths(const BsdfTable& table, bool from_below) {
    const bool any =
        std::any_of(table.incident.begin(), table.incident.end(), [&](const IncidentDirection& d) {
            return d.from_below == from_below && d.theta_deg > 0.0;
        });
    return any && !window_xml::SingleAzimuth(table, from_below);
}

std::vector<bool> Sides(const BsdfTable& table, KlemsExportOptions::Sides sides) {
    std::vector<bool> out;
    if (sides != KlemsExportOptions::Sides::kBack && HasSide(table, false)) out.push_back(false);
    if (sides != KlemsExportOptions::Sides::kFront && HasSide(table, true)) out.push_back(true);
    return out;
}

// Bottom-up reduction of a full grid (2^g per dimension, dimension 0 the
// slowest) over the cube at `origin` of side 2^level cells.
TensorTreeNode Reduce(const std::vector<float>& grid, int g, int level,
                      const std::array<int, 3>& origin, double error, double floor) {
    const int n = 1 << g;
    if (level == 0) {
        TensorTreeNode leaf;
        leaf.values = {grid[(std::size_t(origin[0]) * n + origin[1]) * n + origin[2]]};
        return leaf;
    }
    TensorTreeNode node;
    node.log2 = -1;
    const int half = 1 << (level - 1);
    bool mergeable = true;
    for (int c = 0; c < 8; ++c) {
        // Child index bit i: the upper half along dimension i.
        const std::array<int, 3> o{origin[0] + ((c & 1) ? half : 0),
                                   origin[1] + ((c & 2) ? half : 0),
                                   origin[2] + ((c & 4) ? half : 0)};
        node.children.push_back(Reduce(grid, g, level - 1, o, error, floor));
        mergeable &= !node.children.back().branch();
    }
    if (!mergeable) return node;
    double mean = 0.0;
    for (const TensorTreeNode& c : node.children) mean += c.values[0] / 8.0;
    const double bound = error * std::max(std::abs(mean), floor);
    for (const TensorTreeNode& c : node.children) {
        if (std::abs(c.values[0] - mean) > bound) return node;
    }
    TensorTreeNode leaf;
    leaf.values = {float(mean)};
    return leaf;
}

void WriteNode(const TensorTreeNode& node, int depth, std::string& out) {
    const std::string indent(std::size_t(depth), ' ');
    if (node.branch()) {
        out += indent + "{\n";
        for (const TensorTreeNode& c : node.children) WriteNode(c, depth + 1, out);
        out += indent + "}\n";
        return;
    }
    out += indent + "{";
    for (float v : node.values) out += fmt::format(" {:.6e}", v);
    out += " }\n";
}

// bsdf_t.c load_tree_data: "{" then either 8 children or 8^k values, "}".
TensorTreeNode ParseNode(std::string_view text, std::size_t& p, const std::string& origin,
                         int depth) {
    auto skip = [&] {
        while (p < text.size() &&
               (std::isspace(static_cast<unsigned char>(text[p])) || text[p] == ','))
            ++p;
    };
    skip();
    if (p >= text.size() || text[p] != '{')
        Bad(origin, fmt::format("missing '{{' at byte {} of the tree", p));
    if (depth > 32) Bad(origin, "tree deeper than 32 levels");
    ++p;
    skip();
    TensorTreeNode node;
    if (p < text.size() && text[p] == '{') {
        node.log2 = -1;
        for (int c = 0; c < 8; ++c) node.children.push_back(ParseNode(text, p, origin, depth + 1));
    } else {
        while (p < text.size() && text[p] != '}') {
            std::size_t end = p;
            while (end < text.size() && !std::isspace(static_cast<unsigned char>(text[end])) &&
                   text[end] != ',' && text[end] != '}')
                ++end;
            const std::string item(text.substr(p, end - p));
            char* stop = nullptr;
            const double v = std::strtod(item.c_str(), &stop);
            if (stop == item.c_str() || *stop != '\0' || !std::isfinite(v)) {
                Bad(origin, fmt::format("tree value '{}' at byte {} is not a number", item, p));
            }
            node.values.push_back(float(std::max(0.0, v)));  // negative: 0, as the loader
            p = end;
            skip();
        }
        int g = 0;
        while ((std::size_t(1) << (3 * g)) < node.values.size() && g < 10) ++g;
        if ((std::size_t(1) << (3 * g)) != node.values.size()) {
            Bad(origin, fmt::format("a leaf of {} values at byte {}: the count must be a power of "
                                    "8 (a 2^k grid in 3 dimensions)",
                                    node.values.size(), p));
        }
        node.log2 = g;
    }
    skip();
    if (p >= text.size() || text[p] != '}')
        Bad(origin, fmt::format("missing '}}' at byte {} of the tree", p));
    ++p;
    return node;
}

// Radiance's grid position of a pair (SDqueryTre, rank 3).
std::array<double, 3> GridPosition(const Direction& in, const Direction& out) {
    const double spin = -std::atan2(-in.y, -in.x);
    const double c = std::cos(spin), s = std::sin(spin);
    const double rx = c * out.x - s * out.y, ry = s * out.x + c * out.y;
    const auto sq = DiskToSquare(rx, ry);
    return {(0.5 - kTiny) - 0.5 * std::sqrt(in.x * in.x + in.y * in.y), sq[0], sq[1]};
}

}  // namespace

double TensorTreeNode::Lookup(const std::array<double, 3>& pos) const {
    const TensorTreeNode* node = this;
    std::array<double, 3> p = pos;
    while (node->branch()) {
        int n = 0;
        for (int i = 0; i < 3; ++i) {
            p[i] *= 2.0;
            const int t = p[i] >= 1.0;
            n |= t << i;
            p[i] -= t;
        }
        node = &node->children[std::size_t(n)];
    }
    if (node->log2 == 0) return node->values[0];
    const int res = 1 << node->log2;
    std::size_t index = 0;
    for (int i = 0; i < 3; ++i) {
        index = index * std::size_t(res) + std::size_t(std::clamp(int(res * p[i]), 0, res - 1));
    }
    return node->values[index];
}

std::size_t TensorTreeNode::LeafCount() const {
    if (!branch()) return values.size();
    std::size_t n = 0;
    for (const TensorTreeNode& c : children) n += c.LeafCount();
    return n;
}

const TensorTreeBlock* TensorTreeDocument::Find(std::string_view direction,
                                                std::string_view component) const {
    for (const TensorTreeBlock& b : blocks) {
        if (b.direction == direction && b.component == component) return &b;
    }
    return nullptr;
}

void TensorTreeOptions::Validate() const {
    if (log2_resolution < 2 || log2_resolution > 8) {
        throw InvalidArgument(fmt::format(
            "tensor tree: resolution 2^{} outside 2^2 .. 2^8 per dimension", log2_resolution));
    }
    if (!(tree_error >= 0.0) || !(tolerance > 0.0)) {
        throw InvalidArgument(
            fmt::format("tensor tree: --tree-error {} must be >= 0 and the tolerance {} > 0",
                        tree_error, tolerance));
    }
}

std::array<double, 2> SquareToDisk(double u, double v) {
    const double a = 2.0 * u - 1.0, b = 2.0 * v - 1.0;
    double r = 0.0, phi = 0.0;
    if (a > -b) {
        if (a > b) {
            r = a;
            phi = kPi / 4 * (b / a);
        } else {
            r = b;
            phi = kPi / 4 * (2.0 - a / b);
        }
    } else if (a < b) {
        r = -a;
        phi = kPi / 4 * (4.0 + b / a);
    } else {
        r = -b;
        phi = b != 0.0 ? kPi / 4 * (6.0 - a / b) : 0.0;
    }
    return {r * std::cos(phi), r * std::sin(phi)};
}

std::array<double, 2> DiskToSquare(double x, double y) {
    const double r = std::sqrt(x * x + y * y);
    double phi = std::atan2(y, x);
    if (phi < -kPi / 4) phi += 2 * kPi;
    double a = 0.0, b = 0.0;
    if (phi < kPi / 4) {
        a = r;
        b = phi * a / (kPi / 4);
    } else if (phi < 3 * kPi / 4) {
        b = r;
        a = -(phi - kPi / 2) * b / (kPi / 4);
    } else if (phi < 5 * kPi / 4) {
        a = -r;
        b = (phi - kPi) * a / (kPi / 4);
    } else {
        b = -r;
        a = -(phi - 3 * kPi / 2) * b / (kPi / 4);
    }
    return {std::clamp(0.5 * a + 0.5, 0.0, 1.0 - 1e-12),
            std::clamp(0.5 * b + 0.5, 0.0, 1.0 - 1e-12)};
}

void CheckTensorTreeExportable(const BsdfTable& table, const TensorTreeOptions& options) {
    options.Validate();
    const std::vector<bool> sides = Sides(table, options.sides);
    if (sides.empty()) {
        throw InvalidArgument(
            "tensor-tree export: the table has no incident direction on the "
            "side asked for (--side)");
    }
    for (bool below : sides) {
        if (SeveralAzimuths(table, below)) {
            throw InvalidArgument(fmt::format(
                "tensor-tree export: the table's incident directions from {} lie at several "
                "azimuths; an isotropic tree (TensorTree3) takes a table at one azimuth "
                "(bsdfgen run --theta-i 0,5,...,85 --phi-i 0, an isotropic surface); "
                "anisotropic trees (TensorTree4) are not written: export radiance-klems instead",
                below ? "below" : "above"));
        }
    }
}

TensorTreeDocument MakeTensorTreeDocument(const TabulatedBsdf& bsdf,
                                          const TensorTreeOptions& options) {
    const BsdfTable& table = bsdf.table();
    CheckTensorTreeExportable(table, options);
    const std::size_t nw = table.wavelengths_nm.size();
    const std::vector<std::array<double, 3>> weights =
        window_xml::XyzWeights(table, options.illuminant);
    const spectral::Xyz white = spectral::WhitePoint(options.illuminant);
    const double white_den = white.x + 15 * white.y + 3 * white.z;
    const double white_u = 4 * white.x / white_den, white_v = 9 * white.y / white_den;

    TensorTreeDocument doc;
    doc.material_name = table.metadata.geometry_source.empty() ? "microscatter BSDF"
                                                               : table.metadata.geometry_source;
    doc.thickness_mm = table.metadata.height_um * 1e-3;
    doc.comment = fmt::format(
        "{} export of {} ({}, material {}, mode {}); TensorTree3, 2^{} per dimension reduced "
        "to a relative error {}; XYZ under illuminant {}",
        table.metadata.generator, table.metadata.geometry_source, table.metadata.geometry_hash,
        table.metadata.material, ModeName(table.metadata.mode), options.log2_resolution,
        options.tree_error, spectral::IlluminantName(options.illuminant));

    const int g = options.log2_resolution;
    const int n = 1 << g;
    const std::size_t cells = std::size_t(n) * n * n;
    for (bool below : Sides(table, options.sides)) {
        const DisplacedEval eval(bsdf, below);
        const double side = below ? -1.0 : 1.0;
        for (const BlockKind& kind : kBlocks) {
            if (kind.from_below != below) continue;
            std::vector<float> y(cells), u(cells), v(cells);
            // Incident rows a < n/2: |in_xy| = 1 − 2·pos0 over the row, two
            // samples; outgoing cells: 2 × 2 samples through the map. Rows
            // above n/2 are never looked up: copies of the last one (they
            // merge away).
            tbb::parallel_for(0, n / 2, [&](int a) {
                std::vector<double> f(nw);
                for (int b = 0; b < n; ++b) {
                    for (int c = 0; c < n; ++c) {
                        std::array<double, 3> xyz{};
                        int count = 0;
                        for (int si = 0; si < 2; ++si) {
                            const double pos0 = (a + (si + 0.5) / 2) / n;
                            const double s = std::min(1.0, 1.0 - 2.0 * pos0);
                            // Canonical frame: −in_xy along +x, so no spin.
                            const Direction in{-s, 0.0, side * std::sqrt(1.0 - s * s)};
                            for (int so = 0; so < 4; ++so) {
                                const auto d = SquareToDisk((b + (so % 2 + 0.5) / 2) / n,
                                                            (c + (so / 2 + 0.5) / 2) / n);
                                const double z2 = 1.0 - d[0] * d[0] - d[1] * d[1];
                                if (z2 <= 0.0) continue;
                                const Direction out{d[0], d[1],
                                                    (kind.out_upper ? 1.0 : -1.0) * std::sqrt(z2)};
                                for (std::size_t w = 0; w < nw; ++w) {
                                    const double value = eval(in, out, table.wavelengths_nm[w]);
                                    for (int k = 0; k < 3; ++k) xyz[k] += weights[w][k] * value;
                                }
                                ++count;
                            }
                        }
                        if (count > 0) {
                            for (double& x : xyz) x /= count;
                        }
                        const std::size_t index = (std::size_t(a) * n + b) * n + c;
                        const double den = xyz[0] + 15 * xyz[1] + 3 * xyz[2];
                        y[index] = float(std::max(0.0, xyz[1]));
                        u[index] = float(den > 1e-12 ? 4 * xyz[0] / den : white_u);
                        v[index] = float(den > 1e-12 ? 9 * xyz[1] / den : white_v);
                    }
                }
            });
            // Each row's hemispherical sum to the table's energy at its θ
            // (linear in θ between the slices): the table's bins hold the
            // energy exactly, TabulatedBsdf's bilinear reconstruction loses
            // some of it near the rim (up to 4 % at oblique incidence).
            std::vector<std::pair<double, double>> energy;  // θ, Y
            for (std::size_t k = 0; k < table.incident.size(); ++k) {
                const IncidentDirection& d = table.incident[k];
                if (d.from_below != below) continue;
                double e = 0.0;
                for (std::size_t w = 0; w < nw; ++w) {
                    const Slice& sl = table.At(k, w);
                    const bool reflected = kind.out_upper != below;
                    e += weights[w][1] * sl.normalisation_factor *
                         (reflected ? sl.energy.reflected() : sl.energy.transmitted());
                }
                energy.emplace_back(d.theta_deg, e);
            }
            std::sort(energy.begin(), energy.end());
            for (int a = 0; a < n / 2; ++a) {
                const double s = 1.0 - 2.0 * (a + 0.5) / n;
                const double theta = std::asin(std::clamp(s, 0.0, 1.0)) * 180.0 / kPi;
                double target = energy.front().second;
                for (std::size_t k = 0; k + 1 < energy.size(); ++k) {
                    if (theta < energy[k].first) break;
                    const double span = energy[k + 1].first - energy[k].first;
                    const double t =
                        span > 0.0 ? std::min(1.0, (theta - energy[k].first) / span) : 1.0;
                    target = energy[k].second + t * (energy[k + 1].second - energy[k].second);
                }
                double sum = 0.0;
                for (int bc = 0; bc < n * n; ++bc) sum += y[std::size_t(a) * n * n + bc];
                sum *= kPi / (double(n) * n);
                if (sum > 0.0 && target > 0.0) {
                    for (int bc = 0; bc < n * n; ++bc) {
                        y[std::size_t(a) * n * n + bc] *= float(target / sum);
                    }
                }
            }
            for (int a = n / 2; a < n; ++a) {
                for (auto* grid : {&y, &u, &v}) {
                    std::copy_n(grid->begin() + std::ptrdiff_t(n / 2 - 1) * n * n, n * n,
                                grid->begin() + std::ptrdiff_t(a) * n * n);
                }
            }
            const double y_max = *std::max_element(y.begin(), y.end());
            const char* names[] = {"Visible", "CIE-u", "CIE-v"};
            const std::vector<float>* grids[] = {&y, &u, &v};
            for (int k = 0; k < 3; ++k) {
                TensorTreeBlock block;
                block.direction = kind.direction;
                block.component = names[k];
                block.root = Reduce(*grids[k], g, g, {0, 0, 0}, options.tree_error,
                                    k == 0 ? 1e-3 * y_max : 1e-3);
                doc.blocks.push_back(std::move(block));
            }
        }
    }
    // The energy check: the tree's hemispherical sum against each slice's.
    for (std::size_t k = 0; k < table.incident.size(); ++k) {
        const IncidentDirection& d = table.incident[k];
        if (d.theta_deg > 80.0) continue;
        for (const BlockKind& kind : kBlocks) {
            if (kind.from_below != d.from_below) continue;
            const TensorTreeBlock* block = doc.Find(kind.direction, "Visible");
            if (block == nullptr) continue;
            double want = 0.0;
            for (std::size_t w = 0; w < nw; ++w) {
                const Slice& s = table.At(k, w);
                const bool reflected = kind.out_upper != d.from_below;
                want += weights[w][1] * s.normalisation_factor *
                        (reflected ? s.energy.reflected() : s.energy.transmitted());
            }
            const double got = TensorTreeHemispherical(*block, d.theta_deg, n);
            if (std::abs(got - want) > options.tolerance) {
                // The tree's incident rows are uniform in sin θ.
                const double pos0 = (0.5 - kTiny) - 0.5 * std::sin(d.theta_deg * kPi / 180.0);
                const int row = int(pos0 * n);
                auto theta_at = [&](double p0) {
                    return std::asin(std::clamp(1.0 - 2.0 * p0, 0.0, 1.0)) * 180.0 / kPi;
                };
                throw InvalidArgument(fmt::format(
                    "tensor-tree export refused, nothing written: {} at theta_i = {} deg sums "
                    "to {:.4f} of the incident light (Y) where the table holds {:.4f}, off by "
                    "more than {}. The tree's incident row there spans {:.1f}-{:.1f} deg (rows "
                    "are uniform in sin theta), across which the table's energy changes; a "
                    "finer tree (--tree-resolution {}) narrows the rows, or export "
                    "radiance-klems",
                    kind.direction, d.theta_deg, got, want, options.tolerance,
                    theta_at(double(row + 1) / n), theta_at(double(row) / n),
                    options.log2_resolution + 1));
            }
        }
    }
    return doc;
}

double TensorTreeEval(const TensorTreeBlock& block, const Direction& in_vec,
                      const Direction& out_vec) {
    return block.root.Lookup(GridPosition(in_vec, out_vec));
}

double TensorTreeHemispherical(const TensorTreeBlock& block, double theta_deg, int resolution) {
    const double s = std::sin(theta_deg * kPi / 180.0);
    const double pos0 = (0.5 - kTiny) - 0.5 * s;
    double sum = 0.0;
    for (int b = 0; b < resolution; ++b) {
        for (int c = 0; c < resolution; ++c) {
            sum += block.root.Lookup({pos0, (b + 0.5) / resolution, (c + 0.5) / resolution});
        }
    }
    // The map preserves area: each cell is π/resolution² of projected solid angle.
    return sum * kPi / (double(resolution) * resolution);
}

std::string TensorTreeXml(const TensorTreeDocument& doc) {
    std::string out = window_xml::Head(doc.material_name, doc.thickness_mm, doc.comment);
    out += "\t\t<IncidentDataStructure>TensorTree3</IncidentDataStructure>\n\t</DataDefinition>\n";
    for (const TensorTreeBlock& b : doc.blocks) {
        out += "\t<WavelengthData>\n\t\t<LayerNumber>System</LayerNumber>\n";
        out += fmt::format("\t\t<Wavelength unit=\"Integral\">{}</Wavelength>\n", b.component);
        out += "\t\t<SourceSpectrum>CIE Illuminant</SourceSpectrum>\n\t\t<WavelengthDataBlock>\n";
        out += fmt::format("\t\t\t<WavelengthDataDirection>{}</WavelengthDataDirection>\n",
                           b.direction);
        out +=
            "\t\t\t<AngleBasis>LBNL/Shirley-Chiu</AngleBasis>\n"
            "\t\t\t<ScatteringDataType>BTDF</ScatteringDataType>\n\t\t\t<ScatteringData>\n";
        WriteNode(b.root, 0, out);
        out += "\t\t\t</ScatteringData>\n\t\t</WavelengthDataBlock>\n\t</WavelengthData>\n";
    }
    return out + window_xml::kTail;
}

void WriteTensorTreeFile(const std::string& path, const TensorTreeDocument& document) {
    WriteFileAtomically(path, TensorTreeXml(document));
}

TensorTreeDocument ParseTensorTreeXml(std::string_view text, const std::string& origin) {
    pugi::xml_document xml;
    const pugi::xml_node layer =
        window_xml::LoadLayer(xml, text, origin, "Radiance tensor-tree BSDF");
    const std::string structure =
        layer.child("DataDefinition").child_value("IncidentDataStructure");
    if (structure != "TensorTree3") {
        Bad(origin,
            fmt::format("IncidentDataStructure is '{}'; this reader takes TensorTree3", structure));
    }
    TensorTreeDocument doc;
    doc.material_name = layer.child("Material").child_value("Name");
    doc.thickness_mm = std::atof(layer.child("Material").child_value("Thickness"));
    for (pugi::xml_node wd = layer.child("WavelengthData"); wd;
         wd = wd.next_sibling("WavelengthData")) {
        const std::string component = wd.child_value("Wavelength");
        if (component != "Visible" && component != "CIE-u" && component != "CIE-v") continue;
        for (pugi::xml_node block = wd.child("WavelengthDataBlock"); block;
             block = block.next_sibling("WavelengthDataBlock")) {
            TensorTreeBlock b;
            b.component = component;
            b.direction = block.child_value("WavelengthDataDirection");
            if (!window_xml::KnownDirection(b.direction)) {
                Bad(origin, fmt::format("WavelengthDataDirection '{}' is none of Reflection "
                                        "Front/Back, Transmission Front/Back",
                                        b.direction));
            }
            if (std::string_view(block.child_value("AngleBasis")) != "LBNL/Shirley-Chiu") {
                Bad(origin, fmt::format("{} {}: AngleBasis '{}', not LBNL/Shirley-Chiu", component,
                                        b.direction, block.child_value("AngleBasis")));
            }
            const std::string_view data = block.child_value("ScatteringData");
            std::size_t p = 0;
            b.root = ParseNode(data, p, origin, 0);
            while (p < data.size() && std::isspace(static_cast<unsigned char>(data[p]))) ++p;
            if (p != data.size()) {
                Bad(origin,
                    fmt::format("{} {}: characters after the tree", component, b.direction));
            }
            doc.blocks.push_back(std::move(b));
        }
    }
    if (doc.Find("Reflection Back", "Visible") == nullptr &&
        std::none_of(doc.blocks.begin(), doc.blocks.end(),
                     [](const TensorTreeBlock& b) { return b.component == "Visible"; })) {
        Bad(origin, "no Visible tree");
    }
    return doc;
}

TensorTreeDocument ReadTensorTreeFile(const std::string& path) {
    return ParseTensorTreeXml(ReadFileToString(path), path);
}

std::string DescribeTensorTree(const TensorTreeDocument& doc) {
    std::string out = fmt::format(
        "Radiance / WINDOW XML BSDF: TensorTree3 (isotropic, LBNL/Shirley-Chiu), material '{}', "
        "thickness {:g} mm\n",
        doc.material_name, doc.thickness_mm);
    for (const TensorTreeBlock& b : doc.blocks) {
        if (b.component != "Visible") continue;
        out += fmt::format("  {:<19} {} leaves; hemispherical Y at theta_i 0/30/60/80 deg:",
                           b.direction, b.root.LeafCount());
        for (double t : {0.0, 30.0, 60.0, 80.0}) {
            out += fmt::format(" {:.4f}", TensorTreeHemispherical(b, t, 128));
        }
        out += "\n";
    }
    return out;
}

}  // namespace microscatter::bsdf
