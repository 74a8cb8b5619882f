// Reading, writing, validating and repairing microgeometry meshes.
//
// Formats (chosen by the file name's extension, case-insensitive):
//   .obj  Wavefront OBJ (text): v, vn, f (v, v/vt, v//vn, v/vt/vn, negative
//         indices); other statements are skipped.
//   .ply  Stanford PLY: ascii, binary_little_endian, binary_big_endian;
//         written binary_little_endian by default.
//   .stl  STL, ASCII or binary (detected from the content); written binary by
//         default. STL stores separate triangles: coincident corners (equal
//         float coordinates) are merged into shared vertices on read.
//   .off  OFF / NOFF / COFF text (header letters, '#' comments).
// Polygons with more than three vertices are triangulated on read: a quad is
// split along its shorter diagonal (the other one if that would fold the quad),
// a larger polygon is ear-clipped in the plane of its Newell normal, keeping
// the polygon's orientation. Per-vertex normals are read and written where the
// format holds them (PLY nx ny nz, OBJ vn, NOFF). PLY, OBJ and OFF files
// written here also carry the mesh's Tiling in a comment
// ("microscatter tiling min_x min_y max_x max_y periodic|open"), read back on
// load (ReadReport::tiling_recorded says whether a file had it). Text formats
// print the shortest decimal that reads back as the same float (at most
// max_digits10 = 9 significant digits), so every format round-trips positions
// and normals exactly.
//
// Errors: an unknown extension is InvalidArgument listing the allowed ones; a
// file that cannot be opened, read or written is IoError; an empty, truncated
// or malformed file, or one with no triangles, is DataError naming the file and
// the line (text) or element (binary). Outputs are written atomically
// (microscatter::AtomicOutput): a failed write leaves an existing file intact.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "microscatter/microgeom/mesh.h"

namespace microscatter::microgeom {

enum class MeshFormat { kObj, kPly, kStl, kOff };

// The format for `path`'s extension; InvalidArgument listing .obj, .ply, .stl
// and .off otherwise.
MeshFormat MeshFormatFromPath(const std::string& path);
std::string_view MeshFormatName(MeshFormat format);  // "OBJ", "PLY", "STL", "OFF"

// ---------------------------------------------------------------------------
// Validation

enum class DefectKind {
    // errors: the mesh cannot be used (ray tracing, CGAL, subdivision) as it is
    kNonFiniteVertex,          // a coordinate is NaN or infinite
    kIndexOutOfRange,          // a triangle names a vertex that does not exist
    kCollapsedFace,            // a triangle names the same vertex twice
    kDuplicateFace,            // a triangle on the same three vertices as an earlier one
    kNonManifoldEdge,          // an edge shared by more than two triangles
    kNonManifoldVertex,        // a vertex whose triangles form several fans (touching sheets)
    kInconsistentOrientation,  // an edge traversed in the same direction by its two triangles
    kBadNormals,               // normals present but not one finite unit-ish vector per vertex
    // warnings: reported, not fatal
    kDegenerateFace,      // zero area (three collinear or coincident corners, exact test)
    kCoincidentVertices,  // distinct vertices at the same position (cracks, unwelded STL)
    kUnreferencedVertex,  // a vertex no triangle uses
    kBoundaryEdge,        // an edge of only one triangle: the surface is open
};

enum class Severity { kWarning, kError };

// "non-finite vertex", "non-manifold edge", ...
std::string_view DefectKindName(DefectKind kind);
Severity DefectSeverity(DefectKind kind);

// Where a defect is, for a user to find it. Unused fields are kNone.
struct DefectLocation {
    static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
    std::uint32_t face = kNone;          // the triangle (index into Mesh::triangles)
    std::uint32_t other_face = kNone;    // the triangle it conflicts with, if any
    std::uint32_t vertex = kNone;        // the vertex, or an edge's first vertex
    std::uint32_t other_vertex = kNone;  // an edge's second vertex, or the coincident vertex
    Vec3f position;                      // the vertex, the edge's midpoint or the face's centroid
};

struct Defect {
    DefectKind kind;
    Severity severity;
    std::size_t count = 0;                  // faces, edges or vertices affected
    std::vector<DefectLocation> locations;  // the first few (at most kMaxDefectLocations)
};
inline constexpr std::size_t kMaxDefectLocations = 8;

struct ValidationReport {
    std::string source;
    std::size_t vertex_count = 0;
    std::size_t triangle_count = 0;
    std::size_t boundary_edge_count = 0;  // 0 for a closed surface
    std::size_t component_count = 0;      // triangles connected through shared vertices
    std::vector<Defect> defects;          // one entry per kind found, errors first

