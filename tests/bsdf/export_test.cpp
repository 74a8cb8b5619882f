// Exports to renderer formats: the Klems angle bases, the Radiance / WINDOW
// XML matrices' conventions (a mirror on the diagonal, a dielectric's
// refracted patch, a V-groove's retroreflection on the opposite patch, as
// Radiance's incident-vector convention puts it), energy against the table,
// round trips through the readers and their refusals; the MERL binary's
// published lookup against an analytic isotropic BRDF.
#include "microscatter/bsdf/export.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "microscatter/bsdf/klems.h"
#include "microscatter/bsdf/merl.h"
#include "microscatter/bsdf/simulate.h"
#include "microscatter/bsdf/tabulated.h"
#include "microscatter/core/error.h"
#include "microscatter/microgeom/procedural.h"
#include "microscatter/spectral/fresnel.h"

namespace bs = microscatter::bsdf;
namespace mg = microscatter::microgeom;

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string TempPath(const std::string& name) {
    return (std::filesystem::temp_directory_path() /
            ("microscatter_export_" + std::to_string(::getpid()) + "_" + name))
        .string();
}

bs::BsdfTable KlemsRun(const mg::Mesh& mesh, const bs::Material& material, std::uint64_t samples,
                       bs::Mode mode = bs::Mode::kGS, const std::string& basis = "klems-quarter") {
    bs::SimulationOptions o;
    o.incident = bs::KlemsBasis(basis);
    o.samples = samples;
    o.mode = mode;
    o.grid = bs::OutgoingGrid{64, 64};
    return bs::Simulate(mesh, material, o);
}

const bs::BsdfTable& MirrorTable() {
    static const bs::BsdfTable t =
        KlemsRun(mg::GenerateFlat(mg::FlatParams{}), bs::Material::Mirror(0.7), 1024);
    return t;
}

double Entry(const bs::KlemsDocument& doc, const bs::KlemsMatrix& m, std::size_t out,
             std::size_t in) {
    const auto& basis = bs::FindKlemsBasis(doc.basis_name);
    return m.values[out * basis.size() + in] * basis.ProjectedSolidAngle(out);
}

}  // namespace

TEST(KlemsBasis, PatchesTileTheHemisphereAsRadianceDefinesThem) {
    for (const char* name : {"full", "half", "quarter"}) {
        const bs::KlemsAngleBasis& b = bs::FindKlemsBasis(name);
        double omega = 0.0;
        for (std::size_t p = 0; p < b.size(); ++p) {
            omega += b.ProjectedSolidAngle(p);
            const double t = b.CentreTheta(p) * kPi / 180, f = b.CentrePhi(p) * kPi / 180;
            EXPECT_EQ(b.PatchOf(std::sin(t) * std::cos(f), std::sin(t) * std::sin(f)), p) << name;
        }
        EXPECT_NEAR(omega, kPi, 1e-12) << name;
    }
    EXPECT_EQ(bs::FindKlemsBasis("full").size(), 145u);
    EXPECT_EQ(bs::FindKlemsBasis("LBNL/Klems Half").size(), 73u);
    EXPECT_EQ(bs::FindKlemsBasis("klems-quarter").size(), 41u);
    // Patch k of a band spans ±180/n around 360k/n: just below 360 is patch 0.
    const auto& full = bs::FindKlemsBasis("full");
    const double s = std::sin(10 * kPi / 180);
    EXPECT_EQ(full.PatchOf(s * std::cos(-0.1), s * std::sin(-0.1)), 1u);
    EXPECT_EQ(full.PatchOf(s * std::cos(kPi / 8 + 0.01), s * std::sin(kPi / 8 + 0.01)), 2u);
    EXPECT_THROW(bs::FindKlemsBasis("eighth"), microscatter::InvalidArgument);
}

