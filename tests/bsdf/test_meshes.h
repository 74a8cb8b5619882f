// Small meshes the bsdf tests and benchmarks build in code: heightfields on
// a grid and extruded profiles.
#pragma once

#include <cmath>
#include <functional>
#include <random>
#include <utility>
#include <vector>

#include "microscatter/microgeom/mesh.h"

namespace microscatter::test {

// A heightfield patch z = h(x, y) on [0, lx] × [0, ly], nx × ny quads of two
// triangles, normals up; periodic: its tile repeats (h must).
inline microgeom::Mesh Heightfield(const std::function<double(double, double)>& h, double lx,
                                   double ly, int nx, int ny, bool periodic = false) {
    microgeom::Mesh mesh;
    for (int j = 0; j <= ny; ++j) {
        for (int i = 0; i <= nx; ++i) {
            const double x = lx * i / nx, y = ly * j / ny;
            mesh.positions.push_back(microgeom::Vec3f{float(x), float(y), float(h(x, y))});
        }
    }
    auto at = [&](int i, int j) { return unsigned(j * (nx + 1) + i); };
    for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
            mesh.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            mesh.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    }
    mesh.tiling.tile = microgeom::Box2{0.0, 0.0, lx, ly};
    mesh.tiling.periodic = periodic;
    mesh.source = "test heightfield";
    return mesh;
}

// A profile z(x) given by a polyline (x_k, z_k), x increasing or repeated for
// a vertical wall, extruded along y over [0, ly] in ny rows; normals up (a
// wall stepping up faces −x).
inline microgeom::Mesh Profile(const std::vector<std::pair<double, double>>& xz, double ly,
                               int ny) {
    microgeom::Mesh mesh;
    const int nx = int(xz.size()) - 1;
    for (int j = 0; j <= ny; ++j) {
        for (const auto& [x, z] : xz) {
            mesh.positions.push_back(microgeom::Vec3f{float(x), float(ly * j / ny), float(z)});
        }
    }
    auto at = [&](int i, int j) { return unsigned(j * (nx + 1) + i); };
    for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
            mesh.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            mesh.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    }
    mesh.tiling.tile = microgeom::Box2{xz.front().first, 0.0, xz.back().first, ly};
    mesh.source = "test profile";
    return mesh;
}

// A Gaussian random rough periodic tile of side l: the sum of `count`
// cosines with random phases whose wave vectors lie on the tile's reciprocal
// lattice, Gaussian-distributed for a correlation length corr, scaled to the
// rms height sq; n × n quads; the same tile for the same seed.
inline microgeom::Mesh RoughTile(double l, double sq, double corr, std::size_t count, unsigned seed,
                                 int n) {
    constexpr double kPi = 3.14159265358979323846;
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::uniform_real_distribution<double> phase(0.0, 2 * kPi);
    struct Cos {
        double kx, ky, phi;
    };
    std::vector<Cos> waves;
    while (waves.size() < count) {
        const double kx = std::round(normal(rng) * l / (kPi * corr)) * 2 * kPi / l;
        const double ky = std::round(normal(rng) * l / (kPi * corr)) * 2 * kPi / l;
        if (kx != 0.0 || ky != 0.0) waves.push_back({kx, ky, phase(rng)});
    }
    const double a = sq * std::sqrt(2.0 / double(waves.size()));
    return Heightfield(
        [&](double x, double y) {
            double z = 0.0;
            for (const Cos& w : waves) z += std::cos(w.kx * x + w.ky * y + w.phi);
            return a * z;
        },
        l, l, n, n, true);
}

}  // namespace microscatter::test
