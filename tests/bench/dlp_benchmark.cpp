// The dlp slicer on the Stanford bunny (Debian's libcgal-demo, fetched by
// scripts/fetch_test_meshes.sh) at C4's printer: 2560×1600 pixels of 7.54 µm,
// 18 µm layers, the bunny 11 mm wide. Each run slices every layer, quantises
// it through C4's cure curve and writes the SL1 archive (PNG encoding
// included), as `dlp-slice slice` does. Counters: layers/s and the volume
// error against CGAL's volume of the mesh (Polygon_mesh_processing::volume).
//
//   BM_Slice/engine/aa/K     engine 0 raster, 1 ray; aa 0 2d, 1 3d (K subslices), 2 exact;
//                            for the ray engine K is the samples per pixel along each axis
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "cgal_bridge.h"
#include "microscatter/dlp/output.h"
#include "microscatter/dlp/slice.h"
#include "microscatter/microgeom/io.h"

namespace dlp = microscatter::dlp;
namespace mg = microscatter::microgeom;

namespace {

struct Bunny {
    mg::Mesh placed;
    double cgal_volume_um3 = 0;
    bool found = false;
};

const Bunny& GetBunny() {
    static const Bunny bunny = [] {
        Bunny b;
        const char* env = std::getenv("MICROSCATTER_TEST_MESHES");
        const std::string path =
            std::string(env != nullptr ? env
                                       : MICROSCATTER_SOURCE_DIR "/build/test-meshes/data/meshes") +
            "/bunny00.off";
        if (!std::filesystem::exists(path)) return b;
        b.placed = dlp::PlaceOnPlatform(mg::ReadMesh(path), dlp::NamedPrinter("dlp9000-1x"),
                                        dlp::Placement{11000.0});
        b.cgal_volume_um3 =
            CGAL::Polygon_mesh_processing::volume(mg::cgal_bridge::ToSurfaceMesh(b.placed));
        b.found = true;
        return b;
    }();
    return bunny;
}

void BM_Slice(benchmark::State& state) {
    const Bunny& bunny = GetBunny();
    if (!bunny.found) {
        state.SkipWithError("no bunny00.off: run scripts/fetch_test_meshes.sh");
        return;
    }
    dlp::SliceOptions options;
    options.engine = state.range(0) == 0 ? dlp::Engine::kRaster : dlp::Engine::kRay;
    options.aa = static_cast<dlp::Antialiasing>(state.range(1));
    if (options.engine == dlp::Engine::kRay) {
        options.ray_samples = static_cast<int>(state.range(2));
    } else {
        options.subslices = static_cast<int>(state.range(2));
    }
    const std::string out = (std::filesystem::temp_directory_path() /
                             ("bench_dlp_" + std::to_string(getpid()) + ".sl1"))
                                .string();
    const dlp::PrinterProfile printer = dlp::NamedPrinter("dlp9000-1x");
    dlp::SliceSummary summary;
    for (auto _ : state) {
        const dlp::Slicer slicer(bunny.placed, printer, options);
        summary = dlp::WriteSlices(slicer, out, {}, bunny.cgal_volume_um3);
    }
    std::filesystem::remove(out);
    state.counters["layers"] = summary.layers;
    state.counters["layers_per_s"] = benchmark::Counter(
        summary.layers * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
    state.counters["volume_rel_error"] = summary.sliced_volume_um3 / bunny.cgal_volume_um3 - 1;
}

}  // namespace

BENCHMARK(BM_Slice)
    ->Args({0, 0, 1})
    ->Args({0, 1, 1})
    ->Args({0, 1, 2})
    ->Args({0, 1, 4})
    ->Args({0, 1, 8})
    ->Args({0, 1, 16})
    ->Args({0, 1, 32})
    ->Args({0, 2, 1})
    ->Args({1, 2, 1})
    ->Args({1, 2, 2})
    ->Args({1, 2, 4})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(1);

BENCHMARK_MAIN();
