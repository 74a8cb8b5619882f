// Closed test meshes for the dlp tests, in µm, outward normals.
#pragma once

#include <array>
#include <cmath>
#include <map>
#include <utility>

#include "microscatter/microgeom/mesh.h"

namespace microscatter::dlp::testing {

using microgeom::Mesh;
using microgeom::Vec3f;

inline Mesh Box(double sx, double sy, double sz) {
    Mesh m;
    m.source = "box";
    for (int k = 0; k < 8; ++k) {
        m.positions.push_back({static_cast<float>((k & 1) ? sx : 0.0),
                               static_cast<float>((k & 2) ? sy : 0.0),
                               static_cast<float>((k & 4) ? sz : 0.0)});
    }
    // Faces as quads (counter-clockwise from outside), split in two.
    const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                             {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : quads) {
        m.triangles.push_back({static_cast<std::uint32_t>(q[0]), static_cast<std::uint32_t>(q[1]),
                               static_cast<std::uint32_t>(q[2])});
        m.triangles.push_back({static_cast<std::uint32_t>(q[0]), static_cast<std::uint32_t>(q[2]),
                               static_cast<std::uint32_t>(q[3])});
    }
    return m;
}

// An icosahedron subdivided `levels` times, projected onto the sphere.
inline Mesh Sphere(double radius, int levels) {
    Mesh m;
    m.source = "sphere";
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<std::array<double, 3>> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                            {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                            {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    std::vector<std::array<std::uint32_t, 3>> f = {
        {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
        {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    auto normalise = [](std::array<double, 3>& p) {
        const double n = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        for (double& c : p) c /= n;
    };
    for (auto& p : v) normalise(p);
    for (int l = 0; l < levels; ++l) {
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
        auto middle = [&](std::uint32_t a, std::uint32_t b) {
            const auto key = std::minmax(a, b);
            const auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            std::array<double, 3> p = {(v[a][0] + v[b][0]) / 2, (v[a][1] + v[b][1]) / 2,
                                       (v[a][2] + v[b][2]) / 2};
            normalise(p);
            v.push_back(p);
            const auto index = static_cast<std::uint32_t>(v.size() - 1);
            mid[key] = index;
            return index;
        };
        std::vector<std::array<std::uint32_t, 3>> g;
        for (const auto& tri : f) {
            const std::uint32_t a = middle(tri[0], tri[1]), b = middle(tri[1], tri[2]),
                                c = middle(tri[2], tri[0]);
            g.push_back({tri[0], a, c});
            g.push_back({tri[1], b, a});
            g.push_back({tri[2], c, b});
            g.push_back({a, b, c});
        }
        f.swap(g);
    }
    for (const auto& p : v) {
        m.positions.push_back({static_cast<float>(p[0] * radius), static_cast<float>(p[1] * radius),
                               static_cast<float>(p[2] * radius)});
    }
    for (const auto& tri : f) m.triangles.push_back({tri[0], tri[1], tri[2]});
    return m;
}

// A prism over a regular `sides`-gon of circumradius `radius`, height `height`.
inline Mesh Cylinder(double radius, double height, int sides) {
    Mesh m;
    m.source = "cylinder";
    const double pi = 3.14159265358979323846;
    for (int z = 0; z < 2; ++z) {
        for (int k = 0; k < sides; ++k) {
            const double a = 2 * pi * k / sides;
            m.positions.push_back({static_cast<float>(radius * std::cos(a)),
                                   static_cast<float>(radius * std::sin(a)),
                                   static_cast<float>(z * height)});
        }
    }
    m.positions.push_back({0, 0, 0});
    m.positions.push_back({0, 0, static_cast<float>(height)});
    const auto n = static_cast<std::uint32_t>(sides);
    const std::uint32_t bottom = 2 * n, top = 2 * n + 1;
    for (std::uint32_t k = 0; k < n; ++k) {
        const std::uint32_t l = (k + 1) % n;
        m.triangles.push_back({k, l, n + l});
        m.triangles.push_back({k, n + l, n + k});
        m.triangles.push_back({bottom, l, k});
        m.triangles.push_back({top, n + k, n + l});
    }
    return m;
}

// Rotates about the unit axis (ax, ay, az) by `angle` radians (Rodrigues).
inline void Rotate(Mesh& m, double ax, double ay, double az, double angle) {
    const double c = std::cos(angle), s = std::sin(angle), k = 1 - c;
    for (Vec3f& p : m.positions) {
        const double x = p.x, y = p.y, z = p.z;
        p = {static_cast<float>((c + ax * ax * k) * x + (ax * ay * k - az * s) * y +
                                (ax * az * k + ay * s) * z),
             static_cast<float>((ay * ax * k + az * s) * x + (c + ay * ay * k) * y +
                                (ay * az * k - ax * s) * z),
             static_cast<float>((az * ax * k - ay * s) * x + (az * ay * k + ax * s) * y +
                                (c + az * az * k) * z)};
    }
}

inline void Translate(Mesh& m, double dx, double dy, double dz) {
    for (Vec3f& p : m.positions) {
        p = {static_cast<float>(p.x + dx), static_cast<float>(p.y + dy),
             static_cast<float>(p.z + dz)};
    }
}

}  // namespace microscatter::dlp::testing
