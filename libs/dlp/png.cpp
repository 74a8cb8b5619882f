// PNG encoding and decoding with zlib (png.h), after the PNG specification
// (ISO/IEC 15948): signature, IHDR, IDAT, IEND; CRC-32 over type and data.
#include "png.h"

#include <fmt/format.h>
#include <zlib.h>

#include <algorithm>
#include <cstring>

#include "microscatter/core/error.h"

namespace microscatter::dlp::detail {

namespace {

constexpr unsigned char kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};

void Put32(std::string& out, std::uint32_t v) {
    const char bytes[4] = {static_cast<char>(v >> 24), static_cast<char>(v >> 16),
                           static_cast<char>(v >> 8), static_cast<char>(v)};
    out.append(bytes, 4);
}

std::uint32_t Get32(const unsigned char* p) {
    return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
           p[3];
}

void Chunk(std::string& out, const char type[4], const std::string& data) {
    Put32(out, static_cast<std::uint32_t>(data.size()));
    const std::size_t start = out.size();
    out.append(type, 4);
    out += data;
    const auto crc = crc32(0, reinterpret_cast<const Bytef*>(out.data() + start),
                           static_cast<uInt>(out.size() - start));
    Put32(out, static_cast<std::uint32_t>(crc));
}

}  // namespace

std::string EncodePng(int width, int height, int channels,
                      const std::function<void(int, std::uint8_t*)>& row, int level) {
    const std::size_t stride = static_cast<std::size_t>(width) * channels;
    z_stream z{};
    if (deflateInit2(&z, level, Z_DEFLATED, 15, 8, Z_RLE) != Z_OK) {
        throw RuntimeFailure("zlib: deflateInit2 failed");
    }
    std::string idat;
    std::vector<std::uint8_t> line(stride + 1);
    std::vector<unsigned char> buffer(1 << 16);
    auto drain = [&](int flush) {
        do {
            z.next_out = buffer.data();
            z.avail_out = static_cast<uInt>(buffer.size());
            const int rc = deflate(&z, flush);
            if (rc == Z_STREAM_ERROR) {
                deflateEnd(&z);
                throw RuntimeFailure("zlib: deflate failed");
            }
            idat.append(reinterpret_cast<const char*>(buffer.data()), buffer.size() - z.avail_out);
        } while (z.avail_out == 0);
    };
    for (int j = 0; j < height; ++j) {
        line[0] = 0;  // filter type None
        row(j, line.data() + 1);
        z.next_in = line.data();
        z.avail_in = static_cast<uInt>(line.size());
        drain(Z_NO_FLUSH);
    }
    drain(Z_FINISH);
    deflateEnd(&z);

    std::string out(reinterpret_cast<const char*>(kSignature), 8);
    std::string ihdr;
    Put32(ihdr, static_cast<std::uint32_t>(width));
    Put32(ihdr, static_cast<std::uint32_t>(height));
    const char color_type = channels == 1 ? 0 : channels == 3 ? 2 : 6;
    ihdr += static_cast<char>(8);  // bit depth
    ihdr += color_type;
    ihdr.append(3, '\0');  // compression, filter, interlace
    Chunk(out, "IHDR", ihdr);
    Chunk(out, "IDAT", idat);
    Chunk(out, "IEND", {});
    return out;
}

namespace {

// Bits into a byte string, least significant first (RFC 1951 §3.1.1).
class BitWriter {
  public:
    explicit BitWriter(std::string& out) : out_(out) {}
    void Put(std::uint32_t bits, int count) {
        buffer_ |= std::uint64_t{bits} << filled_;
        filled_ += count;
        while (filled_ >= 8) {
            out_ += static_cast<char>(buffer_ & 0xff);
            buffer_ >>= 8;
            filled_ -= 8;
        }
    }
    // A Huffman code, which deflate stores most significant bit first.
    void PutCode(std::uint32_t code, int length) {
        std::uint32_t reversed = 0;
        for (int k = 0; k < length; ++k) reversed |= ((code >> k) & 1u) << (length - 1 - k);
        Put(reversed, length);
    }
    void Flush() {
        if (filled_ > 0) out_ += static_cast<char>(buffer_ & 0xff);
        buffer_ = 0;
        filled_ = 0;
    }

