// Export dispatch and format detection (export.h).
#include "microscatter/bsdf/export.h"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>

#include "microscatter/bsdf/merl.h"
#include "microscatter/bsdf/tabulated.h"
#include "microscatter/core/error.h"
#include "microscatter/core/strings.h"

namespace microscatter::bsdf {
namespace {

struct FormatName {
    ExportFormat format;
    const char* name;
};
constexpr FormatName kFormats[] = {
    {ExportFormat::kRadianceKlems, "radiance-klems"},
    {ExportFormat::kRadianceTtree, "radiance-ttree"},
    {ExportFormat::kRgl, "rgl"},
    {ExportFormat::kMerl, "merl"},
};

}  // namespace

ExportFormat ParseExportFormat(std::string_view name) {
    const std::string lower = ToLower(name);
    for (const FormatName& f : kFormats) {
        if (lower == f.name) return f.format;
    }
    throw InvalidArgument(
        fmt::format("unknown export format '{}': allowed {}", name, ExportFormatNames()));
}

std::string_view ExportFormatName(ExportFormat format) {
    for (const FormatName& f : kFormats) {
        if (f.format == format) return f.name;
    }
    return "?";
}

std::string ExportFormatNames() {
    std::string out;
    for (const FormatName& f : kFormats) out += (out.empty() ? "" : "|") + std::string(f.name);
    return out;
}

void CheckExport(const BsdfTable& summary, ExportFormat format, const ExportOptions& options) {
    switch (format) {
        case ExportFormat::kRadianceKlems:
            CheckKlemsExportable(summary, options.klems);
            return;
        case ExportFormat::kRadianceTtree:
            CheckTensorTreeExportable(summary, options.ttree);
            return;
        case ExportFormat::kRgl:
            CheckRglExportable(summary, options.rgl);
            return;
        case ExportFormat::kMerl:
            CheckMerlExportable(summary);
            return;
    }
}

namespace {

// The mean transmitted share of the slices from above: what a
// reflection-only format leaves out.
std::string TransmissionLeftOut(const BsdfTable& table) {
    double sum = 0.0;
    std::size_t count = 0;
    for (const Slice& s : table.slices) {
        if (s.incident.from_below) continue;
        sum += s.energy.transmitted();
        ++count;
    }
    const double mean = count > 0 ? sum / double(count) : 0.0;
    if (mean < 1e-6) return "";
    return fmt::format(
        "; front reflection only: the table's transmission (a mean {:.4f} of the incident light "
        "from above) is not in the file",
        mean);
}

}  // namespace

std::string ExportTable(const BsdfTable& table, ExportFormat format, const ExportOptions& options,
                        const std::string& path) {
    CheckExport(table, format, options);
    switch (format) {
        case ExportFormat::kRadianceKlems: {
            const KlemsDocument doc = MakeKlemsDocument(table, options.klems);
            WriteKlemsFile(path, doc);
            return fmt::format("{}: Radiance / WINDOW XML, {}, {} matrices", path, doc.basis_name,
                               doc.matrices.size());
        }
        case ExportFormat::kRadianceTtree: {
            const TensorTreeDocument doc =
                MakeTensorTreeDocument(TabulatedBsdf(table), options.ttree);
            WriteTensorTreeFile(path, doc);
            std::size_t leaves = 0;
            for (const TensorTreeBlock& b : doc.blocks) leaves += b.root.LeafCount();
            return fmt::format("{}: Radiance / WINDOW XML, TensorTree3, {} trees, {} leaves", path,
                               doc.blocks.size(), leaves);
        }
        case ExportFormat::kRgl: {
            WriteRglFile(path, TabulatedBsdf(table), options.rgl);
            return fmt::format("{}: RGL tensor file (Mitsuba 3 measured, pbrt-v4 measured){}", path,
                               TransmissionLeftOut(table));
        }
        case ExportFormat::kMerl: {
            const TabulatedBsdf bsdf(table);
            const MerlBrdf merl = MerlBrdf::FromTable(bsdf);
            MerlBrdf::EnergyCheck worst{0.0, 0.0, 0.0};
            for (const MerlBrdf::EnergyCheck& c : merl.CompareEnergy(bsdf)) {
                // Beyond 80° the format's grazing pairs fall in bins whose
                // centres lie below the horizon (see merl.md): not checked.
                if (c.theta_deg > 80.0) continue;
                if (std::abs(c.file - c.table) >= std::abs(worst.file - worst.table)) worst = c;
            }
            const double error = std::abs(worst.file - worst.table);
            if (error > options.merl_tolerance) {
                throw InvalidArgument(fmt::format(
                    "MERL export refused, nothing written to {}: at theta_i = {} deg the file "
                    "would reflect {:.4f} of the incident light (luminance) where the table "
                    "reflects {:.4f}, off by {:.4f} > the tolerance {}. The format folds the "
                    "azimuth assuming reciprocity (an open patch is not reciprocal near "
                    "grazing) and resamples a specular peak one table bin wide by bins far "
                    "finer than the table resolves. Export to radiance-klems instead (a run "
                    "with --incident-basis klems-full), run a periodic tile, or accept the "
                    "error with a larger --merl-tolerance",
                    path, worst.theta_deg, worst.file, worst.table, error, options.merl_tolerance));
            }
            merl.Write(path);
            return fmt::format(
                "{}: MERL binary (isotropic RGB front reflection); hemispherical reflectance "
                "within {:.4f} of the table's (luminance, fraction of the incident light; worst "
                "at theta_i = {} deg){}",
                path, error, worst.theta_deg, TransmissionLeftOut(table));
        }
    }
    return {};
}

std::string DetectBsdfFileFormat(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(fmt::format("cannot open '{}'", path));
    // The first 8 KB: magic bytes, or an XML document's IncidentDataStructure.
    std::string head(8192, '\0');
    in.read(head.data(), std::streamsize(head.size()));
    head.resize(std::size_t(in.gcount()));
    if (head.size() >= 4 && head.compare(0, 4, std::string_view("\x76\x2f\x31\x01", 4)) == 0) {
        return "bsdf";
    }
    if (LooksLikeRglFile(path)) return "rgl";
    if (head.size() >= 12) {
        int dims[3];
        std::memcpy(dims, head.data(), sizeof(dims));
        if (dims[0] == MerlBrdf::kThetaH && dims[1] == MerlBrdf::kThetaD &&
            dims[2] == MerlBrdf::kPhiD) {
            return "merl";
        }
    }
    const std::size_t p = head.find_first_not_of(" \t\r\n");
    if (p != std::string::npos && head[p] == '<') {
        // Klems matrices or tensor trees: the IncidentDataStructure says.
        return head.find("<IncidentDataStructure>TensorTree") != std::string::npos
                   ? "radiance-ttree"
                   : "radiance-klems";
    }
    return "";
}

std::string DescribeExportedFile(const std::string& path) {
    const std::string kind = DetectBsdfFileFormat(path);
    if (kind == "radiance-klems") return DescribeKlems(ReadKlemsFile(path));
    if (kind == "radiance-ttree") return DescribeTensorTree(ReadTensorTreeFile(path));
    if (kind == "merl") return MerlBrdf::Read(path).Describe();
    if (kind == "rgl") return RglFile::Read(path).Summary();
    throw DataError(fmt::format(
        "{}: neither a microscatter BSDF file (OpenEXR) nor an exported one (Radiance / WINDOW "
        "XML, RGL tensor file, MERL binary)",
        path));
}

}  // namespace microscatter::bsdf
