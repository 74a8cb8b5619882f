// Tests of the slicer (slice.h): volumes, per-pixel coverage of analytic
// shapes, exact mode against K → ∞ subslices, the ray engine against the
// raster engine, placement and bad input.
#include "microscatter/dlp/slice.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "coverage.h"
#include "microscatter/core/error.h"
#include "test_solids.h"

namespace microscatter::dlp {
namespace {

using testing::Box;
using testing::Cylinder;
using testing::Rotate;
using testing::Sphere;
using testing::Translate;

constexpr double kPi = 3.14159265358979323846;

// A small printer: 10 µm pixels, 10 µm layers, 256×256 pixels.
PrinterProfile SmallPrinter(double layer_um = 10.0) {
    PrinterProfile p;
    p.name = "test";
    p.resolution_x = 256;
    p.resolution_y = 256;
    p.pixel_pitch_um = 10.0;
    p.layer_um = layer_um;
    return p;
}

// Σ gray × voxel volume over all layers, µm³.
double SlicedVolume(const Slicer& slicer) {
    const PrinterProfile& p = slicer.printer();
    double sum = 0.0;
    for (int k = 0; k < slicer.layer_count(); ++k) {
        const LayerRegion layer = slicer.Layer(k);
        for (float g : layer.gray) sum += g;
    }
    return sum * p.pixel_pitch_um * p.pixel_pitch_um * p.layer_um;
}

// Full-image gray values of one layer.
std::vector<double> FullLayer(const Slicer& slicer, int k) {
    const PrinterProfile& p = slicer.printer();
    std::vector<double> image(static_cast<std::size_t>(p.resolution_x) * p.resolution_y, 0.0);
    const LayerRegion layer = slicer.Layer(k);
    for (int j = 0; j < layer.height; ++j) {
        for (int i = 0; i < layer.width; ++i) {
            image[static_cast<std::size_t>(layer.y0 + j) * p.resolution_x + layer.x0 + i] =
                layer.at(i, j);
        }
    }
    return image;
}

// Area of a convex polygon (counter-clockwise) clipped to [x0, x0+1] × [y0, y0+1]:
// an independent reference for the per-pixel coverage (Sutherland–Hodgman on
// the four half-planes, then the shoelace formula).
double ClippedArea(std::vector<std::array<double, 2>> poly, double x0, double y0) {
    auto clip = [&](int axis, double at, bool keep_above) {
        std::vector<std::array<double, 2>> out;
        for (std::size_t k = 0; k < poly.size(); ++k) {
            const auto& a = poly[k];
            const auto& b = poly[(k + 1) % poly.size()];
            const double da = keep_above ? a[axis] - at : at - a[axis];
            const double db = keep_above ? b[axis] - at : at - b[axis];
            if (da >= 0) out.push_back(a);
            if ((da >= 0) != (db >= 0)) {
                const double s = da / (da - db);
                out.push_back({a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])});
            }
        }
        poly.swap(out);
    };
    clip(0, x0, true);
    if (!poly.empty()) clip(0, x0 + 1, false);
    if (!poly.empty()) clip(1, y0, true);
    if (!poly.empty()) clip(1, y0 + 1, false);
    double area = 0.0;
    for (std::size_t k = 0; k < poly.size(); ++k) {
        const auto& a = poly[k];
        const auto& b = poly[(k + 1) % poly.size()];
        area += a[0] * b[1] - a[1] * b[0];
    }
    return area / 2;
}

TEST(Coverage, UnitSquareLoopCoversItsPixelsExactly) {
    detail::Region region;
    region.Reset(4, 4);
    // The square [0.5, 2.5]² counter-clockwise.
    const double s[5][2] = {{0.5, 0.5}, {2.5, 0.5}, {2.5, 2.5}, {0.5, 2.5}, {0.5, 0.5}};
    for (int k = 0; k < 4; ++k) region.AddSegment(s[k][0], s[k][1], s[k + 1][0], s[k + 1][1], 1.0);
    std::vector<float> got(16);
    region.Resolve(got.data(), false, false);
    const double want[4][4] = {
        {0.25, 0.5, 0.25, 0}, {0.5, 1, 0.5, 0}, {0.25, 0.5, 0.25, 0}, {0, 0, 0, 0}};
    for (int j = 0; j < 4; ++j) {
        for (int i = 0; i < 4; ++i) EXPECT_NEAR(got[j * 4 + i], want[j][i], 1e-7) << i << "," << j;
    }
}

