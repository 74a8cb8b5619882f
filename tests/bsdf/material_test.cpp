#include "microscatter/bsdf/material.h"

#include <gtest/gtest.h>

#include "microscatter/core/error.h"

namespace bs = microscatter::bsdf;

TEST(Material, ParsesTheCommandLineSpecs) {
    const auto glass = bs::Material::Parse("dielectric:1.5");
    EXPECT_EQ(glass.kind(), bs::MaterialKind::kDielectric);
    EXPECT_TRUE(glass.wavelength_independent());
    EXPECT_DOUBLE_EQ(glass.InsideIndex(500).real(), 1.5);
    EXPECT_DOUBLE_EQ(glass.OutsideIndex(500), 1.0);

    const auto bk7 = bs::Material::Parse("dielectric:bk7");
    EXPECT_FALSE(bk7.wavelength_independent());
    EXPECT_NEAR(bk7.InsideIndex(587.6).real(), 1.5168, 1e-4);

    const auto metal = bs::Material::Parse("conductor:1.2+7.1i");
    EXPECT_EQ(metal.kind(), bs::MaterialKind::kConductor);
    EXPECT_DOUBLE_EQ(metal.InsideIndex(500).imag(), 7.1);
    EXPECT_FALSE(bs::Material::Parse("conductor:gold").wavelength_independent());

    const auto in_water = bs::Material::Parse("dielectric:1.5@1.33");
    EXPECT_DOUBLE_EQ(in_water.OutsideIndex(500), 1.33);

    const auto mirror = bs::Material::Parse("mirror:0.7");
    EXPECT_DOUBLE_EQ(mirror.mirror_reflectance(), 0.7);
    EXPECT_TRUE(mirror.wavelength_independent());
}

TEST(Material, RejectsWhatIsNotAMaterial) {
    for (const char* bad : {"dielectric:0", "dielectric:-2", "dielectric:", "dielectric:1.2+3i",
                            "conductor:1-2i", "mirror:1.5", "mirror:-0.1", "mirror:0.5@1.3",
                            "glass:1.5", "dielectric:1.5@1+1i", "dielectric:unobtainium"}) {
        EXPECT_THROW(bs::Material::Parse(bad), microscatter::InvalidArgument) << bad;
    }
    try {
        bs::Material::Parse("glass:1.5");
    } catch (const microscatter::InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("dielectric:N"), std::string::npos);
    }
}

TEST(Material, ChecksItsIndicesCoverTheWavelengths) {
    const auto bk7 = bs::Material::Parse("dielectric:bk7");
    EXPECT_NO_THROW(bk7.CheckWavelengths(400, 700));
    EXPECT_THROW(bk7.CheckWavelengths(100, 700), microscatter::InvalidArgument);
}