TEST(KlemsExport, FlatMirrorIsDiagonalWithItsReflectance) {
    const bs::BsdfTable& t = MirrorTable();
    bs::KlemsExportOptions opt;
    opt.basis = "quarter";
    const bs::KlemsDocument doc = bs::MakeKlemsDocument(t, opt);
    const bs::KlemsMatrix* y = doc.Find("Reflection Back", "Visible");
    ASSERT_NE(y, nullptr);
    EXPECT_EQ(doc.Find("Reflection Front", "Visible"), nullptr);  // no light from below
    const std::size_t n = bs::FindKlemsBasis("quarter").size();
    for (std::size_t i = 0; i < n; ++i) {
        // A mirror's reflection is deterministic: exact up to float rounding.
        EXPECT_NEAR(Entry(doc, *y, i, i), 0.7, 1e-5) << "patch " << i;
        EXPECT_NEAR(bs::KlemsHemispherical(doc, *y, i), 0.7, 1e-5);
    }
    // Grey: X and Z are Y times the illuminant's white point (E: 1 to 1e-4).
    const bs::KlemsMatrix* x = doc.Find("Reflection Back", "CIE-X");
    ASSERT_NE(x, nullptr);
    const auto white = microscatter::spectral::WhitePoint(microscatter::spectral::Illuminant::kE);
    EXPECT_NEAR(white.x, 1.0, 1e-3);
    EXPECT_NEAR(x->values[0], white.x * y->values[0], 1e-9 * y->values[0]);
}

class KlemsDielectric : public ::testing::TestWithParam<bool> {};

// On the basis' 41 patch centres, and (an isotropic surface) on its 5 band
// centres at one azimuth, rotated into every column.
TEST_P(KlemsDielectric, ReflectsOnTheDiagonalAndRefractsByFresnel) {
    const double eta = 1.5;
    const std::uint64_t samples = 1 << 14;
    bs::SimulationOptions so;
    so.incident = bs::KlemsBasis("klems-quarter");
    if (GetParam()) so.incident = {{0.0, 0.0}, {18.0, 0.0}, {36.5, 0.0}, {56.0, 0.0}, {78.0, 0.0}};
    so.samples = samples;
    so.mode = bs::Mode::kGS;
    so.grid = bs::OutgoingGrid{64, 64};
    const bs::BsdfTable t =
        bs::Simulate(mg::GenerateFlat(mg::FlatParams{}), bs::Material::Parse("dielectric:1.5"), so);
    bs::KlemsExportOptions opt;
    opt.basis = "quarter";
    const bs::KlemsDocument doc = bs::MakeKlemsDocument(t, opt);
    const bs::KlemsAngleBasis& basis = bs::FindKlemsBasis("quarter");
    const bs::KlemsMatrix* r = doc.Find("Reflection Back", "Visible");
    const bs::KlemsMatrix* tr = doc.Find("Transmission Back", "Visible");
    ASSERT_NE(r, nullptr);
    ASSERT_NE(tr, nullptr);
    for (std::size_t i = 0; i < basis.size(); ++i) {
        const double theta = basis.CentreTheta(i) * kPi / 180;
        const double fr = microscatter::spectral::FresnelDielectric(std::cos(theta), eta);
        // Paths reflect or refract with probability F: binomial, 5σ.
        const double sigma = std::sqrt(fr * (1 - fr) / double(samples));
        EXPECT_NEAR(Entry(doc, *r, i, i), fr, 5 * sigma) << "patch " << i;
        // The refracted direction keeps the patch's azimuth (the light comes
        // from φ + 180°) at sin θt = sin θ / n; where that azimuth is a patch
        // boundary of the refracted band, the two patches share it.
        const double st = std::sin(theta) / eta, f = basis.CentrePhi(i);
        const std::size_t band = basis.BandOf(basis.PatchOf(st, 0.0));
        double transmitted = 0.0;
        for (std::size_t o = 0; o < basis.size(); ++o) {
            if (basis.BandOf(o) != band) continue;
            const double half = 180.0 / basis.n_phi[band];
            double d = std::fmod(std::abs(basis.CentrePhi(o) - f), 360.0);
            d = std::min(d, 360.0 - d);
            if (d <= half + 1e-9) {
                transmitted += Entry(doc, *tr, o, i);
            } else {
                EXPECT_EQ(Entry(doc, *tr, o, i), 0.0) << "patch " << i << " to " << o;
            }
        }
        EXPECT_NEAR(transmitted, 1 - fr, 5 * sigma) << "patch " << i;
    }
}
INSTANTIATE_TEST_SUITE_P(Tables, KlemsDielectric, ::testing::Values(false, true),
                         [](const auto& p) { return p.param ? "BandCentres" : "Basis"; });