  private:
    std::string& out_;
    std::uint64_t buffer_ = 0;
    int filled_ = 0;
};

// The fixed literal/length code of symbol s (RFC 1951 §3.2.6).
void PutFixedSymbol(BitWriter& w, int s) {
    if (s < 144) {
        w.PutCode(0x30 + s, 8);
    } else if (s < 256) {
        w.PutCode(0x190 + (s - 144), 9);
    } else if (s < 280) {
        w.PutCode(s - 256, 7);
    } else {
        w.PutCode(0xc0 + (s - 280), 8);
    }
}

// A match of `length` (3..258) at distance 1 (RFC 1951 §3.2.5).
void PutMatch(BitWriter& w, int length) {
    static constexpr int kBase[29] = {3,  4,  5,  6,   7,   8,   9,   10,  11, 13,
                                      15, 17, 19, 23,  27,  31,  35,  43,  51, 59,
                                      67, 83, 99, 115, 131, 163, 195, 227, 258};
    static constexpr int kExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                       2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
    int code = 28;
    while (kBase[code] > length) --code;
    PutFixedSymbol(w, 257 + code);
    if (kExtra[code] > 0) w.Put(static_cast<std::uint32_t>(length - kBase[code]), kExtra[code]);
    w.PutCode(0, 5);  // distance code 0: distance 1, no extra bits
}

constexpr std::uint64_t kAdlerModulus = 65521;

}  // namespace

std::string EncodeRunsPng(int width, int height, const std::function<RowSpan(int)>& row) {
    std::string idat;
    idat += static_cast<char>(0x78);  // zlib: deflate, 32 KiB window
    idat += static_cast<char>(0x01);  // no dictionary, fastest; (0x7801 % 31 == 0)
    BitWriter bits(idat);
    bits.Put(1, 1);  // final block
    bits.Put(1, 2);  // fixed Huffman codes
    std::uint64_t s1 = 1, s2 = 0;
    int run_value = -1;
    std::uint64_t run_length = 0;
    auto emit = [&](int value, std::uint64_t n) {
        // Adler-32 of n copies of value: s2 gains n·s1 + value·n(n+1)/2.
        s2 = (s2 + (n % kAdlerModulus) * s1 +
              static_cast<std::uint64_t>(value) * ((n * (n + 1) / 2) % kAdlerModulus)) %
             kAdlerModulus;
        s1 = (s1 + static_cast<std::uint64_t>(value) * (n % kAdlerModulus)) % kAdlerModulus;
        PutFixedSymbol(bits, value);
        std::uint64_t rest = n - 1;
        while (rest >= 3) {
            const int length = static_cast<int>(std::min<std::uint64_t>(rest, 258));
            PutMatch(bits, length);
            rest -= static_cast<std::uint64_t>(length);
        }
        for (; rest > 0; --rest) PutFixedSymbol(bits, value);
    };
    auto add = [&](int value, std::uint64_t n) {
        if (n == 0) return;
        if (value == run_value) {
            run_length += n;
            return;
        }
        if (run_length > 0) emit(run_value, run_length);
        run_value = value;
        run_length = n;
    };
    for (int j = 0; j < height; ++j) {
        const RowSpan span = row(j);
        if (span.data == nullptr || span.length <= 0) {
            add(0, static_cast<std::uint64_t>(width) + 1);  // filter byte None and zeros
            continue;
        }
        add(0, 1 + static_cast<std::uint64_t>(span.x0));
        for (int i = 0; i < span.length;) {
            const int k = RunEnd(span.data, i, span.length);
            add(span.data[i], static_cast<std::uint64_t>(k - i));
            i = k;
        }
        add(0, static_cast<std::uint64_t>(width - span.x0 - span.length));
    }
    if (run_length > 0) emit(run_value, run_length);
    PutFixedSymbol(bits, 256);  // end of block
    bits.Flush();
    Put32(idat, static_cast<std::uint32_t>((s2 << 16) | s1));

    std::string out(reinterpret_cast<const char*>(kSignature), 8);
    std::string ihdr;
    Put32(ihdr, static_cast<std::uint32_t>(width));
    Put32(ihdr, static_cast<std::uint32_t>(height));
    ihdr += static_cast<char>(8);  // bit depth
    ihdr += static_cast<char>(0);  // gray
    ihdr.append(3, '\0');          // compression, filter, interlace
    Chunk(out, "IHDR", ihdr);
    Chunk(out, "IDAT", idat);
    Chunk(out, "IEND", {});
    return out;
}

