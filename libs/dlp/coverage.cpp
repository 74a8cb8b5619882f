// The exact coverage arithmetic (coverage.h).
#include "coverage.h"

#include <algorithm>
#include <cmath>

namespace microscatter::dlp::detail {

void Region::Reset(int width, int height) {
    // Resolve leaves the buffers zero, so only growth needs clearing.
    w_ = width;
    h_ = height;
    words_ = static_cast<std::size_t>(w_ + 1 + 63) / 64;
    const std::size_t cells = static_cast<std::size_t>(w_ + 1) * h_;
    if (cells_.size() < cells) cells_.assign(cells, 0.0);
    if (touched_.size() < words_ * h_) touched_.assign(words_ * h_, 0);
    direct_.clear();
}

void Region::Resolve(float* out, bool flip_x, bool flip_y) {
    std::sort(direct_.begin(), direct_.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    auto next = direct_.begin();
    const auto last = direct_.end();
    for (int j = 0; j < h_; ++j) {
        double* cells = cells_.data() + static_cast<std::size_t>(j) * (w_ + 1);
        std::uint64_t* bits = touched_.data() + static_cast<std::size_t>(j) * words_;
        float* row = out + static_cast<std::size_t>(flip_y ? h_ - 1 - j : j) * w_;
        const std::size_t row_start = static_cast<std::size_t>(j) * w_;
        double sum = 0.0;
        for (std::size_t word = 0; word < words_; ++word) {
            std::uint64_t b = bits[word];
            bits[word] = 0;
            const int i0 = static_cast<int>(word * 64);
            const int i1 = std::min(i0 + 64, w_);
            const bool direct_here =
                next != last &&
                next->first < row_start + static_cast<std::size_t>(std::max(i1, i0));
            if (b == 0 && !direct_here) {
                // No cell changes the running sum here.
                if (i1 > i0) {
                    const auto value = static_cast<float>(sum);
                    if (flip_x) {
                        std::fill(row + (w_ - i1), row + (w_ - i0), value);
                    } else {
                        std::fill(row + i0, row + i1, value);
                    }
                }
                continue;
            }
            for (int i = i0; i < i1; ++i) {
                if ((b >> (i - i0)) & 1u) {
                    sum += cells[i];
                    cells[i] = 0.0;
                }
                double value = sum;
                while (next != last && next->first == row_start + static_cast<std::size_t>(i)) {
                    value += next->second;
                    ++next;
                }
                row[flip_x ? w_ - 1 - i : i] = static_cast<float>(value);
            }
        }
        cells[w_] = 0.0;  // the column right of the region: touched, never read
    }
}

void Region::AddSegment(double x0, double y0, double x1, double y1, double weight) {
    const double dx = x1 - x0, dy = y1 - y0;
    if (dy == 0.0) return;  // a horizontal piece encloses no area with the rows
    // The segment's parameters where it crosses whole x or y values, merged
    // in order: each piece between two lies within one pixel.
    const double step_x = dx > 0 ? 1.0 : -1.0, step_y = dy > 0 ? 1.0 : -1.0;
    double next_x = dx > 0 ? std::floor(x0) + 1.0 : std::ceil(x0) - 1.0;
    double next_y = dy > 0 ? std::floor(y0) + 1.0 : std::ceil(y0) - 1.0;
    double t_x = dx != 0.0 ? (next_x - x0) / dx : 2.0;
    double t_y = (next_y - y0) / dy;
    double px = x0, py = y0;
    const int last_column = w_ - 1, last_row = h_ - 1;
    while (true) {
        const bool end = std::min(t_x, t_y) >= 1.0;
        double qx, qy;
        if (end) {
            qx = x1;
            qy = y1;
        } else if (t_x < t_y) {
            qx = next_x;
            qy = y0 + t_x * dy;
        } else if (t_y < t_x) {
            qx = x0 + t_y * dx;
            qy = next_y;
        } else {  // through a pixel corner
            qx = next_x;
            qy = next_y;
        }
        if (!end) {
            const bool cross_x = t_x <= t_y, cross_y = t_y <= t_x;
            if (cross_x) {
                next_x += step_x;
                t_x = (next_x - x0) / dx;
            }
            if (cross_y) {
                next_y += step_y;
                t_y = (next_y - y0) / dy;
            }
        }
        const double piece_dy = qy - py;
        if (piece_dy != 0.0) {
            const double mx = 0.5 * (px + qx), my = 0.5 * (py + qy);
            // Round-off can put a midpoint a hair outside the region.
            const int column = std::clamp(static_cast<int>(std::floor(mx)), 0, last_column);
            const int row = std::clamp(static_cast<int>(std::floor(my)), 0, last_row);
            const double frac = std::clamp(mx - column, 0.0, 1.0);
            // Going up (piece_dy > 0) is a right-hand boundary: the area to
            // its right is outside, so it subtracts from the running sum.
            double* cell = cells_.data() + static_cast<std::size_t>(row) * (w_ + 1) + column;
            cell[0] -= weight * piece_dy * (1.0 - frac);
            cell[1] -= weight * piece_dy * frac;
            Touch(column, row);
            Touch(column + 1, row);
        }
        if (end) return;
        px = qx;
        py = qy;
    }
}

namespace {

// Splits `in` by the line coordinate[axis] = at into the parts below and
// above it (Sutherland–Hodgman on both sides at once); z is interpolated.
void SplitPolygon(const std::vector<GridPoint>& in, int axis, double at,
                  std::vector<GridPoint>& below, std::vector<GridPoint>& above) {
    below.clear();
    above.clear();
    const std::size_t n = in.size();
    auto coord = [axis](const GridPoint& p) { return axis == 0 ? p.x : p.y; };
    for (std::size_t k = 0; k < n; ++k) {
        const GridPoint& a = in[k];
        const GridPoint& b = in[(k + 1) % n];
        const double ca = coord(a) - at, cb = coord(b) - at;
        if (ca <= 0) below.push_back(a);
        if (ca >= 0) above.push_back(a);
        if ((ca < 0 && cb > 0) || (ca > 0 && cb < 0)) {
            const double s = ca / (ca - cb);
            GridPoint p{a.x + s * (b.x - a.x), a.y + s * (b.y - a.y), a.z + s * (b.z - a.z)};
            if (axis == 0) {
                p.x = at;
            } else {
                p.y = at;
            }
            below.push_back(p);
            above.push_back(p);
        }
    }
    if (below.size() < 3) below.clear();
    if (above.size() < 3) above.clear();
}

void Bounds(const std::vector<GridPoint>& poly, int axis, double& lo, double& hi) {
    lo = hi = axis == 0 ? poly[0].x : poly[0].y;
    for (const GridPoint& p : poly) {
        const double c = axis == 0 ? p.x : p.y;
        lo = std::min(lo, c);
        hi = std::max(hi, c);
    }
}

}  // namespace

double LinearIntegral(const std::vector<GridPoint>& poly) {
    double sum = 0.0;
    const GridPoint& o = poly[0];
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
        const GridPoint& a = poly[k];
        const GridPoint& b = poly[k + 1];
        const double twice_area = (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
        sum += twice_area * (o.z + a.z + b.z);
    }
    return sum / 6.0;
}

void Region::AddDirect(const std::vector<GridPoint>& poly, int column, int row) {
    if (poly.size() < 3) return;
    column = std::clamp(column, 0, w_ - 1);
    row = std::clamp(row, 0, h_ - 1);
    direct_.emplace_back(static_cast<std::size_t>(row) * w_ + column, LinearIntegral(poly));
}

void Region::AddLinearIntegral(const std::vector<GridPoint>& polygon) {
    if (polygon.size() < 3) return;
    std::vector<GridPoint>& strip = scratch_[0];
    std::vector<GridPoint>& rest_x = scratch_[1];
    std::vector<GridPoint>& cell = scratch_[2];
    std::vector<GridPoint>& rest_y = scratch_[3];
    rest_x = polygon;
    double x_lo, x_hi;
    Bounds(rest_x, 0, x_lo, x_hi);
    // Column by column: split off the strip left of the next whole x, then
    // the strip's cells row by row.
    for (int column = static_cast<int>(std::floor(x_lo)); !rest_x.empty(); ++column) {
        std::vector<GridPoint> remainder;
        if (column + 1 < x_hi) {
            SplitPolygon(rest_x, 0, column + 1.0, strip, remainder);
        } else {
            strip.swap(rest_x);
        }
        rest_x.swap(remainder);
        if (strip.empty()) continue;
        double y_lo, y_hi;
        Bounds(strip, 1, y_lo, y_hi);
        rest_y = strip;
        for (int row = static_cast<int>(std::floor(y_lo)); !rest_y.empty(); ++row) {
            std::vector<GridPoint> up;
            if (row + 1 < y_hi) {
                SplitPolygon(rest_y, 1, row + 1.0, cell, up);
            } else {
                cell.swap(rest_y);
            }
            rest_y.swap(up);
            AddDirect(cell, column, row);
        }
    }
}

bool CrossSection(const std::array<const GridPoint*, 3>& v, const std::array<unsigned, 3>& index,
                  double zc, std::array<double, 4>& segment) {
    const bool above[3] = {v[0]->z >= zc, v[1]->z >= zc, v[2]->z >= zc};
    if (above[0] == above[1] && above[1] == above[2]) return false;
    // The edge point, computed from the lower-indexed end.
    auto point = [&](int a, int b, double& x, double& y) {
        if (index[b] < index[a]) std::swap(a, b);
        const GridPoint& p = *v[a];
        const GridPoint& q = *v[b];
        const double s = (zc - p.z) / (q.z - p.z);
        x = p.x + s * (q.x - p.x);
        y = p.y + s * (q.y - p.y);
    };
    // Walking a → b → c → a, the segment runs from the edge that goes down
    // through the plane to the edge that comes up through it: then the
    // inside (behind the outward normal) is on its left.
    double from_x = 0, from_y = 0, to_x = 0, to_y = 0;
    for (int k = 0; k < 3; ++k) {
        const int l = (k + 1) % 3;
        if (above[k] && !above[l]) point(k, l, from_x, from_y);
        if (!above[k] && above[l]) point(k, l, to_x, to_y);
    }
    segment = {from_x, from_y, to_x, to_y};
    return true;
}

void ClipToSlab(const std::array<const GridPoint*, 3>& v, double z_bottom,
                std::vector<GridPoint>& polygon) {
    std::vector<GridPoint> tri = {*v[0], *v[1], *v[2]};
    for (GridPoint& p : tri) p.z -= z_bottom;
    std::vector<GridPoint> below, above, ignored;
    // z ≥ 0, then z ≤ 1. SplitPolygon splits by x or y; swap z in and out.
    auto split_z = [&](const std::vector<GridPoint>& in, double at, std::vector<GridPoint>& lo,
                       std::vector<GridPoint>& hi) {
        std::vector<GridPoint> swapped = in;
        for (GridPoint& p : swapped) std::swap(p.x, p.z);
        SplitPolygon(swapped, 0, at, lo, hi);
        for (GridPoint& p : lo) std::swap(p.x, p.z);
        for (GridPoint& p : hi) std::swap(p.x, p.z);
    };
    split_z(tri, 0.0, ignored, above);
    if (above.empty()) {
        polygon.clear();
        return;
    }
    split_z(above, 1.0, polygon, ignored);
    // A face lying in the slab's top plane belongs to the slab above (the
    // cross-sections count a vertex at z_c as above z_c), where it adds 0.
    bool on_top = true;
    for (const GridPoint& p : polygon) on_top = on_top && p.z >= 1.0;
    if (on_top) polygon.clear();
}

}  // namespace microscatter::dlp::detail
