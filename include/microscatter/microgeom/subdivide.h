// Subdivision of microgeometry meshes (thesis §3.3.1): split triangles until
// no edge is longer than a bound (the thesis uses 0.3 µm) before a mesh is
// displaced by noise or macro-geometry, so that the displacement is not
// undersampled; and Loop subdivision, which smooths.
#pragma once

#include "microscatter/microgeom/mesh.h"

namespace microscatter::microgeom {

// Longest edge of any triangle, µm (0 for an empty mesh).
double MaxEdgeLength(const Mesh& mesh);

// Splits every edge longer than max_edge_um at its midpoint, pass after pass,
// until no edge is longer. Geometry does not move: new vertices lie on the
// old edges, so the surface, its area and its volume are unchanged (up to
// rounding the midpoints to float).
//
// Each pass marks the edges longer than the bound and splits each triangle by
// how many of its edges are marked. A triangle's longest edge is always among
// them (it is at least as long as any marked edge), which makes every split a
// longest-edge bisection (Rivara 1984, "Algorithms for refining triangular
// grids suitable for adaptive and multigrid techniques", IJNME 20; the "4T-LE"
// partition for two marked edges): one marked edge → two triangles, two →
// three; except that three marked edges use the regular 1-to-4 split, whose
// children are similar to their parent. Both keep triangle quality: Rivara
// proves that longest-edge bisection never makes an angle smaller than half
// the input's smallest, and the tests check that bound on jittered grids and
// slivers (measured: the smallest angle is kept to 1%). A marked edge gets
// one midpoint vertex shared by all its triangles, so the result stays
// conforming (no T-junctions) and keeps the winding of every triangle.
//
// Periodic tiles stay periodic: whether an edge is split depends only on its
// length, and its midpoint only on its end points, so matching opposite
// borders are split identically (the tile box is kept).
//
// Normals: when the mesh carries angle-weighted pseudonormals they are
// recomputed on the result (an interpolated pseudonormal is not the
// pseudonormal of the new vertex, which lies in flat faces or on an edge);
// other per-vertex normals are interpolated (normalised mean of the edge's two
// end points) and normal_kind is kept.
//
// New vertices are appended after the original ones (which keep their
// indices), and the children of triangle t follow those of t − 1: the output
// is deterministic. Throws InvalidArgument when max_edge_um is not a positive
// finite number, for bad indices, or when the result would need more than
// 2^32 − 1 vertices (estimated from the area before any work, and checked
// exactly before each pass allocates).
Mesh SubdivideToMaxEdge(const Mesh& mesh, double max_edge_um);

// What LoopSubdivide did that a caller may need to tell its user.
struct LoopSubdivideReport {
    // The input was a periodic tile and at least one step ran: the border
    // moved, so the result does not tile (its tiling.periodic is false).
    bool periodicity_lost = false;
};

// Loop subdivision (Loop 1987; CGAL Subdivision_method_3::Loop_subdivision),
// `iterations` times: every triangle becomes four and all vertices move
// towards the smooth limit surface, so unlike SubdivideToMaxEdge it changes
// the shape: it shrinks convex parts, rounds edges and corners, and border
// vertices follow the border curve rule (corners of a patch are cut). A
// periodic tile therefore stops matching its copies: the result has
// tiling.periodic = false (tiling.tile is kept as the lateral extent), and
// report->periodicity_lost says so (with 0 iterations nothing moves and the
// tiling is kept). To refine a tile and keep it tileable, use
// SubdivideToMaxEdge. Normals are recomputed when the input had angle-weighted
// ones and dropped otherwise. Throws InvalidArgument for iterations outside
// [0, 10] or bad indices, and DataError when the mesh is not an oriented
// 2-manifold (see cgal_bridge).
Mesh LoopSubdivide(const Mesh& mesh, int iterations, LoopSubdivideReport* report = nullptr);

}  // namespace microscatter::microgeom