TEST(Coverage, LinearIntegralOfAPlaneOverPixels) {
    detail::Region region;
    region.Reset(3, 2);
    // The rectangle [0, 3] × [0, 2] with z = x: ∫ over pixel (i, j) is i + ½.
    std::vector<detail::GridPoint> poly = {{0, 0, 0}, {3, 0, 3}, {3, 2, 3}, {0, 2, 0}};
    region.AddLinearIntegral(poly);
    std::vector<float> got(6);
    region.Resolve(got.data(), false, false);
    for (int p = 0; p < 6; ++p) EXPECT_NEAR(got[p], p % 3 + 0.5, 1e-6);
    // Resolve leaves the region empty.
    region.Reset(3, 2);
    region.Resolve(got.data(), true, true);
    for (float v : got) EXPECT_EQ(v, 0.0f);
}

TEST(Slice, SphereVolumeInEveryMode) {
    // r = 1000 µm on 10 µm pixels and layers: a sphere 200 voxels across.
    microgeom::Mesh sphere = Sphere(1000.0, 5);
    const double volume = MeshVolume(sphere);
    ASSERT_GT(volume, 0.0);
    EXPECT_NEAR(volume / (4.0 / 3.0 * kPi * 1e9), 1.0, 2e-3);  // the tessellation's own deficit
    const PrinterProfile printer = SmallPrinter(10.0 * kPi / 3.0);  // layers not aligned to r
    const microgeom::Mesh placed = PlaceOnPlatform(sphere, printer, Placement{1.0});
    // Exact: float gray values (relative rounding 2^-24) summed in double.
    {
        const Slicer slicer(placed, printer, {Antialiasing::kExact});
        EXPECT_NEAR(SlicedVolume(slicer) / volume - 1.0, 0.0, 1e-7);
    }
    // K subslices: midpoint rule in z on A(z) = π(r² − z²) (a polyhedral
    // sphere is close to it): the interior error Σ τ_k³ A''/24 = 4πrτ_k²/24
    // plus at most the cap above the last midpoint, πτ_k²r: relative
    // (1/8 + 3/4)·(τ_k/r)², with τ_k = τ/K.
    for (int k : {1, 8}) {
        SliceOptions options;
        options.aa = k == 1 ? Antialiasing::k2D : Antialiasing::kSubslices;
        options.subslices = k;
        const Slicer slicer(placed, printer, options);
        const double tau_k = printer.layer_um / k;
        const double bound = (1.0 / 8 + 3.0 / 4) * (tau_k / 1000.0) * (tau_k / 1000.0);
        EXPECT_LT(std::abs(SlicedVolume(slicer) / volume - 1.0), bound) << "K = " << k;
    }
    // The 0.01 % with K = 8 on C4's 18 µm layers (bound 4.4e-6 for r = 1 mm).
    {
        SliceOptions options;
        options.aa = Antialiasing::kSubslices;
        const Slicer slicer(placed, SmallPrinter(18.0), options);
        EXPECT_LT(std::abs(SlicedVolume(slicer) / volume - 1.0), 1e-4);
    }
}

TEST(Slice, RotatedCubeVolumeExact) {
    microgeom::Mesh cube = Box(700, 500, 600);
    Rotate(cube, 0.6, 0.0, 0.8, 0.7);
    Rotate(cube, 0.0, 1.0, 0.0, 0.3);
    const double volume = MeshVolume(cube);
    EXPECT_NEAR(volume / (700.0 * 500 * 600), 1.0, 1e-6);  // float vertices
    const PrinterProfile printer = SmallPrinter(7.3);
    const microgeom::Mesh placed = PlaceOnPlatform(cube, printer, Placement{1.0});
    const Slicer slicer(placed, printer);
    EXPECT_NEAR(SlicedVolume(slicer) / volume - 1.0, 0.0, 1e-7);
}

