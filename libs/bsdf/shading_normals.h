// Per-triangle normals the path tracer reads: the geometric (face) normal,
// which decides the side a path arrives from, and a shading normal at each
// corner, interpolated across the triangle at a hit so that a tessellated
// curved surface reflects like the smooth one it stands for instead of as
// a set of flat facets (each facet would send its light into one direction).
#pragma once

#include <vector>

#include "microscatter/microgeom/mesh.h"

namespace microscatter::bsdf::detail {

// 12 floats per triangle: face normal (microgeom::FaceNormals), then the
// shading normals of corners 0, 1, 2 (unit); 3 floats (the face normal) when
// crease_deg <= 0. A corner's normal is the angle-weighted mean (Thürmer &
// Wüthrich 1998, as microgeom's pseudonormals) of the face normals around its
// vertex that lie within `crease_deg` of the triangle's own, so sharp edges
// (V-grooves, a cap meeting its base) stay sharp. On a periodic patch, the
// faces across the tile border count as neighbours.
std::vector<float> TriangleNormals(const microgeom::Mesh& mesh, double crease_deg);

}  // namespace microscatter::bsdf::detail
