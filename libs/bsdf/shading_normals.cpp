#include "shading_normals.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "microscatter/microgeom/normals.h"

namespace microscatter::bsdf::detail {
namespace {

using V3 = std::array<double, 3>;

V3 Sub(const microgeom::Vec3f& a, const microgeom::Vec3f& b) {
    return {double(a.x) - b.x, double(a.y) - b.y, double(a.z) - b.z};
}
double Dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 Unit(const V3& a) {
    const double l = std::sqrt(Dot(a, a));
    return l > 0 ? V3{a[0] / l, a[1] / l, a[2] / l} : V3{0, 0, 0};
}
double Angle(const V3& a, const V3& b) {
    const double l = std::sqrt(Dot(a, a) * Dot(b, b));
    return l > 0 ? std::acos(std::clamp(Dot(a, b) / l, -1.0, 1.0)) : 0.0;
}

}  // namespace

std::vector<float> TriangleNormals(const microgeom::Mesh& mesh, double crease_deg) {
    const std::vector<microgeom::Vec3f> faces = microgeom::FaceNormals(mesh);
    const std::size_t nt = mesh.triangles.size();
    const std::size_t nv = mesh.positions.size();
    if (crease_deg <= 0.0) {
        std::vector<float> out(3 * nt);
        for (std::size_t t = 0; t < nt; ++t) {
            out[3 * t] = faces[t].x;
            out[3 * t + 1] = faces[t].y;
            out[3 * t + 2] = faces[t].z;
        }
        return out;
    }
    std::vector<V3> face(nt);
    std::vector<std::array<double, 3>> corner_angle(nt);
    std::vector<float> out(12 * nt);
    for (std::size_t t = 0; t < nt; ++t) {
        face[t] = {double(faces[t].x), double(faces[t].y), double(faces[t].z)};
        const auto& tri = mesh.triangles[t];
        const auto& p0 = mesh.positions[tri[0]];
        const auto& p1 = mesh.positions[tri[1]];
        const auto& p2 = mesh.positions[tri[2]];
        corner_angle[t] = {Angle(Sub(p1, p0), Sub(p2, p0)), Angle(Sub(p2, p1), Sub(p0, p1)),
                           Angle(Sub(p0, p2), Sub(p1, p2))};
        for (std::size_t a = 0; a < 3; ++a) out[12 * t + a] = float(face[t][a]);
    }

    // Vertices that coincide across the tile border of a periodic patch are
    // one vertex for this purpose: map each to a representative.
    std::vector<std::uint32_t> rep(nv);
    for (std::size_t v = 0; v < nv; ++v) rep[v] = std::uint32_t(v);
    if (mesh.tiling.periodic) {
        const auto& tile = mesh.tiling.tile;
        const double w = tile.width(), h = tile.height();
        const double q = 1e-6 * std::max(w, h);
        std::unordered_map<std::uint64_t, std::uint32_t> seen;
        auto wrap = [q](double x, double lo, double period) {
            double r = std::fmod(x - lo, period);
            if (r < 0) r += period;
            if (period - r < q) r = 0;  // the far border is the near one
            return r;
        };
        for (std::size_t v = 0; v < nv; ++v) {
            const auto& p = mesh.positions[v];
            const bool border = std::fabs(p.x - tile.min_x) < q ||
                                std::fabs(p.x - tile.max_x) < q ||
                                std::fabs(p.y - tile.min_y) < q || std::fabs(p.y - tile.max_y) < q;
            if (!border) continue;
            const auto ix = std::int64_t(std::llround(wrap(p.x, tile.min_x, w) / q));
            const auto iy = std::int64_t(std::llround(wrap(p.y, tile.min_y, h) / q));
            const auto iz = std::int64_t(std::llround(double(p.z) / q));
            const std::uint64_t key = std::uint64_t(ix) * 0x9E3779B97F4A7C15ull ^
                                      std::uint64_t(iy) * 0xC2B2AE3D27D4EB4Full ^
                                      std::uint64_t(iz) * 0x165667B19E3779F9ull;
            auto [it, inserted] = seen.emplace(key, std::uint32_t(v));
            if (!inserted) rep[v] = it->second;
        }
    }
    // Faces around each representative vertex (CSR).
    std::vector<std::uint32_t> start(nv + 1, 0);
    for (const auto& tri : mesh.triangles) {
        for (std::uint32_t v : tri) ++start[rep[v] + 1];
    }
    for (std::size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    std::vector<std::uint32_t> ring(3 * nt);
    std::vector<std::uint8_t> ring_corner(3 * nt);
    for (std::size_t t = 0; t < nt; ++t) {
        for (std::uint8_t k = 0; k < 3; ++k) {
            const std::uint32_t r = rep[mesh.triangles[t][k]];
            ring[fill[r]] = std::uint32_t(t);
            ring_corner[fill[r]] = k;
            ++fill[r];
        }
    }
    const double cos_crease = std::cos(crease_deg * 3.14159265358979323846 / 180.0);
    for (std::size_t t = 0; t < nt; ++t) {
        for (std::size_t k = 0; k < 3; ++k) {
            const std::uint32_t r = rep[mesh.triangles[t][k]];
            V3 sum{0, 0, 0};
            for (std::uint32_t i = start[r]; i < start[r + 1]; ++i) {
                const std::uint32_t f = ring[i];
                if (Dot(face[f], face[t]) < cos_crease) continue;
                const double a = corner_angle[f][ring_corner[i]];
                for (std::size_t c = 0; c < 3; ++c) sum[c] += a * face[f][c];
            }
            const V3 n = Dot(sum, sum) > 0 ? Unit(sum) : face[t];
            for (std::size_t c = 0; c < 3; ++c) out[12 * t + 3 * (k + 1) + c] = float(n[c]);
        }
    }
    return out;
}

}  // namespace microscatter::bsdf::detail
