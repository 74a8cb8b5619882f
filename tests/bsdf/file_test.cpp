// The BSDF file (file.h, docs/formats/bsdf.md): a round trip keeps every
// field and every bin bit for bit, one slice and the summary read alone, and
// damaged or foreign files give a DataError naming the file.
#include "microscatter/bsdf/file.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include "microscatter/core/error.h"
#include "microscatter/image/image.h"

namespace microscatter::bsdf {
namespace {

namespace fs = std::filesystem;

// 2 incident directions (one from below) × 3 wavelengths on a 6 × 5 grid (not
// square, so that a transposition shows), every field set to something that
// is not its default.
BsdfTable MakeTable(int width = 6, int height = 5) {
    BsdfTable t;
    BsdfMetadata& m = t.metadata;
    m.generator = "microscatter bsdfgen 0.1.0";
    m.created = "2024-05-06T07:08:09Z";
    m.command_line = "bsdfgen --mesh \"a b.obj\" --notes 'x'\n\tsecond line \xce\xb8";
    m.geometry_source = "procedural:sines(a=0.5, period=2)";
    m.geometry_hash = "0123456789abcdef";
    m.triangle_count = 123456789012ULL;
    m.tile_width_um = 10.25;
    m.tile_height_um = 1.0 / 3.0;
    m.height_um = 2.5e-3;
    m.material = "dielectric:bk7@1.33";
    m.material_description = "dielectric N-BK7 (Schott Sellmeier) in water";
    m.mode = Mode::kGS;
    m.boundary = Boundary::kOpen;
    m.backend = "embree (Embree 3.13.5, 2 threads)";
    m.seed = (1ULL << 63) + 5;  // beyond a double's integers
    m.max_depth = 37;
    m.normalisation = Normalisation::kDssf;
    m.achromatic = false;
    m.notes = "first note\nsecond note";
    t.grid.width = width;
    t.grid.height = height;
    t.wavelengths_nm = {450.0, 550.5, 650.0 + 1e-9};
    t.incident = {IncidentDirection{20.0, 30.0, false}, IncidentDirection{45.0, 1.0 / 7.0, true}};
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> value(0.0f, 3.0f);
    for (std::size_t k = 0; k < t.incident.size(); ++k) {
        for (std::size_t w = 0; w < t.wavelengths_nm.size(); ++w) {
            Slice s;
            s.incident = t.incident[k];
            s.wavelength_nm = t.wavelengths_nm[w];
            const std::size_t bins = t.grid.bin_count();
            s.direct.resize(bins);
            s.indirect.resize(bins);
            s.standard_error.resize(bins);
            for (std::size_t b = 0; b < bins; ++b) {
                s.direct[b] = value(rng);
                s.indirect[b] = b % 7 == 0 ? 0.0f : value(rng) * 1e-6f;
                s.standard_error[b] = b % 11 == 0 ? 1e-40f : value(rng) * 1e-3f;  // a denormal
            }
            const double base = 0.01 * static_cast<double>(1 + k * 3 + w);
            s.energy = {base,        base + 0.1, base + 0.2, base + 0.3, base + 0.04,
                        base + 0.05, base / 3,   base / 7,   1e-300};
            s.energy_standard_error = {base * 1e-3, 2e-4, 3e-4, 4e-4, 5e-4, 6e-4, 7e-4, 8e-4, 0.0};
            s.samples = 5'000'000'123ULL + k;
            s.rays = 18'446'744'073'709'551'615ULL - w;  // the largest uint64
            s.seconds = 12.5 + static_cast<double>(w);
            s.relative_error_dssf = 1.0 / 3000.0;
            s.relative_error_peak = 0.0125;
            s.normalisation_factor = 1.0 / (0.97 + 0.01 * static_cast<double>(w));
            t.slices.push_back(std::move(s));
        }
    }
    return t;
}

void ExpectBitEqual(const std::vector<float>& a, const std::vector<float>& b, const char* what) {
    ASSERT_EQ(a.size(), b.size()) << what;
    if (a.empty()) return;  // memcmp takes no null pointers, even for 0 bytes
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0) << what;
}

void ExpectEnergyEqual(const EnergyTerms& a, const EnergyTerms& b) {
    EXPECT_EQ(a.reflected_direct, b.reflected_direct);
    EXPECT_EQ(a.reflected_indirect, b.reflected_indirect);
    EXPECT_EQ(a.transmitted_direct, b.transmitted_direct);
    EXPECT_EQ(a.transmitted_indirect, b.transmitted_indirect);
    EXPECT_EQ(a.absorbed, b.absorbed);
    EXPECT_EQ(a.lost_sideways, b.lost_sideways);
    EXPECT_EQ(a.lost_depth, b.lost_depth);
    EXPECT_EQ(a.missed, b.missed);
    EXPECT_EQ(a.not_traced, b.not_traced);
}

void ExpectSliceEqual(const Slice& a, const Slice& b, bool bins) {
    EXPECT_EQ(a.incident.theta_deg, b.incident.theta_deg);
    EXPECT_EQ(a.incident.phi_deg, b.incident.phi_deg);
    EXPECT_EQ(a.incident.from_below, b.incident.from_below);
    EXPECT_EQ(a.wavelength_nm, b.wavelength_nm);
    if (bins) {
        ExpectBitEqual(a.direct, b.direct, "direct");
        ExpectBitEqual(a.indirect, b.indirect, "indirect");
        ExpectBitEqual(a.standard_error, b.standard_error, "standard_error");
        ExpectBitEqual(a.coherent, b.coherent, "coherent");
    }
    EXPECT_EQ(a.wave.coherent_reflected, b.wave.coherent_reflected);
    EXPECT_EQ(a.wave.coherent_transmitted, b.wave.coherent_transmitted);
    EXPECT_EQ(a.wave.masked_wave, b.wave.masked_wave);
    EXPECT_EQ(a.wave.masked_geometric, b.wave.masked_geometric);
    ExpectEnergyEqual(a.energy, b.energy);
    ExpectEnergyEqual(a.energy_standard_error, b.energy_standard_error);
    EXPECT_EQ(a.samples, b.samples);
    EXPECT_EQ(a.rays, b.rays);
    EXPECT_EQ(a.seconds, b.seconds);
    EXPECT_EQ(a.relative_error_dssf, b.relative_error_dssf);
    EXPECT_EQ(a.relative_error_peak, b.relative_error_peak);
    EXPECT_EQ(a.normalisation_factor, b.normalisation_factor);
}

void ExpectTableEqual(const BsdfTable& a, const BsdfTable& b, bool bins) {
    const BsdfMetadata& x = a.metadata;
    const BsdfMetadata& y = b.metadata;
    EXPECT_EQ(x.generator, y.generator);
    EXPECT_EQ(x.created, y.created);
    EXPECT_EQ(x.command_line, y.command_line);
    EXPECT_EQ(x.geometry_source, y.geometry_source);
    EXPECT_EQ(x.geometry_hash, y.geometry_hash);
    EXPECT_EQ(x.triangle_count, y.triangle_count);
    EXPECT_EQ(x.tile_width_um, y.tile_width_um);
    EXPECT_EQ(x.tile_height_um, y.tile_height_um);
    EXPECT_EQ(x.height_um, y.height_um);
    EXPECT_EQ(x.material, y.material);
    EXPECT_EQ(x.material_description, y.material_description);
    EXPECT_EQ(x.mode, y.mode);
    EXPECT_EQ(x.boundary, y.boundary);
    EXPECT_EQ(x.backend, y.backend);
    EXPECT_EQ(x.seed, y.seed);
    EXPECT_EQ(x.max_depth, y.max_depth);
    EXPECT_EQ(x.normalisation, y.normalisation);
    EXPECT_EQ(x.achromatic, y.achromatic);
    EXPECT_EQ(x.notes, y.notes);
    EXPECT_EQ(a.grid.width, b.grid.width);
    EXPECT_EQ(a.grid.height, b.grid.height);
    EXPECT_EQ(a.wavelengths_nm, b.wavelengths_nm);
    ASSERT_EQ(a.incident.size(), b.incident.size());
    for (std::size_t k = 0; k < a.incident.size(); ++k) {
        EXPECT_EQ(a.incident[k].theta_deg, b.incident[k].theta_deg);
        EXPECT_EQ(a.incident[k].phi_deg, b.incident[k].phi_deg);
        EXPECT_EQ(a.incident[k].from_below, b.incident[k].from_below);
    }
    ASSERT_EQ(a.slices.size(), b.slices.size());
    for (std::size_t s = 0; s < a.slices.size(); ++s) {
        SCOPED_TRACE("slice " + std::to_string(s));
        ExpectSliceEqual(a.slices[s], b.slices[s], bins);
    }
}

std::string ReadBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void WriteBytes(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Runs `f`, expecting a DataError whose message names `path` and contains `what`.
template <typename F>
void ExpectDataError(F f, const std::string& path, const std::string& what) {
    try {
        f();
        ADD_FAILURE() << "no DataError for " << path << " (" << what << ")";
    } catch (const DataError& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find(path), std::string::npos) << message;
        EXPECT_NE(message.find(what), std::string::npos) << message;
    }
}

class BsdfFileTest : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("bsdf_file_test_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override {
        std::error_code ec;
        fs::permissions(dir_, fs::perms::owner_all, ec);
        fs::remove_all(dir_, ec);
    }
    std::string Path(const std::string& name) const { return (dir_ / name).string(); }
    std::size_t FilesInDir() const {
        return static_cast<std::size_t>(
            std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
    }
    fs::path dir_;
};

TEST_F(BsdfFileTest, RoundTripKeepsEveryFieldAndBinBitForBit) {
    const BsdfTable table = MakeTable();
    const std::string path = Path("table.exr");
    WriteBsdfFile(path, table);
    ExpectTableEqual(table, ReadBsdfFile(path), true);
}

// The wave-optics modes' coherent channel and terms (C5 §4, Eq 20).
TEST_F(BsdfFileTest, RoundTripOfTheWaveModesCoherentPartAndTerms) {
    BsdfTable table = MakeTable();
    table.metadata.mode = Mode::kWM;
    for (std::size_t i = 0; i < table.slices.size(); ++i) {
        Slice& s = table.slices[i];
        s.coherent.resize(s.direct.size());
        for (std::size_t b = 0; b < s.direct.size(); ++b) {
            s.coherent[b] = b % 5 == 0 ? s.direct[b] : 0.25f * s.direct[b] + 1e-30f;
        }
        s.wave = {0.125 + double(i), 1.0 / 3.0, 0.0625, 0.5 + 1e-12};
    }
    const std::string path = Path("wave.exr");
    WriteBsdfFile(path, table);
    ExpectTableEqual(table, ReadBsdfFile(path), true);
    ExpectTableEqual(table, ReadBsdfSummary(path), false);
    // A slice whose coherent part does not fit the grid is not written.
    table.slices[3].coherent.pop_back();
    EXPECT_THROW(WriteBsdfFile(Path("bad.exr"), table), InvalidArgument);
    EXPECT_FALSE(fs::exists(Path("bad.exr")));
}

TEST_F(BsdfFileTest, RoundTripOfAnAchromaticSingleSliceTable) {
    BsdfTable table = MakeTable(1, 1);
    table.metadata.achromatic = true;
    table.metadata.mode = Mode::kGM;
    table.metadata.boundary = Boundary::kPeriodic;
    table.metadata.normalisation = Normalisation::kNone;
    table.wavelengths_nm = {550.0};
    table.incident.resize(1);
    table.slices.resize(1);  // incident 0, wavelength 0
    table.slices[0].wavelength_nm = 550.0;
    const std::string path = Path("one.exr");
    WriteBsdfFile(path, table);
    ExpectTableEqual(table, ReadBsdfFile(path), true);
}

TEST_F(BsdfFileTest, OneSliceReadAloneEqualsTheFullRead) {
    const BsdfTable table = MakeTable();
    const std::string path = Path("table.exr");
    WriteBsdfFile(path, table);
    const BsdfTable full = ReadBsdfFile(path);
    for (std::size_t k = 0; k < table.incident.size(); ++k) {
        for (std::size_t w = 0; w < table.wavelengths_nm.size(); ++w) {
            SCOPED_TRACE("incident " + std::to_string(k) + ", wavelength " + std::to_string(w));
            ExpectSliceEqual(ReadBsdfSlice(path, k, w), full.At(k, w), true);
        }
    }
    EXPECT_THROW(ReadBsdfSlice(path, 2, 0), InvalidArgument);
    EXPECT_THROW(ReadBsdfSlice(path, 0, 3), InvalidArgument);
}

TEST_F(BsdfFileTest, SummaryHasTheEnergyTermsWithoutBins) {
    const BsdfTable table = MakeTable();
    const std::string path = Path("table.exr");
    WriteBsdfFile(path, table);
    const BsdfTable summary = ReadBsdfSummary(path);
    ExpectTableEqual(table, summary, false);
    for (const Slice& s : summary.slices) {
        EXPECT_TRUE(s.direct.empty());
        EXPECT_TRUE(s.indirect.empty());
        EXPECT_TRUE(s.standard_error.empty());
    }
}

TEST_F(BsdfFileTest, TruncatedFileIsADataErrorNamingTheFile) {
    const std::string path = Path("table.exr");
    WriteBsdfFile(path, MakeTable(16, 16));
    const std::string bytes = ReadBytes(path);
    ASSERT_GT(bytes.size(), 2000u);
    // Cut in the last part's pixels, in the middle, in the headers, and empty.
    for (std::size_t size :
         {bytes.size() - 40, bytes.size() / 2, std::size_t{300}, std::size_t{0}}) {
        SCOPED_TRACE("truncated to " + std::to_string(size) + " bytes");
        const std::string cut = Path("cut.exr");
        WriteBytes(cut, bytes.substr(0, size));
        ExpectDataError([&] { ReadBsdfFile(cut); }, cut, "");
    }
}

TEST_F(BsdfFileTest, ForeignFilesAreDataErrorsNamingTheFile) {
    const image::FloatImage picture(4, 3, 3, 0.5f);
    const std::string exr = Path("picture.exr");
    image::WriteImage(exr, picture);
    ExpectDataError([&] { ReadBsdfFile(exr); }, exr, "not a microscatter BSDF file");
    ExpectDataError([&] { ReadBsdfSummary(exr); }, exr, "not a microscatter BSDF file");
    ExpectDataError([&] { ReadBsdfSlice(exr, 0, 0); }, exr, "not a microscatter BSDF file");
    const std::string png = Path("picture.png");
    image::WriteImage(png, picture);
    ExpectDataError([&] { ReadBsdfFile(png); }, png, "not a BSDF file");
    const std::string text = Path("notes.exr");
    WriteBytes(text, "not an image at all\n");
    ExpectDataError([&] { ReadBsdfFile(text); }, text, "");
    EXPECT_THROW(ReadBsdfFile(Path("missing.exr")), IoError);
}

// Same-length byte patches of the JSON in the header.
TEST_F(BsdfFileTest, DamagedMetadataIsADataErrorNamingTheField) {
    const std::string path = Path("table.exr");
    WriteBsdfFile(path, MakeTable());
    const std::string bytes = ReadBytes(path);
    struct Patch {
        const char* from;
        const char* to;
        const char* message;
    } patches[] = {
        {"\"mode\":\"GS\"", "\"mode\":\"QQ\"", "field 'metadata.mode'"},
        {"\"grid\":{", "\"grid\":[", "is not valid JSON"},
        {"\"max_depth\":37", "\"max_depth\":-7", ""},
        {"\"wavelength_index\":1", "\"wavelength_index\":2", "must hold slice"},
        {"\"samples\":", "\"sampler\":", "field 'samples' is missing"},
        {"\"microscatter-bsdf\"", "\"microscatter-bsdg\"", "field 'format'"},
    };
    for (const Patch& p : patches) {
        SCOPED_TRACE(p.from);
        ASSERT_EQ(std::strlen(p.from), std::strlen(p.to));
        std::string damaged = bytes;
        const std::size_t at = damaged.find(p.from);
        ASSERT_NE(at, std::string::npos);
        damaged.replace(at, std::strlen(p.to), p.to);
        const std::string bad = Path("bad.exr");
        WriteBytes(bad, damaged);
        if (std::string(p.from) == "\"max_depth\":37") {
            // Still a valid file: max_depth is not range-checked by the format.
            EXPECT_EQ(ReadBsdfSummary(bad).metadata.max_depth, -7);
            continue;
        }
        ExpectDataError([&] { ReadBsdfFile(bad); }, bad, p.message);
    }
}

TEST_F(BsdfFileTest, InvalidTableIsNotWrittenAndTheOldFileSurvives) {
    const std::string path = Path("table.exr");
    WriteBsdfFile(path, MakeTable());
    const std::string before = ReadBytes(path);
    BsdfTable bad = MakeTable(3, 3);
    bad.slices[4].direct[2] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THROW(WriteBsdfFile(path, bad), InvalidArgument);
    bad = MakeTable(3, 3);
    bad.slices.pop_back();
    EXPECT_THROW(WriteBsdfFile(path, bad), InvalidArgument);
    EXPECT_EQ(ReadBytes(path), before);
    EXPECT_EQ(FilesInDir(), 1u);
}

TEST_F(BsdfFileTest, FailedWriteLeavesTheOldFileIntact) {
    const std::string path = Path("table.exr");
    WriteBsdfFile(path, MakeTable());
    const std::string before = ReadBytes(path);
    // A write that fails half-way: a file size limit below the new file's
    // size (root ignores permissions, not this).
    struct rlimit old_limit {};
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old_limit), 0);
    const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
    struct rlimit limit = old_limit;
    limit.rlim_cur = 64 * 1024;
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &limit), 0);
    bool threw_io_error = false;
    try {
        WriteBsdfFile(path, MakeTable(256, 256));
    } catch (const IoError& e) {
        threw_io_error = true;
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    } catch (...) {
    }
    ::setrlimit(RLIMIT_FSIZE, &old_limit);
    std::signal(SIGXFSZ, old_handler);
    EXPECT_TRUE(threw_io_error);
    EXPECT_EQ(ReadBytes(path), before);
    EXPECT_EQ(FilesInDir(), 1u) << "the temporary file was left behind";
    ExpectTableEqual(MakeTable(), ReadBsdfFile(path), true);

    // A folder that does not exist.
    EXPECT_THROW(WriteBsdfFile(Path("no/such/folder/table.exr"), MakeTable()), IoError);
    // A folder without write permission (meaningless for root).
    if (::geteuid() != 0) {
        fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec);
        EXPECT_THROW(WriteBsdfFile(path, MakeTable(8, 8)), IoError);
        fs::permissions(dir_, fs::perms::owner_all);
        EXPECT_EQ(ReadBytes(path), before);
    }
}

TEST_F(BsdfFileTest, OverwritingReplacesTheFile) {
    const std::string path = Path("table.exr");
    WriteBsdfFile(path, MakeTable(8, 8));
    WriteBsdfFile(path, MakeTable());
    ExpectTableEqual(MakeTable(), ReadBsdfFile(path), true);
    EXPECT_EQ(FilesInDir(), 1u);
}

}  // namespace
}  // namespace microscatter::bsdf
