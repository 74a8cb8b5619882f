// Directions and bins of a tabulated BSDF, in the frame of
// ../../../docs/architecture.md: z is the macro-surface normal, directions
// point away from the surface, angles in degrees at the interface and radians
// inside.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace microscatter::bsdf {

struct Direction {
    double x = 0.0, y = 0.0, z = 1.0;
};

// Geometric optics single (first interaction only) and multiple scattering;
// wave optics single and wave single + geometric multiple (the thesis' model);
// auto: the cheapest of them adequate for the surface (analyze.h), resolved
// before any slice is computed (a table never holds kAuto).
enum class Mode { kGS, kGM, kWS, kWM, kAuto };
std::string_view ModeName(Mode mode);  // "GS", "GM", "WS", "WM", "auto"
// InvalidArgument listing the modes for an unknown name (case-insensitive).
Mode ParseMode(std::string_view name);

// Lateral boundary of the patch: paths wrap around a tileable patch, or are
// lost when they leave an open one through a side.
enum class Boundary { kPeriodic, kOpen };
std::string_view BoundaryName(Boundary boundary);  // "periodic", "open"
Boundary ParseBoundary(std::string_view name);

// An incident direction wi (toward the light). from_below: the light comes from
// the lower half-space (z < 0), inside the material of a dielectric sheet.
struct IncidentDirection {
    double theta_deg = 0.0;  // [0, 90) from the normal of the side the light is on
    double phi_deg = 0.0;    // azimuth from +x toward +y
    bool from_below = false;
    Direction ToDirection() const;
    // InvalidArgument unless theta is in [0, 90) and both are finite.
    void Validate() const;
};

// The outgoing bins of C5 Eq 11: each hemisphere is the orthographic
// projection of the unit hemisphere on a width × height image over the
// direction cosines [-1, 1]²; pixel (column i, row j) covers
// x in [-1 + 2i/W, -1 + 2(i+1)/W], y in [1 - 2(j+1)/H, 1 - 2j/H] (row 0 at
// y = +1, so a picture shows +y up), and its projected solid angle is 4/(WH).
// Bins outside the unit disk are never hit. The upper hemisphere (z > 0) comes
// first, then the lower; bin index = hemisphere·W·H + j·W + i.
struct OutgoingGrid {
    int width = 128;
    int height = 128;

    std::size_t bins_per_hemisphere() const {
        return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    }
    std::size_t bin_count() const { return 2 * bins_per_hemisphere(); }
    double projected_solid_angle() const { return 4.0 / (double(width) * double(height)); }
    // Bin of a unit direction (z = 0 counts as upper).
    std::size_t Bin(const Direction& d) const;
    // Centre of bin (direction cosines of the pixel centre); for a pixel
    // outside the unit disk, the direction is pulled onto the horizon.
    Direction Centre(std::size_t bin) const;
    // Whether the bin's centre lies inside the unit disk.
    bool CentreInside(std::size_t bin) const;
    // InvalidArgument unless 1 <= width, height <= 8192.
    void Validate() const;
};

// Incident directions: an explicit list, or a θ × φ grid of bin centres.
// θ bins of the grid are uniform in θ over [0, 90) (centres at (k + ½)·90/nθ),
// φ bins uniform over [0, 360).
std::vector<IncidentDirection> IncidentGrid(int n_theta, int n_phi, bool from_below = false);

// The patch centres of a Klems angle basis (Radiance's bsdf_m.c, as WINDOW
// and Radiance exchange BSDFs): "klems-full" (145 patches: θ bands with
// boundaries 0, 5, 15, ..., 75, 90° and 1, 8, 16, 20, 24, 24, 24, 16, 12 φ
// divisions), "klems-half" (73) or "klems-quarter" (41). A band's centre is
// its mid-θ (0 for the polar patch); φ bin j is centred at 360·j/nφ.
// InvalidArgument listing the names for any other.
std::vector<IncidentDirection> KlemsBasis(std::string_view name, bool from_below = false);

// "0,30,60" → {0, 30, 60}; InvalidArgument naming the field for anything else.
std::vector<double> ParseAngleList(std::string_view text, std::string_view field);

}  // namespace microscatter::bsdf
