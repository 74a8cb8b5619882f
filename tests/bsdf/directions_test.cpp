#include "microscatter/bsdf/directions.h"

#include <gtest/gtest.h>

#include <cmath>

#include "microscatter/core/error.h"

namespace bs = microscatter::bsdf;

TEST(Directions, IncidentDirectionPointsTowardTheLight) {
    const bs::Direction d = bs::IncidentDirection({60.0, 90.0}).ToDirection();
    EXPECT_NEAR(d.x, 0.0, 1e-12);
    EXPECT_NEAR(d.y, std::sin(60.0 * M_PI / 180), 1e-12);
    EXPECT_NEAR(d.z, 0.5, 1e-12);
    EXPECT_NEAR(bs::IncidentDirection({60.0, 90.0, true}).ToDirection().z, -0.5, 1e-12);
    EXPECT_THROW(bs::IncidentDirection({90.0, 0.0}).Validate(), microscatter::InvalidArgument);
    EXPECT_THROW(bs::IncidentDirection({-1.0, 0.0}).Validate(), microscatter::InvalidArgument);
    EXPECT_THROW(bs::IncidentDirection({NAN, 0.0}).Validate(), microscatter::InvalidArgument);
    EXPECT_NO_THROW(bs::IncidentDirection({89.9, 0.0}).Validate());
}

TEST(Directions, BinsFollowTheOrthographicProjection) {
    const bs::OutgoingGrid g{4, 2};
    EXPECT_EQ(g.bin_count(), 16u);
    EXPECT_DOUBLE_EQ(g.projected_solid_angle(), 0.5);
    // Column from x (left to right), row from y (row 0 at y = +1).
    EXPECT_EQ(g.Bin(bs::Direction{-0.9, 0.5, 0.1}), 0u);
    EXPECT_EQ(g.Bin(bs::Direction{0.9, 0.5, 0.1}), 3u);
    EXPECT_EQ(g.Bin(bs::Direction{-0.9, -0.5, 0.1}), 4u);
    EXPECT_EQ(g.Bin(bs::Direction{-0.9, 0.5, -0.1}), 8u);  // lower hemisphere follows
    EXPECT_EQ(g.Bin(bs::Direction{1.0, -1.0, 0.0}), 7u);   // edges clamp into the image
    for (std::size_t b = 0; b < g.bin_count(); ++b) {
        const bs::Direction c = g.Centre(b);
        EXPECT_NEAR(c.x * c.x + c.y * c.y + c.z * c.z, 1.0, 1e-12);
        EXPECT_EQ(g.Bin(c), b) << b;
    }
    EXPECT_TRUE((bs::OutgoingGrid{5, 5}).CentreInside(12));
    EXPECT_FALSE((bs::OutgoingGrid{5, 5}).CentreInside(0));  // centre (-0.8, 0.8)
    EXPECT_THROW((bs::OutgoingGrid{0, 4}).Validate(), microscatter::InvalidArgument);
}

TEST(Directions, SumOfProjectedSolidAnglesInsideTheDiskIsPi) {
    // Eq 11: bins of 4/(WH) tile the square; those inside the unit disk add up
    // to the projected solid angle of the hemisphere, π.
    const bs::OutgoingGrid g{512, 512};
    double sum = 0.0;
    for (std::size_t b = 0; b < g.bins_per_hemisphere(); ++b) {
        if (g.CentreInside(b)) sum += g.projected_solid_angle();
    }
    EXPECT_NEAR(sum, M_PI, 0.01);
}

TEST(Directions, GridsAndLists) {
    const auto grid = bs::IncidentGrid(75, 300);
    ASSERT_EQ(grid.size(), 22500u);
    EXPECT_DOUBLE_EQ(grid.front().theta_deg, 0.6);
    EXPECT_DOUBLE_EQ(grid[1].phi_deg, 1.2);
    EXPECT_LT(grid.back().theta_deg, 90.0);
    EXPECT_EQ(bs::ParseAngleList("0,30,60", "--theta-i"), (std::vector<double>{0, 30, 60}));
    EXPECT_THROW(bs::ParseAngleList("0,,60", "--theta-i"), microscatter::InvalidArgument);
    EXPECT_THROW(bs::ParseAngleList("0,3x", "--theta-i"), microscatter::InvalidArgument);
    EXPECT_EQ(bs::ParseMode("gm"), bs::Mode::kGM);
    EXPECT_THROW(bs::ParseMode("GX"), microscatter::InvalidArgument);
    EXPECT_EQ(bs::ParseBoundary("open"), bs::Boundary::kOpen);
}

TEST(Directions, KlemsBasesHaveTheirPatchCounts) {
    EXPECT_EQ(bs::KlemsBasis("klems-full").size(), 145u);
    EXPECT_EQ(bs::KlemsBasis("klems-half").size(), 73u);
    EXPECT_EQ(bs::KlemsBasis("klems-quarter").size(), 41u);
    const auto full = bs::KlemsBasis("klems-full", true);
    EXPECT_DOUBLE_EQ(full[0].theta_deg, 0.0);
    EXPECT_DOUBLE_EQ(full[1].theta_deg, 10.0);  // band 5-15
    EXPECT_DOUBLE_EQ(full[2].phi_deg, 45.0);    // 8 divisions
    EXPECT_DOUBLE_EQ(full.back().theta_deg, 82.5);
    EXPECT_DOUBLE_EQ(full.back().phi_deg, 330.0);
    EXPECT_TRUE(full.back().from_below);
    EXPECT_THROW(bs::KlemsBasis("tensor-tree"), microscatter::InvalidArgument);
}
