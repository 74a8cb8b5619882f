// Tests of the cure curve and quantisation (cure.h), the PNG and zip
// encoders (png.h, zip.h), and the PNG stacks and SL1 archives (output.h).
#include "microscatter/dlp/output.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>

#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "png.h"
#include "test_solids.h"
#include "zip.h"

namespace microscatter::dlp {
namespace {

namespace fs = std::filesystem;

class OutputTest : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("dlp_output_test_" + std::to_string(getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::string Path(const std::string& name) const { return (dir_ / name).string(); }
    fs::path dir_;
};

PrinterProfile SmallPrinter() {
    PrinterProfile p;
    p.name = "test";
    p.resolution_x = 160;
    p.resolution_y = 100;
    p.pixel_pitch_um = 10.0;
    p.layer_um = 18.0;
    return p;
}

TEST(Cure, C4CurveAndItsInverse) {
    const CureCurve c4;
    // The threshold intensity e^(−α/β) + γ cures nothing; I = 1 cures
    // α + β·ln(1 − γ) = 17.812 µm of the 18.
    const double threshold = std::exp(-17.71 / 10.24) - 0.01;
    EXPECT_EQ(CuredFraction(c4, threshold * 0.999, 18.0), 0.0);
    EXPECT_NEAR(CuredFraction(c4, 1.0, 18.0), (17.71 + 10.24 * std::log(1.01)) / 18.0, 1e-12);
    // Round trip wherever the inverse needs no more than full intensity.
    for (double h = 0.001; h < 0.989; h += 0.01) {
        const double i = CureIntensity(c4, h, 18.0);
        EXPECT_GT(i, threshold);
        EXPECT_LT(i, 1.0);
        EXPECT_NEAR(CuredFraction(c4, i, 18.0), h, 1e-12) << h;
    }
    EXPECT_EQ(CureIntensity(c4, 0.0, 18.0), 0.0);
    EXPECT_EQ(CureIntensity(c4, 1.0, 18.0), 1.0);  // clamped: the resin cannot do more
    // Monotone: more height needs more light.
    EXPECT_LT(CureIntensity(c4, 0.3, 18.0), CureIntensity(c4, 0.31, 18.0));
}

TEST(Cure, Parsing) {
    EXPECT_TRUE(ParseCureCurve("c4").has_value());
    EXPECT_FALSE(ParseCureCurve("none").has_value());
    const auto c = ParseCureCurve("20,8.5,-0.02");
    ASSERT_TRUE(c.has_value());
    EXPECT_EQ(c->beta_um, 8.5);
    EXPECT_THROW(ParseCureCurve("20,0,-0.02"), InvalidArgument);
    EXPECT_THROW(ParseCureCurve("banana"), InvalidArgument);
}

TEST(Cure, QuantisationLevels) {
    std::vector<float> coverage = {0.0f, 1e-12f, 0.2f, 0.5f, 0.9999999f, 1.0000001f};
    GrayOptions linear;
    linear.cure.reset();
    linear.bits = 4;
    const auto bytes = QuantizeLayer(coverage, 6, 1, linear, 18.0);
    for (std::uint8_t b : bytes) EXPECT_EQ(b % 17, 0) << int{b};  // 16 levels: multiples of 17
    EXPECT_EQ(bytes[0], 0);
    EXPECT_EQ(bytes[1], 0);    // round-off is empty, not the curve's threshold
    EXPECT_EQ(bytes[2], 51);   // 0.2·15 = 3 → 51
    EXPECT_EQ(bytes[3], 136);  // 7.5 rounds to 8 → 136
    EXPECT_EQ(bytes[4], 255);
    EXPECT_EQ(bytes[5], 255);
    GrayOptions c4;  // 8 bits through the curve
    const auto cured = QuantizeLayer(coverage, 6, 1, c4, 18.0);
    EXPECT_EQ(cured[2], std::lround(CureIntensity(CureCurve{}, 0.2, 18.0) * 255));
}

// Dithering keeps the mean intensity of a uniform field to well within one
// level, which plain rounding to 3 bits misses by up to half a level.
TEST(Cure, DitheringKeepsTheMean) {
    const int w = 64, h = 64;
    std::vector<float> coverage(static_cast<std::size_t>(w) * h, 0.37f);
    GrayOptions o;
    o.cure.reset();
    o.bits = 3;
    o.dither = true;
    const auto dithered = QuantizeLayer(coverage, w, h, o, 18.0);
    o.dither = false;
    const auto rounded = QuantizeLayer(coverage, w, h, o, 18.0);
    auto mean = [](const std::vector<std::uint8_t>& v) {
        return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size()) / 255;
    };
    // 0.37·7 = 2.59 levels: rounding gives level 3, byte round(3·255/7) = 109.
    EXPECT_NEAR(mean(rounded), 109.0 / 255, 1e-12);
    // Dithered: the levels' bytes are the levels' values to 1/510, and error
    // diffusion keeps the mean to a fraction of a level (here 1/20 of 1/7).
    EXPECT_NEAR(mean(dithered), 0.37, 1.0 / 7 / 20 + 1.0 / 510);
}

TEST(Png, RunEncoderRoundTrips) {
    const int w = 700, h = 40;  // runs longer and shorter than a match (258)
    std::vector<std::uint8_t> image(static_cast<std::size_t>(w) * h, 0);
    for (int j = 0; j < h; ++j) {
        for (int i = 0; i < w; ++i) {
            std::uint8_t v = 0;
            if (j % 3 == 1) v = static_cast<std::uint8_t>((i * 7 + j) % 256);  // no runs
            if (j % 3 == 2) v = i > 100 && i < 650 ? 255 : (i % 5 == 0 ? 17 : 0);
            image[static_cast<std::size_t>(j) * w + i] = v;
        }
    }
    // Rows of zeros as nullptr, the others as spans of the middle part
    // (zeros beyond them are the encoder's).
    const std::string png = detail::EncodeRunsPng(w, h, [&](int j) -> detail::RowSpan {
        if (j % 3 == 0) return {};
        const std::uint8_t* data = image.data() + static_cast<std::size_t>(j) * w;
        int x0 = 0, x1 = w;
        while (x0 < x1 && data[x0] == 0) ++x0;
        while (x1 > x0 && data[x1 - 1] == 0) --x1;
        return {data + x0, x0, x1 - x0};
    });
    const detail::DecodedPng back = detail::DecodePng(png, "test");
    ASSERT_EQ(back.width, w);
    ASSERT_EQ(back.height, h);
    ASSERT_EQ(back.channels, 1);
    EXPECT_EQ(back.pixels, image);
    // The zlib encoder too, in RGB.
    const std::string rgb = detail::EncodePng(3, 2, 3, [](int j, std::uint8_t* row) {
        for (int k = 0; k < 9; ++k) row[k] = static_cast<std::uint8_t>(j * 9 + k);
    });
    const detail::DecodedPng back_rgb = detail::DecodePng(rgb, "rgb");
    ASSERT_EQ(back_rgb.channels, 3);
    for (int k = 0; k < 18; ++k) EXPECT_EQ(back_rgb.pixels[k], k);
    // A damaged file is refused with its name.
    std::string bad = png;
    bad[bad.size() / 2] ^= 0x5a;
    EXPECT_THROW(detail::DecodePng(bad, "bad.png"), DataError);
}

TEST_F(OutputTest, ZipRoundTripAndDamage) {
    const std::string path = Path("a.zip");
    {
        detail::ZipWriter zip(path);
        zip.Add("stored.txt", "hello stored", false);
        zip.Add("dir/deflated.txt", std::string(10000, 'x') + "end", true);
        zip.Add("empty", "", false);
        zip.Finish();
    }
    const detail::ZipReader zip(path);
    ASSERT_EQ(zip.names().size(), 3u);
    EXPECT_EQ(zip.Read("stored.txt"), "hello stored");
    EXPECT_EQ(zip.Read("dir/deflated.txt"), std::string(10000, 'x') + "end");
    EXPECT_EQ(zip.Read("empty"), "");
    EXPECT_THROW(zip.Read("missing"), DataError);
    std::string bytes = ReadFileToString(path);
    bytes[40] ^= 0x01;  // inside the first entry's data
    WriteFileAtomically(Path("b.zip"), bytes);
    EXPECT_THROW(detail::ZipReader(Path("b.zip")).Read("stored.txt"), DataError);
}

// The archive reads back as the layers that were sliced, quantised.
TEST_F(OutputTest, Sl1ReadsBackTheSameLayers) {
    microgeom::Mesh sphere = testing::Sphere(300.0, 3);
    const PrinterProfile printer = SmallPrinter();
    const microgeom::Mesh placed = PlaceOnPlatform(sphere, printer, Placement{1.0});
    const Slicer slicer(placed, printer);
    WriteOptions options;
    int calls = 0;
    options.progress = [&](int done, int total) {
        ++calls;
        EXPECT_EQ(total, slicer.layer_count());
        EXPECT_EQ(done, calls);
    };
    const std::string path = Path("sphere.sl1");
    const SliceSummary s = WriteSlices(slicer, path, options, MeshVolume(placed));
    EXPECT_EQ(calls, slicer.layer_count());
    EXPECT_NEAR(s.sliced_volume_um3 / s.mesh_volume_um3, 1.0, 1e-7);
    const Sl1Archive a = ReadSl1(path, true);
    ASSERT_EQ(static_cast<int>(a.layers.size()), slicer.layer_count());
    EXPECT_EQ(a.width, 160);
    EXPECT_EQ(a.height, 100);
    EXPECT_EQ(a.config.at("jobDir"), "sphere");
    EXPECT_EQ(a.config.at("numFast"), std::to_string(slicer.layer_count()));
    EXPECT_EQ(a.config.at("layerHeight"), "0.018");
    EXPECT_EQ(a.prusaslicer.at("printer_technology"), "SLA");
    EXPECT_EQ(a.prusaslicer.at("display_width"), "1.6");
    EXPECT_EQ(a.thumbnails.size(), 2u);
    std::uint64_t lit = 0;
    for (int k = 0; k < slicer.layer_count(); ++k) {
        const LayerRegion r = slicer.Layer(k);
        const auto bytes = QuantizeLayer(r.gray, r.width, r.height, options.gray, 18.0);
        std::vector<std::uint8_t> full(160 * 100, 0);
        for (int j = 0; j < r.height; ++j) {
            for (int i = 0; i < r.width; ++i) {
                full[(r.y0 + j) * 160 + r.x0 + i] = bytes[j * r.width + i];
            }
        }
        EXPECT_EQ(a.layers[k], full) << "layer " << k;
        for (std::uint8_t b : full) lit += b > 0;
    }
    EXPECT_EQ(lit, s.lit_pixels);
}

TEST_F(OutputTest, PngStackReplacesAFolderOnlyWhenComplete) {
    const PrinterProfile printer = SmallPrinter();
    const microgeom::Mesh box =
        PlaceOnPlatform(testing::Box(200, 100, 50), printer, Placement{1.0});
    const Slicer slicer(box, printer);
    const std::string folder = Path("stack");
    fs::create_directories(folder);
    WriteFileAtomically(folder + "/old.txt", "old");
    WriteSlices(slicer, folder + "/", {}, MeshVolume(box));
    EXPECT_FALSE(fs::exists(folder + "/old.txt"));
    for (int k = 0; k < slicer.layer_count(); ++k) {
        char name[32];
        std::snprintf(name, sizeof name, "/%05d.png", k);
        const auto png = detail::DecodePng(ReadFileToString(folder + name), name);
        EXPECT_EQ(png.width, 160);
    }
    // A failure (here: progress throws) leaves the folder as it was.
    WriteFileAtomically(folder + "/marker.txt", "kept");
    WriteOptions failing;
    failing.progress = [](int done, int) {
        if (done == 2) throw IoError("disk full (simulated)");
    };
    EXPECT_THROW(WriteSlices(slicer, folder, failing, 0.0), IoError);
    EXPECT_TRUE(fs::exists(folder + "/marker.txt"));
    // And an archive: nothing appears.
    EXPECT_THROW(WriteSlices(slicer, Path("x.sl1"), failing, 0.0), IoError);
    EXPECT_FALSE(fs::exists(Path("x.sl1")));
    int stray = 0;
    for (const auto& e : fs::directory_iterator(dir_)) stray += e.path().filename() != "stack";
    EXPECT_EQ(stray, 0);
}

TEST_F(OutputTest, BadOutputsBeforeWork) {
    EXPECT_THROW(OutputFormatFromPath(Path("out.zip")), InvalidArgument);
    EXPECT_THROW(CheckOutput(Path("missing/out.sl1")), IoError);
    EXPECT_THROW(CheckOutput(Path("missing/stack/")), IoError);
    EXPECT_NO_THROW(CheckOutput(Path("ok.sl1")));
    // Not an archive.
    WriteFileAtomically(Path("junk.sl1"), "not a zip at all, just text");
    EXPECT_THROW(ReadSl1(Path("junk.sl1")), DataError);
}

}  // namespace
}  // namespace microscatter::dlp
