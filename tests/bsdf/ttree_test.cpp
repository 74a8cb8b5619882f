// Radiance tensor trees (TensorTree3): the Shirley–Chiu map, Radiance's
// query convention (a specular lobe must come back at the mirror direction,
// not the retro one), energy per incident direction, the reduction, a round
// trip through the reader and its refusals.
#include "microscatter/bsdf/ttree.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "microscatter/bsdf/export.h"
#include "microscatter/core/error.h"

namespace bs = microscatter::bsdf;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A smooth isotropic lobe around the mirror direction over a floor.
double Lobe(const bs::Direction& wi, const bs::Direction& wo) {
    const double dx = wo.x + wi.x, dy = wo.y + wi.y;
    return 0.05 + 0.5 * std::exp(-(dx * dx + dy * dy) / 0.05);
}

const bs::BsdfTable& LobeTable() {
    static const bs::BsdfTable t = [] {
        bs::BsdfTable table;
        table.metadata.achromatic = true;
        table.grid = bs::OutgoingGrid{64, 64};
        table.wavelengths_nm = {550.0};
        for (int k = 0; k <= 85; k += 5) table.incident.push_back({double(k), 0.0});
        for (const auto& d : table.incident) {
            bs::Slice s;
            s.incident = d;
            const std::size_t bins = table.grid.bin_count();
            s.direct.assign(bins, 0.0f);
            s.indirect.assign(bins, 0.0f);
            s.standard_error.assign(bins, 0.0f);
            const bs::Direction wi = d.ToDirection();
            for (std::size_t b = 0; b < table.grid.bins_per_hemisphere(); ++b) {
                if (!table.grid.CentreInside(b)) continue;
                s.direct[b] = float(Lobe(wi, table.grid.Centre(b)));
                s.energy.reflected_direct += s.direct[b] * table.grid.projected_solid_angle();
            }
            table.slices.push_back(std::move(s));
        }
        return table;
    }();
    return t;
}

bs::Direction FromAngles(double theta_deg, double phi_deg) {
    const double t = theta_deg * kPi / 180, p = phi_deg * kPi / 180;
    return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

}  // namespace

TEST(TensorTree, ShirleyChiuMapRoundTripsAndKeepsArea) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int k = 0; k < 1000; ++k) {
        const double a = u(rng), b = u(rng);
        const auto d = bs::SquareToDisk(a, b);
        EXPECT_LE(d[0] * d[0] + d[1] * d[1], 1.0 + 1e-12);
        const auto back = bs::DiskToSquare(d[0], d[1]);
        EXPECT_NEAR(back[0], a, 1e-9);
        EXPECT_NEAR(back[1], b, 1e-9);
    }
    // Equal area: uniform points in the disk fall uniformly into the square's
    // 4 × 4 cells (binomial, 5σ).
    const int n = 160000;
    std::vector<int> cells(16, 0);
    for (int k = 0; k < n;) {
        const double x = 2 * u(rng) - 1, y = 2 * u(rng) - 1;
        if (x * x + y * y >= 1.0) continue;
        const auto s = bs::DiskToSquare(x, y);
        ++cells[std::size_t(int(s[0] * 4) * 4 + int(s[1] * 4))];
        ++k;
    }
    const double p = 1.0 / 16, sigma = std::sqrt(n * p * (1 - p));
    for (int c : cells) EXPECT_NEAR(c, n * p, 5 * sigma);
}

TEST(TensorTree, RadiancesQueryFindsTheLobeAtTheMirrorDirection) {
    bs::TensorTreeOptions opt;
    opt.log2_resolution = 5;
    const bs::TabulatedBsdf table(LobeTable());
    const bs::TensorTreeDocument doc = bs::MakeTensorTreeDocument(table, opt);
    const bs::TensorTreeBlock* y = doc.Find("Reflection Back", "Visible");
    ASSERT_NE(y, nullptr);
    for (double phi : {0.0, 70.0, 200.0}) {
        const bs::Direction in = FromAngles(40.0, phi);
        const bs::Direction mirror{-in.x, -in.y, in.z};
        EXPECT_NEAR(bs::TensorTreeEval(*y, in, mirror), 0.55, 0.05) << phi;
        EXPECT_NEAR(bs::TensorTreeEval(*y, in, in), 0.05, 0.01) << phi;  // retro: the floor
    }
    // Pointwise the tree is piecewise constant: f may change across a cell
    // by |∇f|·(half an outgoing cell's diagonal, 0.0554/√2 in direction
    // cosines at 1/32 of the square, + half an incident row, Δ sin θ = 1/32)
    // with |∇f| ≤ 0.5·(2r/0.05)·e^(−r²/0.05) ≤ 1.92 (at r = 0.158): 0.135,
    // and 0.01 more for the table's own bins.
    const double tolerance = 1.92 * (0.0554 / std::sqrt(2.0) + 1.0 / 32) + 0.01;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int k = 0; k < 500; ++k) {
        const bs::Direction in = FromAngles(60 * u(rng), 360 * u(rng));
        const bs::Direction out = FromAngles(60 * u(rng), 360 * u(rng));
        EXPECT_NEAR(bs::TensorTreeEval(*y, in, out), Lobe(in, out), tolerance);
    }
}