// A cube rotated about z: every cross-section is the same rotated square, so
// each pixel's coverage is its area within the pixel (times the filled
// fraction of the top layer).
TEST(Slice, RotatedSquarePerPixelCoverage) {
    const double side = 613.0, height = 94.0;  // 9.4 layers of 10 µm
    microgeom::Mesh cube = Box(side, side, height);
    Translate(cube, -side / 2, -side / 2, 0);
    const double angle = 0.4;
    Rotate(cube, 0, 0, 1, angle);
    const PrinterProfile printer = SmallPrinter();
    Placement place{1.0, false, 1000.0, 900.0};
    const microgeom::Mesh placed = PlaceOnPlatform(cube, printer, place);
    const microgeom::Box3 box = microgeom::Bounds(placed);
    // The square's corners in pixels, counter-clockwise, from the mesh itself
    // (float positions): vertices 0, 1, 3, 2 of the box at z = 0.
    std::vector<std::array<double, 2>> square;
    for (int v : {0, 1, 3, 2}) {
        square.push_back({placed.positions[v].x / 10.0, placed.positions[v].y / 10.0});
    }
    for (Antialiasing aa : {Antialiasing::k2D, Antialiasing::kSubslices, Antialiasing::kExact}) {
        SliceOptions options;
        options.aa = aa;
        const Slicer slicer(placed, printer, options);
        ASSERT_EQ(slicer.layer_count(), 10);
        for (int k : {0, 9}) {
            // Layer 9 is 0.4 full: the exact mode sees 0.4, the 2D mode's
            // mid-layer plane (z = 9.5 layers) misses it, and 3 of the 8
            // subslice planes (9.0625, 9.1875, 9.3125) cut it.
            double fraction = 1.0;
            if (k == 9) {
                fraction = aa == Antialiasing::k2D          ? 0.0
                           : aa == Antialiasing::kSubslices ? 0.375
                                                            : 0.4;
            }
            const std::vector<double> image = FullLayer(slicer, k);
            double worst = 0.0;
            for (int row = 0; row < 256; ++row) {
                for (int col = 0; col < 256; ++col) {
                    const int j = 255 - row;  // image rows run down, y up
                    const double want = fraction * ClippedArea(square, col, j);
                    worst = std::max(worst, std::abs(image[row * 256 + col] - want));
                }
            }
            EXPECT_LT(worst, 1e-6) << AntialiasingName(aa) << " layer " << k;
        }
    }
    EXPECT_GT(box.max.x, 1000.0);
}

TEST(Slice, CylinderPerPixelCoverage) {
    microgeom::Mesh cylinder = Cylinder(333.3, 50.0, 48);
    const PrinterProfile printer = SmallPrinter();
    const microgeom::Mesh placed = PlaceOnPlatform(cylinder, printer, Placement{1.0});
    std::vector<std::array<double, 2>> polygon;
    for (int k = 0; k < 48; ++k) {
        polygon.push_back({placed.positions[k].x / 10.0, placed.positions[k].y / 10.0});
    }
    const Slicer slicer(placed, printer);
    ASSERT_EQ(slicer.layer_count(), 5);
    const std::vector<double> image = FullLayer(slicer, 2);
    double worst = 0.0, sum = 0.0;
    for (int row = 0; row < 256; ++row) {
        for (int col = 0; col < 256; ++col) {
            const double want = ClippedArea(polygon, col, 255 - row);
            worst = std::max(worst, std::abs(image[row * 256 + col] - want));
            sum += image[row * 256 + col];
        }
    }
    EXPECT_LT(worst, 1e-6);
    // The 48-gon's area, ½·n·R²·sin(2π/n), in pixels.
    EXPECT_NEAR(sum, 0.5 * 48 * 33.33 * 33.33 * std::sin(2 * kPi / 48), 1e-3);
}

// Subslices are the midpoint rule in z of the exact voxel volume: per pixel
// they converge to it like 1/K² (the cross-section area within a pixel is
// piecewise smooth in z).
TEST(Slice, SubslicesConvergeToExact) {
    microgeom::Mesh sphere = Sphere(300.0, 4);
    Rotate(sphere, 0.0, 0.6, 0.8, 0.5);
    const PrinterProfile printer = SmallPrinter(18.0);
    const microgeom::Mesh placed = PlaceOnPlatform(sphere, printer, Placement{1.0});
    const Slicer exact(placed, printer);
    auto worst_difference = [&](int k) {
        SliceOptions options;
        options.aa = Antialiasing::kSubslices;
        options.subslices = k;
        const Slicer sub(placed, printer, options);
        double worst = 0.0;
        for (int layer = 0; layer < exact.layer_count(); layer += 3) {
            const LayerRegion a = exact.Layer(layer), b = sub.Layer(layer);
            EXPECT_EQ(a.x0, b.x0);
            EXPECT_EQ(a.width, b.width);
            for (std::size_t p = 0; p < a.gray.size(); ++p) {
                worst = std::max(worst, double{std::abs(a.gray[p] - b.gray[p])});
            }
        }
        return worst;
    };
    const double e16 = worst_difference(16), e256 = worst_difference(256);
    // Piecewise smooth: kinks where vertices and pixel corners pass make the
    // worst pixel converge at least like 1/K (16× from 16 to 256), typically 1/K².
    EXPECT_GT(e16, 1e-3);
    EXPECT_LT(e256, e16 / 16);
    EXPECT_LT(e256, 1.0 / 255 / 4);
}