    bool closed() const { return triangle_count > 0 && boundary_edge_count == 0; }
    bool has_errors() const;
    bool has_warnings() const;
    // Affected count of `kind` (0 if not found), and its entry (nullptr if none).
    std::size_t count(DefectKind kind) const;
    const Defect* find(DefectKind kind) const;
    // Human-readable, one line per defect kind with its first locations.
    std::string Summary() const;
};

// Checks everything listed in DefectKind. Linear in the mesh size (plus a sort
// of the positions for coincident vertices), parallel over vertices: about
// 3 CPU-seconds for 8.4 M triangles. Never throws for a bad mesh: that is what
// the report is for.
ValidationReport Validate(const Mesh& mesh);

// ---------------------------------------------------------------------------
// Repair (only when asked)

struct RepairReport {
    std::size_t removed_non_finite_faces = 0;    // faces touching a NaN/inf vertex
    std::size_t removed_out_of_range_faces = 0;  // faces naming a vertex that does not exist
    std::size_t merged_vertices = 0;             // coincident vertices welded into one
    std::size_t removed_collapsed_faces = 0;     // faces left with fewer than three vertices
    std::size_t removed_duplicate_faces = 0;
    std::size_t removed_unreferenced_vertices = 0;
    std::size_t flipped_faces = 0;             // reoriented to agree with their neighbours
    std::size_t duplicated_vertices = 0;       // non-manifold vertices split into one per fan
    std::size_t removed_degenerate_faces = 0;  // zero-area faces removed (edges collapsed)
    std::size_t stitched_edges = 0;            // border edge pairs stitched together
    bool normals_dropped = false;              // the input had normals and the topology changed

    bool changed() const;
    // One line per change, or "nothing to repair".
    std::string Summary() const;
};

// Repairs `mesh` in place with CGAL Polygon_mesh_processing, in this order:
// drop faces with non-finite or out-of-range vertices; repair_polygon_soup
// (weld coincident vertices, drop collapsed and duplicate faces and unused
// vertices); orient_polygon_soup (consistent orientation, non-manifold
// vertices and edges split); then, per connected component, the orientation
// is chosen so that a closed component bounds a positive volume (normals
// outward) and an open one faces +z on balance (the patch convention); then
// remove_degenerate_faces, stitch_borders and duplicate_non_manifold_vertices.
// Vertex normals are kept if nothing changed, dropped (normals_dropped) if
// anything did: recompute them. Tiling and source are kept.
RepairReport Repair(Mesh& mesh);

// ---------------------------------------------------------------------------
// Reading and writing

struct ReadOptions {
    bool normals = true;   // read per-vertex normals where the file has them
    bool validate = true;  // run Validate; DataError (with the report) on errors
    bool repair = false;   // run Repair after reading (then validate the result)
};

// What happened while reading, for tools to print.
struct ReadReport {
    MeshFormat format = MeshFormat::kPly;
    ValidationReport validation;  // of the mesh returned (after repair, if any)
    // Whether the file records the mesh's Tiling: PLY, OBJ and OFF files
    // written here carry it in a comment. When false (STL, or a file from
    // elsewhere), Mesh::tiling is the lateral extent of the positions with
    // periodic = false: whether the patch tiles is then unknown, not "no".
    bool tiling_recorded = false;
    bool repaired = false;
    RepairReport repair;
    std::vector<std::string> notes;  // triangulated polygons, skipped statements, dropped normals
};

// Reads a mesh (format by extension). With options.validate (default), errors
// of Validate make it throw DataError whose message holds the report, unless
// options.repair is set, in which case Repair runs first and only errors left
// afterwards are fatal. Warnings never throw; they are in report->validation.
// Mesh::source is set to `path`.
Mesh ReadMesh(const std::string& path, const ReadOptions& options = {},
              ReadReport* report = nullptr);

struct WriteOptions {
    bool binary = true;   // PLY and STL: binary (default) or ASCII; OBJ and OFF are text
    bool normals = true;  // write per-vertex normals if the mesh has them (PLY, OBJ, OFF)
};

// Writes `mesh` (format by extension) atomically. InvalidArgument for an
// unknown extension or out-of-range indices (CheckIndices), IoError if the
// file cannot be written (an existing file is then left as it was).
void WriteMesh(const std::string& path, const Mesh& mesh, const WriteOptions& options = {});

}  // namespace microscatter::microgeom