TEST(KlemsExport, HemisphericalSumsEqualTheTableEnergy) {
    // A rough dielectric in GM: light everywhere, both hemispheres. Every
    // bin's energy is split among patches by area, so per incident patch the
    // export's hemispherical sum is the sum of the table's bins, which is the
    // slice's reflected (transmitted) energy term up to float rounding.
    mg::HemispheresParams p;
    p.size = mg::PatchSize{10, 10};
    const bs::BsdfTable t = KlemsRun(mg::GenerateHemispheres(p),
                                     bs::Material::Parse("dielectric:1.5"), 4096, bs::Mode::kGM);
    bs::KlemsExportOptions opt;
    opt.basis = "quarter";
    const bs::KlemsDocument doc = bs::MakeKlemsDocument(t, opt);
    const bs::KlemsAngleBasis& basis = bs::FindKlemsBasis("quarter");
    const bs::KlemsMatrix* r = doc.Find("Reflection Back", "Visible");
    const bs::KlemsMatrix* tr = doc.Find("Transmission Back", "Visible");
    for (std::size_t i = 0; i < basis.size(); ++i) {
        // Column i is light from the patch's centre at azimuth φ + 180°.
        std::size_t k = 0;
        for (; k < t.incident.size(); ++k) {
            const double dphi =
                std::fmod(t.incident[k].phi_deg - basis.CentrePhi(i) + 720.0, 360.0);
            if (t.incident[k].theta_deg == basis.CentreTheta(i) &&
                (basis.CentreTheta(i) == 0.0 || std::abs(dphi - 180.0) < 1e-9)) {
                break;
            }
        }
        ASSERT_LT(k, t.incident.size());
        const bs::EnergyTerms& e = t.At(k, 0).energy;
        EXPECT_NEAR(bs::KlemsHemispherical(doc, *r, i), e.reflected(), 1e-5 + 1e-5 * e.reflected());
        EXPECT_NEAR(bs::KlemsHemispherical(doc, *tr, i), e.transmitted(),
                    1e-5 + 1e-5 * e.transmitted());
    }
}

TEST(KlemsExport, VGrooveRetroreflectsOntoTheOppositePatch) {
    // A 90° groove along x retroreflects light in the y-z plane after two
    // mirror bounces (0.7² = 0.49) except for the share tan α of the flux
    // that a wall sends out after one bounce at α from the groove's axis.
    // Radiance's column i is light arriving from −(x, y) of patch i's centre,
    // so the retroreflection leaves through the patch opposite i, while
    // specular reflection would stay on the diagonal.
    mg::RidgedParams rp;
    rp.ridge_angle_deg = 45.0;
    rp.back_wall_angle_deg = 45.0;
    rp.pitch_um = 10.0;
    rp.size = mg::PatchSize{40, 40};
    const std::uint64_t samples = 4096;
    const bs::BsdfTable t =
        KlemsRun(mg::GenerateRidged(rp), bs::Material::Mirror(0.7), samples, bs::Mode::kGM);
    bs::KlemsExportOptions opt;
    opt.basis = "quarter";
    const bs::KlemsDocument doc = bs::MakeKlemsDocument(t, opt);
    const bs::KlemsMatrix* r = doc.Find("Reflection Back", "Visible");
    // Quarter basis band 9-27° has 8 patches: 1 + 2 at φ = 90°, 1 + 6 at 270°.
    const double share = 1.0 - std::tan(18.0 * kPi / 180);
    const double sigma = 0.49 * std::sqrt(share * (1 - share) / double(samples));
    for (auto [in, opposite] : {std::pair<std::size_t, std::size_t>{3, 7}, {7, 3}}) {
        EXPECT_NEAR(Entry(doc, *r, opposite, in), 0.49 * share, 5 * sigma) << in;
        EXPECT_EQ(Entry(doc, *r, in, in), 0.0) << in;
    }
}

