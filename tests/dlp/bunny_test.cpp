// The Stanford bunny from Debian's libcgal-demo (shared/DEPS.md), sliced at
// C4's resolution: Σ gray × voxel volume against the mesh's volume. Skipped
// with a message when the mesh is absent (scripts/fetch_test_meshes.sh).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "microscatter/dlp/slice.h"
#include "microscatter/microgeom/io.h"

namespace microscatter::dlp {
namespace {

double SlicedVolume(const Slicer& slicer) {
    const PrinterProfile& p = slicer.printer();
    double sum = 0.0;
    for (int k = 0; k < slicer.layer_count(); ++k) {
        for (float g : slicer.Layer(k).gray) sum += g;
    }
    return sum * p.pixel_pitch_um * p.pixel_pitch_um * p.layer_um;
}

// MICROSCATTER_TEST_MESHES: a folder holding CGAL's data/meshes (as for the
// microgeom tests), else where scripts/fetch_test_meshes.sh puts them.
TEST(Slice, BunnyVolume) {
    const char* env = std::getenv("MICROSCATTER_TEST_MESHES");
    const std::string folder =
        env != nullptr ? env : MICROSCATTER_SOURCE_DIR "/build/test-meshes/data/meshes";
    const std::string path = folder + "/bunny00.off";
    if (!std::filesystem::exists(path)) {
        GTEST_SKIP() << "no bunny at " << path
                     << " (run scripts/fetch_test_meshes.sh or set MICROSCATTER_TEST_MESHES)";
    }
    const microgeom::Mesh bunny = microgeom::ReadMesh(path);
    CheckClosedMesh(bunny);
    const PrinterProfile printer = NamedPrinter("dlp9000-1x");
    // bunny00.off is about 1 unit across: 11 mm per unit makes it about 11 mm
    // wide on the 19.3 × 12.1 mm build area.
    const microgeom::Mesh placed = PlaceOnPlatform(bunny, printer, Placement{11000.0});
    const double volume = MeshVolume(placed);
    // Exact mode: float gray values (relative rounding 2^-24) summed in double.
    const Slicer exact(placed, printer);
    EXPECT_NEAR(SlicedVolume(exact) / volume - 1.0, 0.0, 1e-7);
    // 8 subslices: the 0.01 %.
    SliceOptions options;
    options.aa = Antialiasing::kSubslices;
    const Slicer sub(placed, printer, options);
    EXPECT_NEAR(SlicedVolume(sub) / volume - 1.0, 0.0, 1e-4);
}

}  // namespace
}  // namespace microscatter::dlp
