#include "shading_normals.h"

#include <gtest/gtest.h>

#include <cmath>

#include "microscatter/microgeom/procedural.h"

namespace bs = microscatter::bsdf;
namespace mg = microscatter::microgeom;

namespace {

double Dot3(const float* a, const float* b) {
    return double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2];
}

}  // namespace

TEST(ShadingNormals, SharpEdgesStaySharp) {
    // A V-groove's faces meet at 90°: every corner keeps its face's normal.
    mg::RidgedParams p;
    p.ridge_angle_deg = 45;
    p.back_wall_angle_deg = 45;
    p.pitch_um = 10;
    p.size = mg::PatchSize{40, 40};
    const mg::Mesh mesh = mg::GenerateRidged(p);
    const auto n = bs::detail::TriangleNormals(mesh, 30.0);
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        for (int k = 1; k <= 3; ++k) {
            ASSERT_NEAR(Dot3(&n[12 * t], &n[12 * t + 3 * std::size_t(k)]), 1.0, 1e-6)
                << t << " " << k;
        }
    }
}

TEST(ShadingNormals, CurvedSurfacesGetTheSmoothNormal) {
    // On hemisphere caps the corner normals are close to the sphere's normal
    // at the vertex, much closer than the face normals.
    mg::HemispheresParams p;
    const mg::Mesh mesh = mg::GenerateHemispheres(p);
    const auto n = bs::detail::TriangleNormals(mesh, 30.0);
    double worst_corner = 0, worst_face = 0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        for (std::size_t k = 0; k < 3; ++k) {
            const auto& v = mesh.positions[mesh.triangles[t][k]];
            if (v.z < 0.5) continue;  // on the cap, away from its base circle
            const double cx = (std::floor(v.x / p.spacing_um) + 0.5) * p.spacing_um;
            const double cy = (std::floor(v.y / p.spacing_um) + 0.5) * p.spacing_um;
            const float exact[3] = {float((v.x - cx) / p.radius_um),
                                    float((v.y - cy) / p.radius_um), float(v.z / p.radius_um)};
            worst_corner = std::max(worst_corner, 1 - Dot3(exact, &n[12 * t + 3 * (k + 1)]));
            worst_face = std::max(worst_face, 1 - Dot3(exact, &n[12 * t]));
        }
    }
    EXPECT_LT(worst_corner, 2e-3);  // about 3.6°: the mean over unequal faces
    EXPECT_GT(worst_face, 4 * worst_corner);
}

TEST(ShadingNormals, PeriodicBordersSeeTheFacesAcross) {
    // A sinusoid tile: a vertex on the border and its copy on the opposite
    // border get the same normal, that of the whole (tiled) surface.
    mg::SinusoidParams p;
    p.amplitude_um = 1.0;
    p.size = mg::PatchSize{10, 10};
    const mg::Mesh mesh = mg::GenerateSinusoid(p);
    const auto n = bs::detail::TriangleNormals(mesh, 60.0);
    const double k = 2 * M_PI / p.wavelength_u_um;
    double worst = 0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        for (std::size_t c = 0; c < 3; ++c) {
            const auto& v = mesh.positions[mesh.triangles[t][c]];
            // z = A sin(kx) sin(ky): the exact normal (-∂z/∂x, -∂z/∂y, 1).
            double g[3] = {-k * std::cos(k * v.x) * std::sin(k * v.y),
                           -k * std::sin(k * v.x) * std::cos(k * v.y), 1.0};
            const double l = std::sqrt(g[0] * g[0] + g[1] * g[1] + 1);
            const float e[3] = {float(g[0] / l), float(g[1] / l), float(g[2] / l)};
            worst = std::max(worst, 1 - Dot3(e, &n[12 * t + 3 * (c + 1)]));
        }
    }
    // Without the faces across the border, border vertices are off by up to
    // half the tilt between neighbouring faces.
    EXPECT_LT(worst, 5e-4);
}

TEST(ShadingNormals, AngleWeightingIgnoresHowAFaceIsSplit) {
    // Two planes meeting at 20° in a vertex, each covering a 90° wedge around
    // it: one wedge as three triangles, the other as one. Weighted by corner
    // angle the vertex normal is the bisector, whatever the split.
    const double t = std::tan(10.0 * M_PI / 180);
    mg::Mesh mesh;
    mesh.positions.push_back({0, 0, 0});
    auto at = [&](double deg, double slope) {
        const double a = deg * M_PI / 180;
        mesh.positions.push_back(
            {float(std::cos(a)), float(std::sin(a)), float(slope * std::sin(a))});
        return std::uint32_t(mesh.positions.size() - 1);
    };
    const std::uint32_t a0 = at(45, t), a1 = at(75, t), a2 = at(105, t), a3 = at(135, t);
    const std::uint32_t b0 = at(225, -t), b1 = at(315, -t);
    mesh.triangles = {{0, a0, a1}, {0, a1, a2}, {0, a2, a3}, {0, b0, b1}};
    const auto n = bs::detail::TriangleNormals(mesh, 30.0);
    const float up[3] = {0, 0, 1};
    for (std::size_t tri = 0; tri < 4; ++tri) {
        EXPECT_NEAR(Dot3(up, &n[12 * tri + 3]), 1.0, 1e-6) << tri;  // corner 0 is the vertex
    }
}