TEST(KlemsExport, RoundTripsThroughTheReader) {
    const bs::BsdfTable& t = MirrorTable();
    bs::KlemsExportOptions opt;
    opt.basis = "quarter";
    const bs::KlemsDocument doc = bs::MakeKlemsDocument(t, opt);
    const std::string path = TempPath("mirror.xml");
    bs::WriteKlemsFile(path, doc);
    EXPECT_EQ(bs::DetectBsdfFileFormat(path), "radiance-klems");
    const bs::KlemsDocument back = bs::ReadKlemsFile(path);
    EXPECT_EQ(back.basis_name, "LBNL/Klems Quarter");
    ASSERT_EQ(back.matrices.size(), doc.matrices.size());
    for (std::size_t m = 0; m < doc.matrices.size(); ++m) {
        EXPECT_EQ(back.matrices[m].direction, doc.matrices[m].direction);
        EXPECT_EQ(back.matrices[m].component, doc.matrices[m].component);
        ASSERT_EQ(back.matrices[m].values.size(), doc.matrices[m].values.size());
        for (std::size_t k = 0; k < doc.matrices[m].values.size(); ++k) {
            // Written with 7 significant digits.
            EXPECT_NEAR(back.matrices[m].values[k], doc.matrices[m].values[k],
                        5e-7 * doc.matrices[m].values[k]);
        }
    }
    const std::string described = bs::DescribeExportedFile(path);
    EXPECT_NE(described.find("Reflection Back"), std::string::npos) << described;
    EXPECT_NE(described.find("mean 0.7000"), std::string::npos) << described;
    // A mirror is exactly reciprocal.
    EXPECT_NE(described.find("max 0.0 %"), std::string::npos) << described;
    std::filesystem::remove(path);
}

TEST(KlemsExport, ReaderRefusesDamagedAndForeignFiles) {
    const bs::KlemsDocument doc = [] {
        bs::KlemsExportOptions opt;
        opt.basis = "quarter";
        return bs::MakeKlemsDocument(MirrorTable(), opt);
    }();
    const std::string xml = bs::KlemsXml(doc);
    auto message = [](const std::string& text) -> std::string {
        try {
            bs::ParseKlemsXml(text, "f.xml");
        } catch (const microscatter::DataError& e) {
            return e.what();
        }
        return "(accepted)";
    };
    EXPECT_NE(message(xml.substr(0, xml.size() / 2)).find("XML error"), std::string::npos);
    EXPECT_NE(message("<svg xmlns=\"http://www.w3.org/2000/svg\"/>").find("<svg>"),
              std::string::npos);
    std::string short_data = xml;
    const std::size_t end = short_data.find("\n\t\t\t</ScatteringData>");
    short_data.erase(short_data.rfind('\n', end - 1), end - short_data.rfind('\n', end - 1));
    EXPECT_NE(message(short_data).find("values, 41 × 41 = 1681 expected"), std::string::npos)
        << message(short_data);
    std::string negative = xml;
    negative.insert(negative.find("<ScatteringData>\n") + 17, "-1 ");
    EXPECT_NE(message(negative).find("not a finite number"), std::string::npos);
    std::string basis = xml;
    basis.replace(basis.find("<AngleBasisName>LBNL/Klems Quarter"), 34,
                  "<AngleBasisName>LBNL/Klems Sixth");
    EXPECT_NE(message(basis).find("not one Radiance defines"), std::string::npos);
    EXPECT_EQ(message(xml), "(accepted)");
}