TEST(Slice, LayersCoverTheMeshOnly) {
    microgeom::Mesh cube = Box(100, 100, 100);
    const PrinterProfile printer = SmallPrinter();
    const Slicer slicer(PlaceOnPlatform(cube, printer, Placement{1.0}), printer);
    EXPECT_EQ(slicer.layer_count(), 10);  // the top on a boundary adds none
    EXPECT_THROW(slicer.Layer(10), InvalidArgument);
    const LayerRegion top = slicer.Layer(9);
    for (float g : top.gray) EXPECT_TRUE(g == 0.0f || std::abs(g - 1.0f) < 1e-6f);
}

TEST(Slice, Mirroring) {
    microgeom::Mesh cube = Box(100, 50, 10);
    PrinterProfile printer = SmallPrinter();
    const microgeom::Mesh placed = PlaceOnPlatform(cube, printer, Placement{1.0, false, 0, 0});
    const LayerRegion plain = Slicer(placed, printer).Layer(0);
    EXPECT_EQ(plain.x0, 0);
    EXPECT_EQ(plain.y0 + plain.height, 256);  // y = 0 is the bottom row
    printer.mirror_x = true;
    printer.mirror_y = true;
    const LayerRegion mirrored = Slicer(placed, printer).Layer(0);
    EXPECT_EQ(mirrored.x0 + mirrored.width, 256);
    EXPECT_EQ(mirrored.y0, 0);
}

TEST(Slice, BadInput) {
    const PrinterProfile printer = SmallPrinter();
    microgeom::Mesh big = Box(3000, 100, 100);
    try {
        PlaceOnPlatform(big, printer, Placement{1.0});
        FAIL() << "a mesh wider than the build area was placed";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("does not fit the build area"), std::string::npos);
    }
    PrinterProfile flat = printer;
    flat.layer_um = 0.0;
    EXPECT_THROW(PlaceOnPlatform(Box(10, 10, 10), flat, Placement{1.0}), InvalidArgument);
    flat.layer_um = -5.0;
    EXPECT_THROW(Slicer(Box(10, 10, 10), flat), InvalidArgument);
    SliceOptions options;
    options.subslices = 0;
    EXPECT_THROW(Slicer(Box(10, 10, 10), printer, options), InvalidArgument);
    SliceOptions ray_2d;
    ray_2d.engine = Engine::kRay;
    ray_2d.aa = Antialiasing::k2D;
    EXPECT_THROW(CheckSliceOptions(ray_2d), InvalidArgument);
    // An open mesh: one face removed. The message says where the hole is.
    microgeom::Mesh open = Box(10, 10, 10);
    open.triangles.pop_back();
    try {
        CheckClosedMesh(open);
        FAIL() << "an open mesh passed";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("boundary edge"), std::string::npos) << e.what();
    }
    EXPECT_NO_THROW(CheckClosedMesh(Box(10, 10, 10)));
    // Two closed boxes that cross: each is valid, together they intersect.
    microgeom::Mesh two = Box(10, 10, 10);
    microgeom::Mesh other = Box(10, 10, 10);
    Translate(other, 5, 5, 5);
    for (auto t : other.triangles) {
        for (auto& v : t) v += static_cast<std::uint32_t>(two.positions.size());
        two.triangles.push_back(t);
    }
    two.positions.insert(two.positions.end(), other.positions.begin(), other.positions.end());
    EXPECT_NO_THROW(CheckClosedMesh(two));
    try {
        CheckSelfIntersections(two);
        FAIL() << "crossing boxes passed";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("intersects itself"), std::string::npos) << e.what();
    }
    EXPECT_NO_THROW(CheckSelfIntersections(Sphere(100, 3)));
}

