// BsdfTable::Validate names the first inconsistency; normalisation names
// round-trip.
#include "microscatter/bsdf/table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "microscatter/core/error.h"

namespace microscatter::bsdf {
namespace {

BsdfTable SmallTable() {
    BsdfTable t;
    t.grid.width = 3;
    t.grid.height = 2;
    t.wavelengths_nm = {450.0, 650.0};
    t.incident = {IncidentDirection{0.0, 0.0, false}, IncidentDirection{60.0, 90.0, true}};
    for (const IncidentDirection& d : t.incident) {
        for (double nm : t.wavelengths_nm) {
            Slice s;
            s.incident = d;
            s.wavelength_nm = nm;
            s.direct.assign(t.grid.bin_count(), 0.5f);
            s.indirect.assign(t.grid.bin_count(), 0.25f);
            s.standard_error.assign(t.grid.bin_count(), 0.01f);
            s.energy.reflected_direct = 0.7;
            s.energy.absorbed = 0.3;
            t.slices.push_back(s);
        }
    }
    return t;
}

// Validate throws a DataError containing `what` after `damage`.
void ExpectInvalid(const std::function<void(BsdfTable&)>& damage, const std::string& what) {
    BsdfTable t = SmallTable();
    damage(t);
    try {
        t.Validate();
        ADD_FAILURE() << "no DataError; expected one about: " << what;
    } catch (const DataError& e) {
        EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
}

TEST(BsdfTable, AWellFormedTableValidates) { EXPECT_NO_THROW(SmallTable().Validate()); }

TEST(BsdfTable, SliceIndexIsIncidentMajor) {
    const BsdfTable t = SmallTable();
    EXPECT_EQ(t.SliceIndex(1, 0), 2u);
    EXPECT_EQ(t.At(1, 1).wavelength_nm, 650.0);
    EXPECT_TRUE(t.At(1, 1).incident.from_below);
    EXPECT_DOUBLE_EQ(t.At(0, 0).Value(3), 0.75);
}

TEST(BsdfTable, ValidateNamesTheInconsistency) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    ExpectInvalid([](BsdfTable& t) { t.grid.width = 0; }, "grid is 0 x 2");
    ExpectInvalid([](BsdfTable& t) { t.wavelengths_nm.clear(); }, "no wavelengths");
    ExpectInvalid([](BsdfTable& t) { t.wavelengths_nm = {650.0, 450.0}; }, "strictly increasing");
    ExpectInvalid([](BsdfTable& t) { t.wavelengths_nm = {450.0, 450.0}; }, "strictly increasing");
    ExpectInvalid([](BsdfTable& t) { t.wavelengths_nm[0] = -1.0; }, "wavelengths_nm[0] is -1");
    ExpectInvalid([](BsdfTable& t) { t.incident.clear(); }, "no incident directions");
    ExpectInvalid([](BsdfTable& t) { t.incident[1].theta_deg = 90.0; }, "incident[1]");
    ExpectInvalid([](BsdfTable& t) { t.slices.pop_back(); }, "holds 3 slices");
    ExpectInvalid([](BsdfTable& t) { t.slices[1].wavelength_nm = 451.0; },
                  "slice (incident 0, wavelength 1) is at 451 nm");
    ExpectInvalid([](BsdfTable& t) { t.slices[2].incident.from_below = false; },
                  "slice (incident 1, wavelength 0) has incident direction");
    ExpectInvalid([](BsdfTable& t) { t.slices[3].direct.pop_back(); },
                  "slice (incident 1, wavelength 1).direct holds 11 values; the grid needs 12");
    ExpectInvalid([&](BsdfTable& t) { t.slices[0].indirect[5] = nan; }, ".indirect[5] is nan");
    ExpectInvalid([](BsdfTable& t) { t.slices[0].direct[4] = -1.0f; }, ".direct[4] is -1");
    ExpectInvalid([](BsdfTable& t) { t.slices[1].standard_error.clear(); }, ".standard_error");
    ExpectInvalid([](BsdfTable& t) { t.slices[1].energy.missed = -0.1; }, ".energy.missed");
    ExpectInvalid(
        [](BsdfTable& t) {
            t.slices[1].energy_standard_error.absorbed = std::numeric_limits<double>::infinity();
        },
        ".energy_standard_error.absorbed");
    ExpectInvalid([](BsdfTable& t) { t.slices[1].seconds = -1.0; }, ".seconds");
    ExpectInvalid([](BsdfTable& t) { t.slices[1].normalisation_factor = std::nan(""); },
                  ".normalisation_factor");
}

TEST(BsdfTable, EnergyTermsAddUp) {
    EnergyTerms e{0.1, 0.2, 0.3, 0.05, 0.15, 0.05, 0.05, 0.04, 0.06};
    EXPECT_DOUBLE_EQ(e.reflected(), 0.3);
    EXPECT_DOUBLE_EQ(e.transmitted(), 0.35);
    EXPECT_DOUBLE_EQ(e.dssf(), 0.65);
    EXPECT_DOUBLE_EQ(e.lost(), 0.14);
    EXPECT_DOUBLE_EQ(e.total(), 1.0);
}

TEST(Normalisation, NamesRoundTrip) {
    for (Normalisation n : {Normalisation::kNone, Normalisation::kDssf}) {
        EXPECT_EQ(ParseNormalisation(NormalisationName(n)), n);
    }
    EXPECT_EQ(NormalisationName(Normalisation::kDssf), "dssf");
    EXPECT_EQ(ParseNormalisation("DSSF"), Normalisation::kDssf);
    try {
        ParseNormalisation("energy");
        ADD_FAILURE() << "no InvalidArgument";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("allowed: none, dssf"), std::string::npos);
    }
}

}  // namespace
}  // namespace microscatter::bsdf