TEST(KlemsExport, RefusesATableThatDoesNotCoverTheBasis) {
    bs::BsdfTable summary;
    summary.incident = {{0.0, 0.0}, {30.0, 0.0}};
    bs::KlemsExportOptions opt;
    try {
        bs::CheckKlemsExportable(summary, opt);
        FAIL() << "accepted";
    } catch (const microscatter::InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("--incident-basis klems-full"), std::string::npos)
            << e.what();
    }
    // An isotropic (single-azimuth) table needs the band centres only.
    summary.incident = {{0, 0}, {10, 0}, {20, 0}, {30, 0}, {40, 0}, {50, 0}, {60, 0}, {70, 0}};
    try {
        bs::CheckKlemsExportable(summary, opt);
        FAIL() << "accepted";
    } catch (const microscatter::InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("--theta-i 0,10,20,30,40,50,60,70,82.5 --phi-i 0"),
                  std::string::npos)
            << e.what();
    }
    summary.incident.push_back({82.5, 0});
    EXPECT_NO_THROW(bs::CheckKlemsExportable(summary, opt));
    summary.incident.push_back({82.5, 90});  // two azimuths: no longer isotropic
    EXPECT_THROW(bs::CheckKlemsExportable(summary, opt), microscatter::InvalidArgument);
    opt.sides = bs::KlemsExportOptions::Sides::kBack;
    summary.incident = bs::KlemsBasis("klems-full");
    EXPECT_THROW(bs::CheckKlemsExportable(summary, opt), microscatter::InvalidArgument);
    opt.sides = bs::KlemsExportOptions::Sides::kFront;
    EXPECT_NO_THROW(bs::CheckKlemsExportable(summary, opt));
}

namespace {

// An isotropic, reciprocal BRDF of the half and difference angles.
double Analytic(const bs::Direction& wi, const bs::Direction& wo) {
    const double hx = wi.x + wo.x, hy = wi.y + wo.y, hz = wi.z + wo.z;
    const double hn = std::sqrt(hx * hx + hy * hy + hz * hz);
    const double cos_h = hz / hn, cos_d = (wi.x * hx + wi.y * hy + wi.z * hz) / hn;
    return 0.1 + 0.05 * cos_h * cos_h + 0.03 * cos_d;
}

bs::BsdfTable AnalyticTable() {
    bs::BsdfTable t;
    t.metadata.achromatic = true;
    t.grid = bs::OutgoingGrid{128, 128};
    t.wavelengths_nm = {550.0};
    for (int k = 0; k <= 89; k += 1) t.incident.push_back({double(k), 0.0});
    for (const auto& d : t.incident) {
        bs::Slice s;
        s.incident = d;
        const std::size_t bins = t.grid.bin_count();
        s.direct.assign(bins, 0.0f);
        s.indirect.assign(bins, 0.0f);
        s.standard_error.assign(bins, 0.0f);
        const bs::Direction wi = d.ToDirection();
        for (std::size_t b = 0; b < t.grid.bins_per_hemisphere(); ++b) {
            if (!t.grid.CentreInside(b)) continue;
            s.direct[b] = float(Analytic(wi, t.grid.Centre(b)));
            s.energy.reflected_direct += s.direct[b] * t.grid.projected_solid_angle();
        }
        t.slices.push_back(std::move(s));
    }
    return t;
}

}  // namespace

