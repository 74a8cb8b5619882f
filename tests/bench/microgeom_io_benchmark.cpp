// Mesh IO at the size the BSDF generator meets: a 2048 x 2048 heightmap mesh
// (4.2 M vertices, 8.4 M triangles, ~150 MB in memory). Each run writes or
// reads the whole mesh once; files go to $TMPDIR (default /tmp).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "microscatter/microgeom/io.h"

namespace {

using namespace microscatter::microgeom;

Mesh Grid(int n) {
    Mesh m;
    m.positions.reserve(static_cast<std::size_t>(n) * n);
    const float pitch_um = 0.3f;
    for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
            const float x = pitch_um * static_cast<float>(i), y = pitch_um * static_cast<float>(j);
            m.positions.push_back({x, y, 0.5f * std::sin(0.37f * x) * std::cos(0.23f * y)});
        }
    }
    m.triangles.reserve(2 * static_cast<std::size_t>(n - 1) * (n - 1));
    for (int j = 0; j + 1 < n; ++j) {
        for (int i = 0; i + 1 < n; ++i) {
            const auto v = static_cast<std::uint32_t>(j * n + i);
            const auto w = static_cast<std::uint32_t>(n);
            m.triangles.push_back({v, v + 1, v + w + 1});
            m.triangles.push_back({v, v + w + 1, v + w});
        }
    }
    m.source = "grid";
    const double extent_um = double{pitch_um} * (n - 1);
    m.tiling.tile = {0, 0, extent_um, extent_um};
    return m;
}

const Mesh& BigGrid() {
    static const Mesh mesh = Grid(2048);
    return mesh;
}

std::string TempPath(const std::string& name) {
    const char* dir = std::getenv("TMPDIR");
    return (std::filesystem::path(dir ? dir : "/tmp") / ("microgeom_io_bench_" + name)).string();
}

struct Case {
    const char* name;
    const char* extension;
    bool binary;
};
const Case kCases[] = {{"ply_binary", ".ply", true},
                       {"ply_ascii", ".ply", false},
                       {"stl_binary", ".stl", true},
                       {"obj", ".obj", false},
                       {"off", ".off", false}};

void SetCounters(benchmark::State& state, const Mesh& mesh, const std::string& path) {
    state.counters["triangles"] = static_cast<double>(mesh.triangles.size());
    state.counters["Mtri_per_s"] = benchmark::Counter(
        static_cast<double>(mesh.triangles.size()) * 1e-6 * static_cast<double>(state.iterations()),
        benchmark::Counter::kIsRate);
    const double file_mb = static_cast<double>(std::filesystem::file_size(path)) * 1e-6;
    state.counters["file_MB"] = file_mb;
    state.counters["file_MB_per_s"] = benchmark::Counter(
        file_mb * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Write(benchmark::State& state, Case c) {
    const Mesh& mesh = BigGrid();
    const std::string path = TempPath(std::string(c.name) + c.extension);
    WriteOptions options;
    options.binary = c.binary;
    for (auto _ : state) WriteMesh(path, mesh, options);
    SetCounters(state, mesh, path);
    std::filesystem::remove(path);
}

void BM_Read(benchmark::State& state, Case c, bool validate) {
    const Mesh& mesh = BigGrid();
    const std::string path = TempPath(std::string(c.name) + c.extension);
    WriteOptions w;
    w.binary = c.binary;
    WriteMesh(path, mesh, w);
    ReadOptions options;
    options.validate = validate;
    for (auto _ : state) {
        Mesh back = ReadMesh(path, options);
        benchmark::DoNotOptimize(back.triangles.data());
    }
    SetCounters(state, mesh, path);
    std::filesystem::remove(path);
}

void BM_Validate(benchmark::State& state) {
    const Mesh& mesh = BigGrid();
    for (auto _ : state) {
        ValidationReport r = Validate(mesh);
        benchmark::DoNotOptimize(r.boundary_edge_count);
    }
    state.counters["Mtri_per_s"] = benchmark::Counter(
        static_cast<double>(mesh.triangles.size()) * 1e-6 * static_cast<double>(state.iterations()),
        benchmark::Counter::kIsRate);
}

// Repair of a clean 512 x 512 grid (0.5 M triangles): the cost of --repair
// when there is nothing to fix (CGAL soup processing dominates).
void BM_Repair(benchmark::State& state) {
    const Mesh grid = Grid(512);
    for (auto _ : state) {
        state.PauseTiming();
        Mesh m = grid;
        state.ResumeTiming();
        RepairReport r = Repair(m);
        benchmark::DoNotOptimize(r.flipped_faces);
    }
    state.counters["Mtri_per_s"] = benchmark::Counter(
        static_cast<double>(grid.triangles.size()) * 1e-6 * static_cast<double>(state.iterations()),
        benchmark::Counter::kIsRate);
}

const bool kRegistered = [] {
    for (const Case& c : kCases) {
        benchmark::RegisterBenchmark((std::string("BM_WriteMesh/") + c.name).c_str(), BM_Write, c)
            ->Unit(benchmark::kMillisecond)
            ->Iterations(1);
        benchmark::RegisterBenchmark((std::string("BM_ReadMesh/") + c.name).c_str(), BM_Read, c,
                                     true)
            ->Unit(benchmark::kMillisecond)
            ->Iterations(1);
    }
    benchmark::RegisterBenchmark("BM_ReadMesh/ply_binary_no_validation", BM_Read, kCases[0], false)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1);
    benchmark::RegisterBenchmark("BM_Validate/2048x2048", BM_Validate)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1);
    benchmark::RegisterBenchmark("BM_Repair/512x512", BM_Repair)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1);
    return true;
}();

}  // namespace

BENCHMARK_MAIN();