// The ray engine against the raster engine's exact mode. A box on pixel
// boundaries with faces between layer boundaries: both are exact there (the
// rays see the same z stretches in every sample), so they agree to float
// rounding of the crossings, far within 1/255.
TEST(RayEngine, AgreesWithRasterOnPixelAlignedBox) {
    microgeom::Mesh box = Box(300, 200, 123.4);
    Translate(box, 500, 600, 0);
    const PrinterProfile printer = SmallPrinter(9.1);
    SliceOptions ray;
    ray.engine = Engine::kRay;
    ray.ray_samples = 2;
    const Slicer a(box, printer), b(box, printer, ray);
    ASSERT_EQ(a.layer_count(), b.layer_count());
    for (int k = 0; k < a.layer_count(); ++k) {
        const std::vector<double> x = FullLayer(a, k), y = FullLayer(b, k);
        double worst = 0.0;
        for (std::size_t p = 0; p < x.size(); ++p) worst = std::max(worst, std::abs(x[p] - y[p]));
        EXPECT_LT(worst, 1e-4) << "layer " << k;
    }
}

// On a sphere the ray engine samples x and y: n × n stratified jittered
// samples err by at most the strata the surface's outline crosses, ≤ 2n of
// n², per layer-pixel (a bound, |error| ≤ 2/n); away from the outline in x and
// y (pixels the raster engine finds full or empty in both neighbouring
// layers' cross-sections) only z matters and they agree within 1/255.
TEST(RayEngine, AgreesWithRasterOnSphere) {
    microgeom::Mesh sphere = Sphere(200.0, 4);
    const PrinterProfile printer = SmallPrinter(18.0);
    const microgeom::Mesh placed = PlaceOnPlatform(sphere, printer, Placement{1.0});
    SliceOptions ray;
    ray.engine = Engine::kRay;
    ray.ray_samples = 8;
    const Slicer raster(placed, printer), traced(placed, printer, ray);
    const int n = ray.ray_samples;
    double sum_raster = 0.0, sum_ray = 0.0;
    for (int k = 0; k < raster.layer_count(); ++k) {
        const std::vector<double> x = FullLayer(raster, k), y = FullLayer(traced, k);
        for (std::size_t p = 0; p < x.size(); ++p) {
            EXPECT_LE(std::abs(x[p] - y[p]), 2.0 / n) << "layer " << k << " pixel " << p;
            sum_raster += x[p];
            sum_ray += y[p];
        }
    }
    // In total the stratified estimate is far better than per pixel.
    EXPECT_NEAR(sum_ray / sum_raster, 1.0, 2e-3);
}

TEST(RayEngine, AgreesWithRasterOnSphereWithinAGrayLevelInside) {
    microgeom::Mesh sphere = Sphere(200.0, 4);
    const PrinterProfile printer = SmallPrinter(18.0);
    const microgeom::Mesh placed = PlaceOnPlatform(sphere, printer, Placement{1.0});
    SliceOptions ray;
    ray.engine = Engine::kRay;
    ray.ray_samples = 2;
    const Slicer raster(placed, printer), traced(placed, printer, ray);
    int compared = 0;
    for (int k = 1; k + 1 < raster.layer_count(); ++k) {
        const std::vector<double> x = FullLayer(raster, k), y = FullLayer(traced, k);
        // The pixels whose column is entirely in or out of the solid's outline
        // at both the layer's bottom and top (full or empty in the exact
        // slices of the layers around, and not on the outline of this one).
        const std::vector<double> below = FullLayer(raster, k - 1),
                                  above = FullLayer(raster, k + 1);
        for (std::size_t p = 0; p < x.size(); ++p) {
            const bool interior = below[p] > 1 - 1e-9 && above[p] > 1 - 1e-9;
            const bool exterior = below[p] < 1e-9 && above[p] < 1e-9 && x[p] < 1e-9;
            if (!interior && !exterior) continue;
            ++compared;
            EXPECT_LE(std::abs(x[p] - y[p]), 1.0 / 255) << "layer " << k << " pixel " << p;
        }
    }
    EXPECT_GT(compared, 1000);
}

}  // namespace
}  // namespace microscatter::dlp