TEST(TensorTree, EnergyPerIncidentDirectionAndReduction) {
    bs::TensorTreeOptions opt;
    opt.log2_resolution = 5;
    opt.tree_error = 0.0;
    const bs::TabulatedBsdf table(LobeTable());
    const bs::TensorTreeDocument full = bs::MakeTensorTreeDocument(table, opt);
    opt.tree_error = 0.02;
    const bs::TensorTreeDocument reduced = bs::MakeTensorTreeDocument(table, opt);
    const auto* yf = full.Find("Reflection Back", "Visible");
    const auto* yr = reduced.Find("Reflection Back", "Visible");
    EXPECT_EQ(yf->root.LeafCount(), 32u * 32u * 32u);
    EXPECT_LT(yr->root.LeafCount(), yf->root.LeafCount() * 3 / 5);
    // Every merged leaf holds the mean of 8 values within tree_error of it.
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int k = 0; k < 2000; ++k) {
        const std::array<double, 3> pos{0.5 * u(rng), u(rng), u(rng)};
        const double f = yf->root.Lookup(pos), r = yr->root.Lookup(pos);
        EXPECT_LE(std::abs(r - f), 2 * opt.tree_error * std::max(r, 1e-3 * 0.55) + 1e-7);
    }
    for (std::size_t k = 0; k < LobeTable().incident.size(); ++k) {
        const double theta = LobeTable().incident[k].theta_deg;
        if (theta > 60.0) continue;  // rows near grazing span several degrees
        const double e = LobeTable().slices[k].energy.reflected();
        EXPECT_NEAR(bs::TensorTreeHemispherical(*yf, theta, 32), e, 0.01) << theta;
        // A merge keeps the sum over its 8 leaves; one incident row of it
        // moves by at most the tree error.
        const double ef = bs::TensorTreeHemispherical(*yf, theta, 32);
        EXPECT_NEAR(bs::TensorTreeHemispherical(*yr, theta, 32), ef, opt.tree_error * ef) << theta;
    }
}

TEST(TensorTree, RoundTripsThroughTheReaderAndRefusesDamage) {
    bs::TensorTreeOptions opt;
    opt.log2_resolution = 4;
    const bs::TensorTreeDocument doc =
        bs::MakeTensorTreeDocument(bs::TabulatedBsdf(LobeTable()), opt);
    const std::string xml = bs::TensorTreeXml(doc);
    const bs::TensorTreeDocument back = bs::ParseTensorTreeXml(xml, "t.xml");
    ASSERT_EQ(back.blocks.size(), doc.blocks.size());
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (std::size_t b = 0; b < doc.blocks.size(); ++b) {
        EXPECT_EQ(back.blocks[b].root.LeafCount(), doc.blocks[b].root.LeafCount());
        for (int k = 0; k < 100; ++k) {
            const std::array<double, 3> pos{u(rng), u(rng), u(rng)};
            const double v = doc.blocks[b].root.Lookup(pos);
            EXPECT_NEAR(back.blocks[b].root.Lookup(pos), v, 5e-7 * std::abs(v) + 1e-30);
        }
    }
    EXPECT_NE(bs::DescribeTensorTree(back).find("TensorTree3"), std::string::npos);
    auto message = [](const std::string& text) -> std::string {
        try {
            bs::ParseTensorTreeXml(text, "t.xml");
        } catch (const microscatter::DataError& e) {
            return e.what();
        }
        return "(accepted)";
    };
    std::string seven = xml;
    const std::size_t leaf = seven.find("{ ");
    seven.insert(leaf + 1, " 1.0 2.0");  // a leaf of 3 values
    EXPECT_NE(message(seven).find("power of 8"), std::string::npos) << message(seven);
    std::string open = xml;
    open.erase(open.rfind('}', open.find("</ScatteringData>")), 1);
    EXPECT_NE(message(open).find("missing '}'"), std::string::npos) << message(open);
    std::string klems = xml;
    const std::string structure = "<IncidentDataStructure>TensorTree3";
    klems.replace(klems.find(structure), structure.size(), "<IncidentDataStructure>Columns");
    EXPECT_NE(message(klems).find("takes TensorTree3"), std::string::npos);
    EXPECT_EQ(message(xml), "(accepted)");
}

TEST(TensorTree, RefusesAnisotropicTables) {
    bs::BsdfTable summary;
    summary.incident = {{30.0, 0.0}, {30.0, 90.0}};
    summary.wavelengths_nm = {550.0};
    EXPECT_THROW(bs::CheckTensorTreeExportable(summary, bs::TensorTreeOptions{}),
                 microscatter::InvalidArgument);
    summary.incident = {{0.0, 0.0}, {30.0, 0.0}};
    EXPECT_NO_THROW(bs::CheckTensorTreeExportable(summary, bs::TensorTreeOptions{}));
}
