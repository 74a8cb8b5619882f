// Runs an incident direction at a time (SimulationRun), BSDF folders, resumed
// and sharded runs: each must give the one-process result bit for bit.
#include "microscatter/bsdf/folder.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "microscatter/bsdf/file.h"
#include "microscatter/bsdf/simulate.h"
#include "microscatter/bsdf/tabulated.h"
#include "microscatter/core/error.h"
#include "microscatter/microgeom/procedural.h"

namespace microscatter::bsdf {
namespace {

namespace fs = std::filesystem;

// A dispersive dielectric on HEMISPHERES (one trace group per wavelength),
// four incident directions, small enough for a unit test.
struct Case {
    microgeom::Mesh mesh = microgeom::Generate(
        microgeom::DefaultProceduralParams(microgeom::ProceduralKind::kHemispheres));
    Material material = Material::Parse("dielectric:bk7");
    SimulationOptions options;
    Case() {
        options.mode = Mode::kGM;
        options.grid = OutgoingGrid{16, 16};
        options.samples = 20000;
        options.wavelengths_nm = {450.0, 650.0};
        options.incident = {IncidentDirection{0.0, 0.0, false}, IncidentDirection{25.0, 0.0, false},
                            IncidentDirection{50.0, 30.0, false},
                            IncidentDirection{70.0, 0.0, true}};
    }
};

class FolderTest : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("bsdf_folder_test_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string Path(const std::string& name) const { return (dir_ / name).string(); }

    // Writes the directions `which` of the case's run into folder `path`.
    static void Fill(const std::string& path, Case& c, Shard shard, bool resume,
                     const std::vector<std::size_t>& which) {
        SimulationRun run(c.mesh, c.material, c.options);
        BsdfFolderWriter writer(path, run.header(), RunSettings(c.options), shard, resume);
        for (std::size_t i : which) writer.Write(i, run.Compute(i));
    }
    static void Complete(const std::string& path, Case& c, Shard shard) {
        SimulationRun run(c.mesh, c.material, c.options);
        BsdfFolderWriter writer(path, run.header(), RunSettings(c.options), shard, true);
        ASSERT_TRUE(writer.Missing().empty());
        writer.Complete(run.header().metadata.notes);
    }
    fs::path dir_;
};

TEST(SimulationRunTest, DirectionsInAnyOrderGiveSimulatesBits) {
    Case c;
    const std::string reference = ResultDigest(Simulate(c.mesh, c.material, c.options));
    SimulationRun run(c.mesh, c.material, c.options);
    BsdfTable table = run.header();
    const std::size_t n = table.incident.size(), w = table.wavelengths_nm.size();
    table.slices.resize(n * w);
    for (std::size_t k = n; k-- > 0;) {  // last first: nothing may carry over
        std::vector<Slice> slices = run.Compute(k);
        ASSERT_EQ(slices.size(), w);
        for (std::size_t l = 0; l < w; ++l) table.At(k, l) = slices[l];
    }
    run.Finish(table);
    EXPECT_EQ(ResultDigest(table), reference);
    // The digest sees one bin's last bit.
    table.At(2, 1).indirect[37] = std::nextafter(table.At(2, 1).indirect[37], 1.0f);
    EXPECT_NE(ResultDigest(table), reference);
    EXPECT_THROW(run.Compute(n), InvalidArgument);
}

TEST_F(FolderTest, FolderReadsAsTheFileAndOneSliceAlone) {
    Case c;
    const BsdfTable reference = Simulate(c.mesh, c.material, c.options);
    const std::string folder = Path("run.bsdf");
    Fill(folder, c, Shard{}, false, {0, 1, 2, 3});
    // Not complete yet: readers say what to do.
    try {
        ReadBsdfFile(folder);
        FAIL() << "read an unfinished folder";
    } catch (const DataError& e) {
        EXPECT_NE(std::string(e.what()).find("--resume"), std::string::npos) << e.what();
    }
    Complete(folder, c, Shard{});
    EXPECT_EQ(ResultDigest(ReadBsdfFile(folder)), ResultDigest(reference));
    EXPECT_EQ(ReadBsdfSummary(folder).slices.size(), reference.slices.size());
    // One slice reads its own file only: the others may as well be gone.
    for (std::size_t k : {0u, 1u, 3u}) fs::remove(BsdfFolderSliceFile(folder, k));
    const Slice one = ReadBsdfSlice(folder, 2, 1);
    EXPECT_EQ(one.indirect, reference.At(2, 1).indirect);
    EXPECT_EQ(one.energy.reflected(), reference.At(2, 1).energy.reflected());
    EXPECT_THROW(ReadBsdfSlice(folder, 1, 0), DataError);
    EXPECT_THROW(ReadBsdfSlice(folder, 4, 0), InvalidArgument);
    // Packed into one file: the same table.
    Fill(Path("again.bsdf"), c, Shard{}, false, {0, 1, 2, 3});
    Complete(Path("again.bsdf"), c, Shard{});
    PublishBsdfFolder(Path("again.bsdf"), Path("packed.bsdf"), Layout::kFile);
    EXPECT_FALSE(fs::exists(Path("again.bsdf")));
    EXPECT_FALSE(IsBsdfFolder(Path("packed.bsdf")));
    EXPECT_EQ(ResultDigest(ReadBsdfFile(Path("packed.bsdf"))), ResultDigest(reference));
}

TEST_F(FolderTest, ResumeComputesWhatIsMissingAndRefusesAnotherRun) {
    Case c;
    const std::string reference = ResultDigest(Simulate(c.mesh, c.material, c.options));
    const std::string folder = Path("run.bsdf.partial");
    Fill(folder, c, Shard{}, false, {1, 3});
    // A write killed part way leaves a temporary dot file.
    std::ofstream(fs::path(folder) / "incident" / ".000002.tmp123-0.exr") << "partial";
    {
        SimulationRun run(c.mesh, c.material, c.options);
        BsdfFolderWriter writer(folder, run.header(), RunSettings(c.options), Shard{}, true);
        EXPECT_EQ(writer.Missing(), (std::vector<std::size_t>{0, 2}));
        EXPECT_FALSE(fs::exists(fs::path(folder) / "incident" / ".000002.tmp123-0.exr"));
        for (std::size_t i : writer.Missing()) writer.Write(i, run.Compute(i));
        writer.Complete(run.header().metadata.notes);
    }
    EXPECT_EQ(ResultDigest(ReadBsdfFile(folder)), reference);

    Case other;
    other.options.samples = 40000;
    SimulationRun run(other.mesh, other.material, other.options);
    try {
        BsdfFolderWriter(folder, run.header(), RunSettings(other.options), Shard{}, true);
        FAIL() << "resumed another run's folder";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("--samples: 40000 here, 20000"), std::string::npos)
            << e.what();
    }
    Case wider;
    wider.options.grid = OutgoingGrid{8, 8};
    SimulationRun run8(wider.mesh, wider.material, wider.options);
    EXPECT_THROW(BsdfFolderWriter(folder, run8.header(), RunSettings(wider.options), Shard{}, true),
                 InvalidArgument);
    EXPECT_THROW(BsdfFolderWriter(folder, run.header(), RunSettings(c.options), Shard{}, false),
                 IoError);  // a new run never writes into an existing folder
}

TEST_F(FolderTest, ShardsMergeToTheOneProcessResult) {
    Case c;
    const std::string reference = ResultDigest(Simulate(c.mesh, c.material, c.options));
    const Shard a = ParseShard("1/3"), b = ParseShard("2/3"), d = ParseShard("3/3");
    EXPECT_EQ(a.index, 0u);
    EXPECT_TRUE(d.Holds(2) && d.Holds(5) && !d.Holds(3));
    Fill(Path("a"), c, a, false, {0, 3});
    Fill(Path("b"), c, b, false, {1});
    Fill(Path("d"), c, d, false, {2});
    for (const auto& [name, shard] : {std::pair{"a", a}, std::pair{"b", b}, std::pair{"d", d}}) {
        Complete(Path(name), c, shard);
    }
    const BsdfTable summary = MergeBsdfShards({Path("d"), Path("a"), Path("b")}, Path("whole"));
    EXPECT_EQ(summary.slices.size(), 8u);
    EXPECT_EQ(ResultDigest(ReadBsdfFile(Path("whole"))), reference);
    // A shard missing, one given twice, a shard of another run: refused.
    try {
        MergeBsdfShards({Path("a"), Path("b")}, Path("w2"));
        FAIL();
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("missing: 2"), std::string::npos) << e.what();
    }
    EXPECT_THROW(MergeBsdfShards({Path("a"), Path("b"), Path("d"), Path("b")}, Path("w3")),
                 InvalidArgument);
    Case other;
    other.options.seed = 7;
    SimulationRun run(other.mesh, other.material, other.options);
    BsdfFolderWriter(Path("b7"), run.header(), RunSettings(other.options), b, false)
        .Write(1, run.Compute(1));
    try {
        MergeBsdfShards({Path("a"), Path("b7"), Path("d")}, Path("w4"));
        FAIL();
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("--seed"), std::string::npos) << e.what();
    }
    EXPECT_THROW(ParseShard("0/3"), InvalidArgument);
    EXPECT_THROW(ParseShard("4/3"), InvalidArgument);
    EXPECT_THROW(ParseShard("2"), InvalidArgument);
}