TEST(MerlExport, PublishedLookupReproducesTheTable) {
    const bs::TabulatedBsdf table(AnalyticTable());
    const bs::MerlBrdf merl = bs::MerlBrdf::FromTable(table);
    const std::string path = TempPath("analytic.binary");
    merl.Write(path);
    EXPECT_EQ(bs::DetectBsdfFileFormat(path), "merl");
    const bs::MerlBrdf back = bs::MerlBrdf::Read(path);
    EXPECT_EQ(back.values(), merl.values());
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    // The file holds f at each bin's centre: the error bound is f's change
    // across a bin, |df| ≤ 0.1·|dθh| + 0.03·|dθd| with the bins' widths (θh:
    // at most π/2·(1 − (89/90)²) = 0.035 rad; θd: π/180): 0.0040. Away from
    // the rim (cos θ ≥ 0.2), where the table's bilinear reconstruction is as
    // smooth as f; at the rim it falls to the outer bins' zeros.
    const double tolerance = 0.0040;
    double worst = 0.0;
    for (int k = 0; k < 2000; ++k) {
        const double ci = 0.2 + 0.8 * u(rng), co = 0.2 + 0.8 * u(rng);
        const double pi = 2 * kPi * u(rng), po = 2 * kPi * u(rng);
        const bs::Direction wi{std::sqrt(1 - ci * ci) * std::cos(pi),
                               std::sqrt(1 - ci * ci) * std::sin(pi), ci};
        const bs::Direction wo{std::sqrt(1 - co * co) * std::cos(po),
                               std::sqrt(1 - co * co) * std::sin(po), co};
        const auto rgb = back.Eval(wi, wo);
        // Grey: the same in every channel after the channel scales.
        EXPECT_NEAR(rgb[1], rgb[0], 1e-12);
        EXPECT_NEAR(rgb[2], rgb[0], 1e-12);
        worst = std::max(worst, std::abs(rgb[0] - table.Eval(wi, wo, 550.0)));
    }
    EXPECT_LT(worst, tolerance);
    EXPECT_NE(back.Describe().find("hemispherical reflectance"), std::string::npos);
    // Energy: the file's hemispherical reflectance through the lookup is the
    // table's slice energy, within the bins' resolution of f (≤ 0.004 of
    // an albedo ~0.5) and the lookup quadrature; beyond 80° the format's
    // grazing pairs fall in bins centred below the horizon (not held to it).
    for (const auto& c : back.CompareEnergy(table, 60)) {
        if (c.theta_deg > 80.0) continue;
        EXPECT_NEAR(c.file, c.table, 0.01) << "theta_i " << c.theta_deg;
    }
    std::filesystem::remove(path);
}

TEST(MerlExport, RefusesWhatTheFormatCannotHoldInsteadOfWritingIt) {
    // A flat mirror's peak is one table bin: the format's fine θh bins near
    // the peak cannot take it from the table, and the energy check says so.
    bs::SimulationOptions o;
    for (int t = 0; t < 90; t += 5) o.incident.push_back({double(t), 0.0});
    o.samples = 1024;
    o.mode = bs::Mode::kGS;
    o.grid = bs::OutgoingGrid{64, 64};
    const bs::BsdfTable t =
        bs::Simulate(mg::GenerateFlat(mg::FlatParams{}), bs::Material::Mirror(0.7), o);
    const std::string path = TempPath("mirror.binary");
    try {
        bs::ExportTable(t, bs::ExportFormat::kMerl, bs::ExportOptions{}, path);
        FAIL() << "accepted";
    } catch (const microscatter::InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("nothing written"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(MerlExport, RefusesAnisotropicTablesAndDamagedFiles) {
    bs::BsdfTable summary;
    summary.incident = {{30.0, 0.0}, {30.0, 90.0}};
    EXPECT_THROW(bs::CheckMerlExportable(summary), microscatter::InvalidArgument);
    summary.incident = {{30.0, 0.0, true}};
    EXPECT_THROW(bs::CheckMerlExportable(summary), microscatter::InvalidArgument);
    const std::string path = TempPath("short.binary");
    {
        std::ofstream out(path, std::ios::binary);
        const int dims[3] = {90, 90, 180};
        out.write(reinterpret_cast<const char*>(dims), sizeof(dims));
        const double zero = 0.0;
        out.write(reinterpret_cast<const char*>(&zero), sizeof(zero));
    }
    try {
        bs::MerlBrdf::Read(path);
        FAIL() << "accepted";
    } catch (const microscatter::DataError& e) {
        EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    }
    {
        std::ofstream out(path, std::ios::binary);
        out << "P6 1 1 255\n...";
    }
    EXPECT_THROW(bs::DescribeExportedFile(path), microscatter::DataError);
    std::filesystem::remove(path);
}
