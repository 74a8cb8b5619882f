// Self-intersection check of the slicer's input (slice.h): CGAL's
// Polygon_mesh_processing on a Surface_mesh, the only CGAL translation unit of
// the library (CGAL is slow to compile).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <fmt/format.h>

#include <iterator>
#include <utility>
#include <vector>

#include "microscatter/core/error.h"
#include "microscatter/dlp/slice.h"

namespace microscatter::dlp {

void CheckSelfIntersections(const microgeom::Mesh& mesh) {
    using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
    using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
    using Face = SurfaceMesh::Face_index;
    microgeom::CheckIndices(mesh);
    SurfaceMesh surface;
    std::vector<SurfaceMesh::Vertex_index> vertices;
    vertices.reserve(mesh.positions.size());
    for (const microgeom::Vec3f& p : mesh.positions) {
        vertices.push_back(surface.add_vertex(Kernel::Point_3(p.x, p.y, p.z)));
    }
    std::vector<std::uint32_t> face_of;  // Surface_mesh face -> triangle index
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const auto& tri = mesh.triangles[t];
        const Face f = surface.add_face(vertices[tri[0]], vertices[tri[1]], vertices[tri[2]]);
        if (f == SurfaceMesh::null_face()) {
            throw InvalidArgument(fmt::format(
                "{}: triangle {} does not fit an oriented 2-manifold (validate the mesh first)",
                mesh.source, t));
        }
        face_of.push_back(static_cast<std::uint32_t>(t));
    }
    std::vector<std::pair<Face, Face>> pairs;
    CGAL::Polygon_mesh_processing::self_intersections<CGAL::Parallel_if_available_tag>(
        faces(surface), surface, std::back_inserter(pairs));
    if (pairs.empty()) return;
    std::string where;
    auto centroid = [&](Face f) {
        const auto& tri = mesh.triangles[face_of[static_cast<std::size_t>(f)]];
        microgeom::Vec3f c;
        for (int k = 0; k < 3; ++k) {
            c.x += mesh.positions[tri[k]].x / 3;
            c.y += mesh.positions[tri[k]].y / 3;
            c.z += mesh.positions[tri[k]].z / 3;
        }
        return c;
    };
    for (std::size_t k = 0; k < pairs.size() && k < 4; ++k) {
        const auto a = centroid(pairs[k].first);
        where += fmt::format("\n  triangles {} and {} (near {:.6g}, {:.6g}, {:.6g})",
                             static_cast<std::size_t>(pairs[k].first),
                             static_cast<std::size_t>(pairs[k].second), a.x, a.y, a.z);
    }
    throw InvalidArgument(fmt::format(
        "{}: the mesh intersects itself ({} pairs of triangles cross), so it does not bound one "
        "volume; first:{}",
        mesh.source, pairs.size(), where));
}

}  // namespace microscatter::dlp