TEST_F(FolderTest, TabulatedBsdfOpensAFolderLazilyWithinItsCache) {
    Case c;
    c.options.incident = {IncidentDirection{0.0, 0.0, false}, IncidentDirection{20.0, 0.0, false},
                          IncidentDirection{40.0, 0.0, false}, IncidentDirection{60.0, 0.0, false}};
    const BsdfTable table = Simulate(c.mesh, c.material, c.options);
    const std::string folder = Path("run.bsdf");
    Fill(folder, c, Shard{}, false, {0, 1, 2, 3});
    Complete(folder, c, Shard{});
    const TabulatedBsdf eager(table);
    const TabulatedBsdf lazy = TabulatedBsdf::Open(folder);
    EXPECT_EQ(lazy.slices_loaded(), 0u);
    EXPECT_EQ(eager.slices_loaded(), 0u);
    const Direction wi = IncidentDirection{30.0, 0.0, false}.ToDirection();  // between 20 and 40
    for (const Direction wo : {Direction{0.1, 0.2, 0.974679}, Direction{-0.3, 0.0, -0.953939}}) {
        EXPECT_EQ(lazy.Eval(wi, wo, 500.0), eager.Eval(wi, wo, 500.0));
        EXPECT_EQ(lazy.Pdf(wi, wo, 650.0), eager.Pdf(wi, wo, 650.0));
    }
    const auto sample = lazy.Sample(wi, 450.0, {0.3, 0.6, 0.2});
    const auto expected = eager.Sample(wi, 450.0, {0.3, 0.6, 0.2});
    ASSERT_TRUE(sample && expected);
    EXPECT_EQ(sample->wo.x, expected->wo.x);
    EXPECT_EQ(sample->pdf, expected->pdf);
    // Eval at 500 nm reads both wavelengths of directions 1 and 2 (4 slices);
    // the rest came from the cache.
    EXPECT_EQ(lazy.slices_loaded(), 4u);
    // A cache of one slice reads again what it dropped; a roomy one never.
    const TabulatedBsdf tight = TabulatedBsdf::Open(folder, 1);
    const TabulatedBsdf roomy = TabulatedBsdf::Open(folder);
    for (int round = 0; round < 3; ++round) {
        for (const TabulatedBsdf* t : {&tight, &roomy}) {
            t->Eval(IncidentDirection{20.0, 0.0, false}.ToDirection(), Direction{0, 0, 1}, 450.0);
            t->Eval(IncidentDirection{40.0, 0.0, false}.ToDirection(), Direction{0, 0, 1}, 450.0);
        }
    }
    EXPECT_GE(roomy.slices_loaded(), 2u);
    EXPECT_LE(roomy.slices_loaded(), 4u);
    EXPECT_GE(tight.slices_loaded(), 3 * roomy.slices_loaded());
    // Directions 0 and 3 were never read: they may as well be gone.
    fs::remove(BsdfFolderSliceFile(folder, 0));
    fs::remove(BsdfFolderSliceFile(folder, 3));
    EXPECT_GT(lazy.Eval(wi, Direction{0.1, 0.2, 0.974679}, 450.0), 0.0);
    EXPECT_EQ(lazy.slices_loaded(), 4u);
}

TEST(LayoutTest, AutoKeepsSmallTablesInOneFile) {
    BsdfTable header;
    header.grid = OutgoingGrid{128, 128};
    header.wavelengths_nm.assign(8, 500.0);
    header.incident.assign(100, IncidentDirection{});
    EXPECT_EQ(ResolveLayout(Layout::kAuto, header), Layout::kFile);  // 100 MiB
    header.incident.assign(22500, IncidentDirection{});              // the thesis' table
    EXPECT_EQ(ResolveLayout(Layout::kAuto, header), Layout::kFolder);
    EXPECT_EQ(ResolveLayout(Layout::kFile, header), Layout::kFile);
    EXPECT_EQ(ParseLayout("folder"), Layout::kFolder);
    EXPECT_THROW(ParseLayout("hdf5"), InvalidArgument);
}

}  // namespace
}  // namespace microscatter::bsdf
