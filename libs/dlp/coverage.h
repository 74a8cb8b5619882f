// PRIVATE header (libs/dlp): the exact coverage arithmetic of the raster
// engine (slice.h), apart so that the tests can check it piece by piece.
//
// Coordinates are in grid units: x and y in pixels (relative to a region's
// corner), z in layers. A Region holds two buffers over w × h pixels:
//   cells   the signed-area accumulator of the cross-sections, (w + 1) per row;
//           a running sum along a row turns it into coverage;
//   direct  per-pixel terms that need no running sum (exact mode's surface
//           integrals).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace microscatter::dlp::detail {

struct GridPoint {
    double x, y, z;
};

class Region {
  public:
    void Reset(int width, int height);
    int width() const { return w_; }
    int height() const { return h_; }

    // Adds weight × the signed area to the left of the directed segment
    // (x0, y0) → (x1, y1) within each pixel row it crosses, summed over a
    // closed loop: weight × the area the loop encloses counter-clockwise (y
    // up), pixel by pixel. The segment must lie within [0, w] × [0, h].
    void AddSegment(double x0, double y0, double x1, double y1, double weight);

    // Adds ∫ (z − z_bottom) dA over the polygon's projection onto z = 0,
    // clipped to each pixel, signed by the projected polygon's orientation
    // (counter-clockwise positive). `z` of each vertex is taken relative to
    // z_bottom already. The polygon must lie within [0, w] × [0, h].
    void AddLinearIntegral(const std::vector<GridPoint>& polygon);

    // Writes pixel (i, j) — the running sum of the cells along row j up to i,
    // plus the per-pixel terms, in double, rounded once to float — to
    // out[row·w + col], col = flip_x ? w − 1 − i : i, row = flip_y ? h − 1 − j
    // : j. Leaves the region empty for the next Reset (which then need not
    // clear it). Only cells that were touched are read: the others add 0.
    void Resolve(float* out, bool flip_x, bool flip_y);

  private:
    void AddDirect(const std::vector<GridPoint>& polygon, int column, int row);
    void Touch(int column, int row) {
        touched_[static_cast<std::size_t>(row) * words_ + (column >> 6)] |= std::uint64_t{1}
                                                                            << (column & 63);
    }
    int w_ = 0, h_ = 0;
    std::size_t words_ = 0;                               // bitmask words per row, (w + 1) columns
    std::vector<double> cells_;                           // (w + 1) per row
    std::vector<std::uint64_t> touched_;                  // which cells are non-zero
    std::vector<std::pair<std::size_t, double>> direct_;  // (j·w + i, term)
    std::vector<GridPoint> scratch_[4];
};

// The directed cross-section of triangle (a, b, c) (counter-clockwise seen
// from outside) with the plane z = zc: a vertex with z ≥ zc counts as above,
// so a face lying in the plane gives nothing. The segment has the inside on
// its left (seen from +z). Edge points are computed from the edge's
// lower-indexed vertex so that the two triangles sharing an edge give the same
// point bit for bit. Returns false when the triangle does not cross.
bool CrossSection(const std::array<const GridPoint*, 3>& v, const std::array<unsigned, 3>& index,
                  double zc, std::array<double, 4>& segment);

// The triangle clipped to the slab z_bottom ≤ z ≤ z_bottom + 1, z made
// relative to z_bottom; empty when it misses the slab.
void ClipToSlab(const std::array<const GridPoint*, 3>& v, double z_bottom,
                std::vector<GridPoint>& polygon);

// ∫ z dA over a planar polygon's projection (signed, counter-clockwise
// positive): the fan's signed areas times the mean z of their corners, exact
// for z linear over the polygon.
double LinearIntegral(const std::vector<GridPoint>& polygon);

}  // namespace microscatter::dlp::detail
