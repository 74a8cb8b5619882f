// PRIVATE header (libs/dlp): PNG encoding to memory (layers go into zip
// archives and are encoded in parallel) and decoding of 8-bit PNGs (reading
// archives back). Only what layer images and thumbnails need: 8-bit gray,
// RGB or RGBA, not interlaced.
#pragma once

#include <cstdint>
#include <cstring>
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
// the part of row j that may be non-zero: `length` bytes at `data` for
// columns x0 .. x0 + length − 1, zeros elsewhere (data nullptr: all zeros).
struct RowSpan {
    const std::uint8_t* data = nullptr;
    int x0 = 0;
    int length = 0;
};
std::string EncodeRunsPng(int width, int height, const std::function<RowSpan(int)>& row);

// The end of the run of equal bytes that starts at p[i] (i < n): the first
// k > i with p[k] != p[i], or n. Compares 8 bytes at a time.
inline int RunEnd(const std::uint8_t* p, int i, int n) {
    const std::uint8_t v = p[i];
    const std::uint64_t pattern = 0x0101010101010101ULL * v;
    int k = i + 1;
    while (k + 8 <= n) {
        std::uint64_t word;
        std::memcpy(&word, p + k, 8);
        if (word != pattern) break;
        k += 8;
    }
    while (k < n && p[k] == v) ++k;
    return k;
}

struct DecodedPng {
    int width = 0, height = 0, channels = 0;
    std::vector<std::uint8_t> pixels;  // row by row
};

// DataError naming `what` for anything but a well-formed 8-bit gray, gray +
// alpha, RGB or RGBA PNG without interlacing.
DecodedPng DecodePng(const std::string& data, const std::string& what);

}  // namespace microscatter::dlp::detail
