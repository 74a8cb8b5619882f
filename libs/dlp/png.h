// PRIVATE header (libs/dlp): PNG encoding to memory (layers go into zip
// archives and are encoded in parallel) and decoding of 8-bit PNGs (reading
// archives back). Only what layer images and thumbnails need: 8-bit gray,
// RGB or RGBA, not interlaced.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace microscatter::dlp::detail {

// Encodes width × height pixels of `channels` (1 gray, 3 RGB) 8-bit samples;
// `row(j, bytes)` fills row j's width·channels bytes. zlib at `level`
// (1 fastest) with its run-length strategy, which suits layer images (long
// runs of 0 and 255) and is several times faster than the default.
std::string EncodePng(int width, int height, int channels,
                      const std::function<void(int, std::uint8_t*)>& row, int level = 1);

// Encodes an 8-bit gray image whose rows are mostly long runs (layer
// images) without zlib's byte-by-byte search: the zlib stream is one deflate
// block with the fixed Huffman codes (RFC 1951 §3.2.6) holding each run as a
// literal and matches at distance 1, and the Adler-32 checksum is updated run
// by run in closed form; the cost is per run, not per byte. `row(j)` returns
// row j's width bytes, or nullptr for a row of zeros.
std::string EncodeRunsPng(int width, int height,
                          const std::function<const std::uint8_t*(int)>& row);

struct DecodedPng {
    int width = 0, height = 0, channels = 0;
    std::vector<std::uint8_t> pixels;  // row by row
};

// DataError naming `what` for anything but a well-formed 8-bit gray, gray +
// alpha, RGB or RGBA PNG without interlacing.
DecodedPng DecodePng(const std::string& data, const std::string& what);

}  // namespace microscatter::dlp::detail
