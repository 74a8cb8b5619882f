// RenderSlicePicture: synthetic tables filled by hand give the expected colour
// at the centre of each bin, black outside the disk, the circle's outline and
// the log2 colour bar.
#include "microscatter/bsdf/pictures.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "microscatter/core/error.h"
#include "microscatter/image/image.h"
#include "microscatter/spectral/colour.h"

namespace microscatter::bsdf {
namespace {

constexpr int kSize = 8;

BsdfTable EmptyTable(std::vector<double> wavelengths = {550.0}) {
    BsdfTable t;
    t.grid.width = kSize;
    t.grid.height = kSize;
    t.wavelengths_nm = std::move(wavelengths);
    t.metadata.achromatic = t.wavelengths_nm.size() == 1;
    t.incident = {IncidentDirection{30.0, 0.0, false}};
    for (double nm : t.wavelengths_nm) {
        Slice s;
        s.incident = t.incident[0];
        s.wavelength_nm = nm;
        s.direct.assign(t.grid.bin_count(), 0.0f);
        s.indirect.assign(t.grid.bin_count(), 0.0f);
        s.standard_error.assign(t.grid.bin_count(), 0.0f);
        t.slices.push_back(s);
    }
    return t;
}

std::size_t Bin(int hemisphere, int i, int j) {
    return static_cast<std::size_t>(hemisphere * kSize * kSize + j * kSize + i);
}

void SetBin(BsdfTable& t, int hemisphere, int i, int j, double value, std::size_t w = 0) {
    t.slices[w].direct[Bin(hemisphere, i, j)] = static_cast<float>(value);
}

using Rgb8 = std::array<int, 3>;

Rgb8 Pixel(const image::ByteImage& picture, int x, int y) {
    return {picture.at(x, y, 0), picture.at(x, y, 1), picture.at(x, y, 2)};
}

// The picture's pixel at the centre of bin (i, j) of a hemisphere.
Rgb8 BinPixel(const image::ByteImage& picture, const SlicePictureLayout& layout, int hemisphere,
              int i, int j) {
    const int s = layout.pixels_per_bin;
    const int left = hemisphere == 0 ? layout.upper_left : layout.lower_left;
    return Pixel(picture, left + i * s + s / 2, layout.top + j * s + s / 2);
}

Rgb8 MapColour(double t) {
    const std::array<float, 3> c = image::MapColor(image::ColorMap::kSequential, t);
    return {static_cast<int>(std::lround(c[0] * 255.0f)),
            static_cast<int>(std::lround(c[1] * 255.0f)),
            static_cast<int>(std::lround(c[2] * 255.0f))};
}

const Rgb8 kBlack = {0, 0, 0};

SlicePictureOptions Log2() {
    SlicePictureOptions o;
    o.scale = SlicePictureOptions::Scale::kLog2;
    return o;
}

TEST(SlicePicture, Log2ColoursEachBinByItsValue) {
    BsdfTable t = EmptyTable();
    SetBin(t, 0, 3, 4, 8.0);             // log2 = 3: t = 0.65
    SetBin(t, 0, 4, 3, std::exp2(-20));  // below the range: its bottom colour
    SetBin(t, 0, 2, 2, std::exp2(20));   // above: its top colour
    SetBin(t, 1, 5, 4, 1.0);             // lower hemisphere, log2 = 0: t = 0.5
    const SlicePictureOptions options = Log2();
    const SlicePictureLayout layout = LayoutSlicePicture(t.grid, options);
    const image::ByteImage picture = RenderSlicePicture(t, 0, options);
    ASSERT_EQ(picture.width(), layout.width);
    ASSERT_EQ(picture.height(), layout.height);
    ASSERT_EQ(picture.channels(), 3);
    EXPECT_EQ(layout.pixels_per_bin, 32);  // 256 / 8
    EXPECT_EQ(BinPixel(picture, layout, 0, 3, 4), MapColour(0.65));
    EXPECT_EQ(BinPixel(picture, layout, 0, 4, 3), MapColour(0.0));
    EXPECT_EQ(BinPixel(picture, layout, 0, 2, 2), MapColour(1.0));
    EXPECT_EQ(BinPixel(picture, layout, 1, 5, 4), MapColour(0.5));
    // f = 0 is black, in either hemisphere.
    EXPECT_EQ(BinPixel(picture, layout, 0, 4, 4), kBlack);
    EXPECT_EQ(BinPixel(picture, layout, 1, 3, 4), kBlack);
    // The other hemisphere's bin of the same index is not the one coloured.
    EXPECT_EQ(BinPixel(picture, layout, 1, 3, 4), kBlack);
    EXPECT_EQ(BinPixel(picture, layout, 0, 5, 4), kBlack);
}

TEST(SlicePicture, OutsideTheDiskIsBlackAndTheCircleIsDrawn) {
    BsdfTable t = EmptyTable();
    for (int h = 0; h < 2; ++h) {
        for (int j = 0; j < kSize; ++j) {
            for (int i = 0; i < kSize; ++i) SetBin(t, h, i, j, 1.0);  // corners too
        }
    }
    const SlicePictureOptions options = Log2();
    const SlicePictureLayout layout = LayoutSlicePicture(t.grid, options);
    const image::ByteImage picture = RenderSlicePicture(t, 0, options);
    const int hw = kSize * layout.pixels_per_bin;
    // A corner of each hemisphere's square is outside the disk: black, though
    // its bin holds a value.
    EXPECT_EQ(Pixel(picture, layout.upper_left, layout.top), kBlack);
    EXPECT_EQ(Pixel(picture, layout.lower_left + hw - 1, layout.top + hw - 1), kBlack);
    // A corner bin's pixel just inside the disk shows the value.
    EXPECT_EQ(BinPixel(picture, layout, 0, 1, 1), MapColour(0.5));
    // The outline just outside the circle, where it touches the square's top.
    const Rgb8 grey = {128, 128, 128};
    EXPECT_EQ(Pixel(picture, layout.upper_left + hw / 2, layout.top - 1), grey);
    EXPECT_EQ(Pixel(picture, layout.lower_left - 1, layout.top + hw / 2), grey);
    // Without annotation: no outline, no bar, no margins.
    SlicePictureOptions bare = Log2();
    bare.annotate = false;
    const SlicePictureLayout bare_layout = LayoutSlicePicture(t.grid, bare);
    const image::ByteImage plain = RenderSlicePicture(t, 0, bare);
    EXPECT_EQ(plain.width(), 2 * hw);
    EXPECT_EQ(plain.height(), hw);
    EXPECT_EQ(bare_layout.lower_left, hw);
    EXPECT_EQ(bare_layout.bar_width, 0);
    EXPECT_EQ(Pixel(plain, 0, 0), kBlack);
    EXPECT_EQ(Pixel(plain, hw + hw / 2, hw / 2), MapColour(0.5));
}

TEST(SlicePicture, Log2HasALabelledColourBar) {
    BsdfTable t = EmptyTable();
    const SlicePictureOptions options = Log2();
    const SlicePictureLayout layout = LayoutSlicePicture(t.grid, options);
    const image::ByteImage picture = RenderSlicePicture(t, 0, options);
    ASSERT_GT(layout.bar_width, 0);
    ASSERT_EQ(layout.bar_height, kSize * layout.pixels_per_bin);
    EXPECT_GE(layout.bar_left, layout.lower_left + kSize * layout.pixels_per_bin);
    EXPECT_LE(layout.bar_left + layout.bar_width, layout.width);
    const int column = layout.bar_left + layout.bar_width / 2;
    for (int row : {0, layout.bar_height / 4, layout.bar_height / 2, layout.bar_height - 1}) {
        const double tt = 1.0 - (row + 0.5) / layout.bar_height;
        EXPECT_EQ(Pixel(picture, column, layout.bar_top + row), MapColour(tt)) << "row " << row;
    }
    // Labels in text grey right of the bar, and a caption above it.
    int label_pixels = 0, caption_pixels = 0;
    for (int y = 0; y < layout.height; ++y) {
        for (int x = layout.bar_left + layout.bar_width + 4; x < layout.width; ++x) {
            if (Pixel(picture, x, y) == Rgb8{220, 220, 220}) ++label_pixels;
        }
        for (int x = layout.bar_left; x < layout.width && y < layout.bar_top; ++x) {
            if (Pixel(picture, x, y) == Rgb8{220, 220, 220}) ++caption_pixels;
        }
    }
    EXPECT_GT(label_pixels, 100);
    EXPECT_GT(caption_pixels, 100);
}

TEST(SlicePicture, LinearRgbOfAnAchromaticTableIsGrey) {
    BsdfTable t = EmptyTable();
    SetBin(t, 0, 3, 3, 2.0);
    SetBin(t, 1, 4, 4, 0.5);
    SlicePictureOptions options;
    options.exposure = 0.25;  // 2 → 0.5 linear
    const SlicePictureLayout layout = LayoutSlicePicture(t.grid, options);
    const image::ByteImage picture = RenderSlicePicture(t, 0, options);
    const int half = spectral::SrgbEncode8(0.5);
    const int eighth = spectral::SrgbEncode8(0.125);
    EXPECT_EQ(BinPixel(picture, layout, 0, 3, 3), (Rgb8{half, half, half}));
    EXPECT_EQ(BinPixel(picture, layout, 1, 4, 4), (Rgb8{eighth, eighth, eighth}));
    EXPECT_EQ(BinPixel(picture, layout, 0, 4, 4), kBlack);
    EXPECT_EQ(layout.bar_width, 0);  // no bar on the linear scale
    // Automatic exposure: the brightest of two bins (the 99.5th percentile) is white.
    options.exposure = 0.0;
    const image::ByteImage automatic = RenderSlicePicture(t, 0, options);
    EXPECT_EQ(BinPixel(automatic, layout, 0, 3, 3), (Rgb8{255, 255, 255}));
    const int quarter = spectral::SrgbEncode8(0.25);
    EXPECT_EQ(BinPixel(automatic, layout, 1, 4, 4), (Rgb8{quarter, quarter, quarter}));
}

TEST(SlicePicture, LinearRgbOfASpectralTableGoesThroughTheColourMatrix) {
    BsdfTable t = EmptyTable({450.0, 550.0, 650.0});
    for (std::size_t w = 0; w < 3; ++w) SetBin(t, 0, 3, 3, 1.0, w);  // flat: white
    SetBin(t, 0, 4, 4, 1.0, 2);                                      // red end only
    SetBin(t, 0, 2, 4, 1.0, 0);                                      // blue end only
    SlicePictureOptions options;
    options.exposure = 1.0;
    const SlicePictureLayout layout = LayoutSlicePicture(t.grid, options);
    const image::ByteImage picture = RenderSlicePicture(t, 0, options);
    // A constant spectrum 1 under D65 is (1, 1, 1).
    EXPECT_EQ(BinPixel(picture, layout, 0, 3, 3), (Rgb8{255, 255, 255}));
    const Rgb8 red = BinPixel(picture, layout, 0, 4, 4);
    EXPECT_GT(red[0], red[1] + 50);
    EXPECT_GT(red[0], red[2] + 50);
    const Rgb8 blue = BinPixel(picture, layout, 0, 2, 4);
    EXPECT_GT(blue[2], blue[0] + 50);
    EXPECT_GT(blue[2], blue[1]);
    // The exact colour of the red bin: the matrix's third column.
    const spectral::SpectralColourMatrix m = spectral::SpectralToLinearSrgbMatrix(
        spectral::SpectralSampling::FromWavelengths({450.0, 550.0, 650.0}));
    const spectral::Srgb8 expected = spectral::LinearSrgbToSrgb8({m(0, 2), m(1, 2), m(2, 2)});
    EXPECT_EQ(red, (Rgb8{expected.r, expected.g, expected.b}));

    // On the log2 scale a flat spectrum 8 is log2 8 = 3, as for a grey table.
    BsdfTable flat = EmptyTable({450.0, 550.0, 650.0});
    for (std::size_t w = 0; w < 3; ++w) SetBin(flat, 0, 3, 3, 8.0, w);
    EXPECT_EQ(BinPixel(RenderSlicePicture(flat, 0, Log2()), LayoutSlicePicture(flat.grid, Log2()),
                       0, 3, 3),
              MapColour(0.65));
}

TEST(SlicePicture, TermAndNormalisationChooseTheValue) {
    BsdfTable t = EmptyTable();
    t.slices[0].direct[Bin(0, 3, 3)] = 8.0f;
    t.slices[0].indirect[Bin(0, 3, 3)] = 8.0f;
    t.slices[0].normalisation_factor = 0.5;
    SlicePictureOptions options = Log2();
    const SlicePictureLayout layout = LayoutSlicePicture(t.grid, options);
    // Total 16 · 0.5 = 8: log2 3.
    EXPECT_EQ(BinPixel(RenderSlicePicture(t, 0, options), layout, 0, 3, 3), MapColour(0.65));
    options.term = SlicePictureOptions::Term::kDirect;  // 8 · 0.5 = 4: log2 2
    EXPECT_EQ(BinPixel(RenderSlicePicture(t, 0, options), layout, 0, 3, 3), MapColour(0.6));
    options.apply_normalisation = false;  // 8: log2 3
    EXPECT_EQ(BinPixel(RenderSlicePicture(t, 0, options), layout, 0, 3, 3), MapColour(0.65));
    options.term = SlicePictureOptions::Term::kIndirect;
    options.log2_min = 0.0;
    options.log2_max = 4.0;  // log2 8 = 3: t = 0.75
    EXPECT_EQ(BinPixel(RenderSlicePicture(t, 0, options), layout, 0, 3, 3), MapColour(0.75));
}

TEST(SlicePicture, RejectsBadArguments) {
    const BsdfTable t = EmptyTable();
    EXPECT_THROW(RenderSlicePicture(t, 1), InvalidArgument);
    SlicePictureOptions options;
    options.exposure = -1.0;
    EXPECT_THROW(RenderSlicePicture(t, 0, options), InvalidArgument);
    options = Log2();
    options.log2_min = 5.0;
    options.log2_max = 5.0;
    EXPECT_THROW(RenderSlicePicture(t, 0, options), InvalidArgument);
    options = SlicePictureOptions{};
    options.pixels_per_bin = -2;
    EXPECT_THROW(RenderSlicePicture(t, 0, options), InvalidArgument);
    BsdfTable broken = t;
    broken.slices[0].direct.clear();
    EXPECT_THROW(RenderSlicePicture(broken, 0), InvalidArgument);
}

TEST(SlicePicture, CanBeWrittenAsPng) {
    BsdfTable t = EmptyTable();
    SetBin(t, 0, 3, 4, 8.0);
    const std::string path = ::testing::TempDir() + "bsdf_slice_picture_test.png";
    image::WriteImage(path, RenderSlicePicture(t, 0, Log2()));
    const image::FloatImage back = image::ReadImage(path);
    EXPECT_EQ(back.width(), LayoutSlicePicture(t.grid, Log2()).width);
    std::remove(path.c_str());
}

}  // namespace
}  // namespace microscatter::bsdf