DecodedPng DecodePng(const std::string& data, const std::string& what) {
    auto fail = [&](const std::string& why) {
        return DataError(fmt::format("{}: not a PNG this reader takes: {}", what, why));
    };
    const auto* p = reinterpret_cast<const unsigned char*>(data.data());
    const std::size_t n = data.size();
    if (n < 8 || std::memcmp(p, kSignature, 8) != 0) throw fail("no PNG signature");
    DecodedPng png;
    std::string idat;
    bool header = false, end = false;
    int color_type = 0;
    for (std::size_t at = 8; at + 12 <= n && !end;) {
        const std::uint32_t length = Get32(p + at);
        if (length > n - at - 12) throw fail("a chunk runs past the end of the file");
        const std::string type(reinterpret_cast<const char*>(p + at + 4), 4);
        const unsigned char* body = p + at + 8;
        const auto crc = crc32(0, p + at + 4, length + 4);
        if (crc != Get32(body + length)) throw fail(fmt::format("bad CRC in chunk {}", type));
        if (type == "IHDR") {
            if (length != 13) throw fail("IHDR is not 13 bytes");
            png.width = static_cast<int>(Get32(body));
            png.height = static_cast<int>(Get32(body + 4));
            color_type = body[9];
            if (body[8] != 8) throw fail(fmt::format("bit depth {} (only 8)", body[8]));
            if (body[12] != 0) throw fail("interlaced");
            switch (color_type) {
                case 0:
                    png.channels = 1;
                    break;
                case 2:
                    png.channels = 3;
                    break;
                case 4:
                    png.channels = 2;
                    break;
                case 6:
                    png.channels = 4;
                    break;
                default:
                    throw fail(fmt::format("colour type {} (palette?)", color_type));
            }
            if (png.width <= 0 || png.height <= 0 || png.width > 65535 || png.height > 65535) {
                throw fail(fmt::format("size {}×{}", png.width, png.height));
            }
            header = true;
        } else if (type == "IDAT") {
            idat.append(reinterpret_cast<const char*>(body), length);
        } else if (type == "IEND") {
            end = true;
        }
        at += 12 + length;
    }
    if (!header) throw fail("no IHDR");
    if (!end) throw fail("no IEND (truncated)");
    const std::size_t stride = static_cast<std::size_t>(png.width) * png.channels;
    std::vector<std::uint8_t> raw((stride + 1) * png.height);
    z_stream z{};
    if (inflateInit(&z) != Z_OK) throw RuntimeFailure("zlib: inflateInit failed");
    z.next_in = reinterpret_cast<Bytef*>(idat.data());
    z.avail_in = static_cast<uInt>(idat.size());
    z.next_out = raw.data();
    z.avail_out = static_cast<uInt>(raw.size());
    const int rc = inflate(&z, Z_FINISH);
    const bool complete = z.avail_out == 0;
    inflateEnd(&z);
    if (rc != Z_STREAM_END || !complete) throw fail("the image data is truncated or corrupt");
    // Undo the per-row filters (None, Sub, Up, Average, Paeth).
    png.pixels.resize(stride * png.height);
    const std::size_t bpp = static_cast<std::size_t>(png.channels);
    for (int j = 0; j < png.height; ++j) {
        const std::uint8_t filter = raw[j * (stride + 1)];
        const std::uint8_t* in = raw.data() + j * (stride + 1) + 1;
        std::uint8_t* out = png.pixels.data() + j * stride;
        const std::uint8_t* up = j > 0 ? out - stride : nullptr;
        for (std::size_t i = 0; i < stride; ++i) {
            const int a = i >= bpp ? out[i - bpp] : 0;
            const int b = up != nullptr ? up[i] : 0;
            const int c = (up != nullptr && i >= bpp) ? up[i - bpp] : 0;
            int predicted = 0;
            switch (filter) {
                case 0:
                    predicted = 0;
                    break;
                case 1:
                    predicted = a;
                    break;
                case 2:
                    predicted = b;
                    break;
                case 3:
                    predicted = (a + b) / 2;
                    break;
                case 4: {
                    const int pa = std::abs(b - c), pb = std::abs(a - c),
                              pc = std::abs(a + b - 2 * c);
                    predicted = (pa <= pb && pa <= pc) ? a : pb <= pc ? b : c;
                    break;
                }
                default:
                    throw fail(fmt::format("row {} has filter type {}", j, filter));
            }
            out[i] = static_cast<std::uint8_t>(in[i] + predicted);
        }
    }
    return png;
}

}  // namespace microscatter::dlp::detail
