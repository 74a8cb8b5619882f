# Google Benchmark programs; scripts/bench.sh runs them, writes JSON to
# docs/benchmarks/ and draws the charts with the *.gp scripts beside them.
microscatter_add_benchmark(NAME spectral SOURCES spectral_benchmark.cpp DEPS microscatter::spectral)
microscatter_add_benchmark(NAME microgeom_subdivide SOURCES microgeom_subdivide_benchmark.cpp DEPS microscatter::microgeom)
microscatter_add_benchmark(NAME microgeom_heightmap SOURCES microgeom_heightmap_benchmark.cpp DEPS microscatter::microgeom)
microscatter_add_benchmark(NAME microgeom_noise SOURCES microgeom_noise_benchmark.cpp DEPS microscatter::microgeom TBB::tbb)
microscatter_add_benchmark(NAME microgeom_io SOURCES microgeom_io_benchmark.cpp DEPS microscatter::microgeom)
microscatter_add_benchmark(NAME bsdf SOURCES bsdf_benchmark.cpp DEPS microscatter::bsdf microscatter::microgeom embree TBB::tbb)
microscatter_add_benchmark(NAME brdf SOURCES brdf_benchmark.cpp
    DEPS microscatter::brdf microscatter::bsdf microscatter::microgeom)
microscatter_add_benchmark(NAME mie SOURCES mie_benchmark.cpp DEPS microscatter::mie)
microscatter_add_benchmark(NAME wave SOURCES wave_benchmark.cpp DEPS microscatter::bsdf microscatter::microgeom)
microscatter_add_benchmark(NAME wave_full SOURCES wave_full_benchmark.cpp DEPS microscatter::bsdf microscatter::microgeom)
microscatter_add_benchmark(NAME dlp SOURCES dlp_benchmark.cpp DEPS microscatter::dlp microscatter::microgeom CGAL::CGAL)
target_include_directories(bench_dlp PRIVATE ${PROJECT_SOURCE_DIR}/libs/microgeom)
target_compile_definitions(bench_dlp PRIVATE MICROSCATTER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Not a Google Benchmark: opens a large table as a renderer does (scripts/bench_large.sh).
add_executable(bench_open_table open_table.cpp)
target_link_libraries(bench_open_table PRIVATE microscatter::bsdf fmt::fmt)
set_target_properties(bench_open_table PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
microscatter_target_defaults(bench_open_table)
