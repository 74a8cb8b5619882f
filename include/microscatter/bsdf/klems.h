// Radiance / LBNL WINDOW XML BSDF matrices on a Klems angle basis
// (docs/formats/radiance-klems.md): the writer that turns a BsdfTable into
// the file Radiance's `BSDF` material, WINDOW, genBSDF's peers and
// dctimestep load, and a reader that repeats the checks of Radiance's loader
// (src/common/bsdf.c, bsdf_m.c) so that a round trip proves the file loads.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "microscatter/bsdf/directions.h"
#include "microscatter/bsdf/table.h"
#include "microscatter/spectral/colour.h"

namespace microscatter::bsdf {

// A Klems angle basis as Radiance's bsdf_m.c defines it: θ bands with lower
// edges theta_deg[b] (the last entry is 90) and n_phi[b] azimuthal patches
// each; patch k of a band is centred at azimuth 360k/n_phi and spans
// ±180/n_phi around it. Patches are numbered band by band from the pole.
struct KlemsAngleBasis {
    std::string name;  // "LBNL/Klems Full", "LBNL/Klems Half", "LBNL/Klems Quarter"
    std::string key;   // "full", "half", "quarter"
    std::vector<double> theta_deg;
    std::vector<int> n_phi;

    std::size_t size() const;
    std::size_t bands() const { return n_phi.size(); }
    // Band and azimuth index of a patch.
    std::size_t BandOf(std::size_t patch) const;
    // The patch holding a direction of one hemisphere given by its direction
    // cosines (x, y) (bsdf_m.c fo_getndx; |(x, y)| ≥ 1 counts as the horizon).
    std::size_t PatchOf(double x, double y) const;
    // The patch's centre: mid-θ of its band (0 for the polar patch) and its
    // azimuth, in degrees.
    double CentreTheta(std::size_t patch) const;
    double CentrePhi(std::size_t patch) const;
    // Projected solid angle π(cos²θlo − cos²θhi)/n_phi (bsdf_m.c io_getohm);
    // the patches of a hemisphere sum to π.
    double ProjectedSolidAngle(std::size_t patch) const;
};

// "full", "half", "quarter" (also "klems-full", ... and Radiance's names,
// case-insensitive); InvalidArgument listing them otherwise.
const KlemsAngleBasis& FindKlemsBasis(std::string_view name);

// One ScatteringData block: `values[o·N + i]` (IncidentDataStructure
// Columns) is the BSDF in 1/sr from incident patch i to outgoing patch o.
struct KlemsMatrix {
    // Radiance's (WINDOW's) names: "Reflection Back" (light arriving from
    // +Z, reflected to +Z), "Transmission Back" (+Z → −Z), "Transmission
    // Front" (−Z → +Z), "Reflection Front" (−Z → −Z); Radiance's +Z is the
    // surface normal, our z (light "from above").
    std::string direction;
    // "Visible" (CIE Y), "CIE-X" or "CIE-Z".
    std::string component;
    std::vector<double> values;
};

struct KlemsDocument {
    std::string basis_name;  // one of the bases above
    std::string material_name;
    double thickness_mm = 0.0;
    std::string comment;  // provenance, written as an XML comment
    std::vector<KlemsMatrix> matrices;

    // Nullptr when absent.
    const KlemsMatrix* Find(std::string_view direction, std::string_view component) const;
};

struct KlemsExportOptions {
    std::string basis = "full";
    // The spectrum → XYZ weighting (the CIE 1931 observer), as the file's
    // SourceSpectrum says.
    spectral::Illuminant illuminant = spectral::Illuminant::kE;
    // Which sides of the table to export: light from above, from below, or
    // every side the table has.
    enum class Sides { kFront, kBack, kBoth } sides = Sides::kBoth;
    // Sub-samples per bin side when the table's bins are integrated into
    // patches (each bin's energy split among patches by the share of its
    // area in each).
    int subsamples = 8;
};
// "front" (light from above, our +z side = Radiance's +Z), "back", "both".
KlemsExportOptions::Sides ParseKlemsSides(std::string_view name);

// InvalidArgument, before any work, if the table cannot be exported as asked:
// a side asked for that the table lacks, or an incident patch of the basis
// (Radiance's incident vector, see docs/formats/radiance-klems.md) that the
// table has no slice for; the message names the missing patch and the
// `bsdfgen run --incident-basis` line that makes the table. Works on a summary
// (ReadBsdfSummary) as on a whole table.
void CheckKlemsExportable(const BsdfTable& table, const KlemsExportOptions& options);

// The matrices of the table: Visible, CIE-X and CIE-Z for each side and
// hemisphere. A patch's value is the table's energy in it divided by its
// projected solid angle, so the hemispherical sum Σ_o value·Ω_o per incident
// patch equals the table's reflected (transmitted) share exactly; the
// slices' normalisation factors are applied as TabulatedBsdf applies them.
KlemsDocument MakeKlemsDocument(const BsdfTable& table, const KlemsExportOptions& options);

// The XML text (WINDOW schema BSDF-v1.4) and the file (atomically).
std::string KlemsXml(const KlemsDocument& document);
void WriteKlemsFile(const std::string& path, const KlemsDocument& document);

// Reads a WINDOW XML BSDF of Klems matrices as Radiance's loader does:
// DataError naming the file and what is wrong (root element and namespace,
// file type, IncidentDataStructure, an angle basis Radiance does not know,
// row and column bases, the count of ScatteringData values, negative or
// non-finite values); IoError if it cannot be read.
KlemsDocument ReadKlemsFile(const std::string& path);
KlemsDocument ParseKlemsXml(std::string_view text, const std::string& origin);

// What Radiance's loader sees: the blocks, and per incident patch of each
// Visible matrix its hemispherical sum (reflectance or transmittance), plus
// checkBSDF's reciprocity error (the relative difference between the front
// and back transmission matrices after transposition, where both exist).
std::string DescribeKlems(const KlemsDocument& document);

// Hemispherical sum Σ_o value[o·N + i]·Ω_o of incident patch i.
double KlemsHemispherical(const KlemsDocument& document, const KlemsMatrix& matrix,
                          std::size_t incident_patch);

}  // namespace microscatter::bsdf
