// The zip container (zip.h), after PKWARE's APPNOTE.TXT §4.3: every integer
// little-endian; version 2.0 (deflate); UTF-8 names (general purpose bit 11).
#include "zip.h"

#include <fmt/format.h>
#include <zlib.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <limits>

#include "microscatter/core/error.h"
#include "microscatter/core/files.h"

namespace microscatter::dlp::detail {

namespace {

constexpr std::uint32_t kLocalSignature = 0x04034b50;
constexpr std::uint32_t kCentralSignature = 0x02014b50;
constexpr std::uint32_t kEndSignature = 0x06054b50;
constexpr std::uint16_t kUtf8Names = 1u << 11;

void Le16(std::string& out, std::uint16_t v) {
    out += static_cast<char>(v & 0xff);
    out += static_cast<char>(v >> 8);
}

void Le32(std::string& out, std::uint32_t v) {
    for (int k = 0; k < 4; ++k) out += static_cast<char>((v >> (8 * k)) & 0xff);
}

std::uint16_t Get16(const std::string& s, std::size_t at) {
    return static_cast<std::uint16_t>(static_cast<unsigned char>(s[at]) |
                                      (static_cast<unsigned char>(s[at + 1]) << 8));
}

std::uint32_t Get32(const std::string& s, std::size_t at) {
    return std::uint32_t{Get16(s, at)} | (std::uint32_t{Get16(s, at + 2)} << 16);
}

std::string Deflate(const std::string& data) {
    z_stream z{};
    if (deflateInit2(&z, 6, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
        throw RuntimeFailure("zlib: deflateInit2 failed");
    }
    std::string out(deflateBound(&z, static_cast<uLong>(data.size())), '\0');
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
    z.avail_in = static_cast<uInt>(data.size());
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = static_cast<uInt>(out.size());
    const int rc = deflate(&z, Z_FINISH);
    out.resize(out.size() - z.avail_out);
    deflateEnd(&z);
    if (rc != Z_STREAM_END) throw RuntimeFailure("zlib: deflate failed");
    return out;
}

}  // namespace

ZipWriter::ZipWriter(const std::string& path) : path_(path) {
    file_ = std::fopen(path.c_str(), "wb");
    if (file_ == nullptr) {
        throw IoError(fmt::format("cannot create '{}': {}", path, std::strerror(errno)));
    }
    const std::time_t now = std::time(nullptr);
    std::tm t{};
    gmtime_r(&now, &t);
    dos_time_ = static_cast<std::uint16_t>((t.tm_hour << 11) | (t.tm_min << 5) | (t.tm_sec / 2));
    dos_date_ =
        static_cast<std::uint16_t>(((t.tm_year - 80) << 9) | ((t.tm_mon + 1) << 5) | t.tm_mday);
}

ZipWriter::~ZipWriter() {
    if (file_ != nullptr) std::fclose(file_);
}

void ZipWriter::Write(const void* data, std::size_t size) {
    if (std::fwrite(data, 1, size, file_) != size) {
        throw IoError(fmt::format("cannot write '{}': {}", path_, std::strerror(errno)));
    }
    offset_ += size;
}

void ZipWriter::Add(const std::string& name, const std::string& data, bool deflate) {
    if (entries_.size() >= 65535) {
        throw InvalidArgument(fmt::format("'{}': more than 65535 entries in one archive", path_));
    }
    const std::string packed = deflate ? Deflate(data) : std::string();
    const std::string& body = deflate ? packed : data;
    if (offset_ + body.size() + name.size() + 64 > std::numeric_limits<std::uint32_t>::max()) {
        throw InvalidArgument(fmt::format("'{}': the archive would exceed 4 GiB", path_));
    }
    Entry e{name,
            static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(data.data()),
                                             static_cast<uInt>(data.size()))),
            static_cast<std::uint32_t>(body.size()),
            static_cast<std::uint32_t>(data.size()),
            static_cast<std::uint32_t>(offset_),
            static_cast<std::uint16_t>(deflate ? 8 : 0)};
    std::string header;
    Le32(header, kLocalSignature);
    Le16(header, 20);  // version needed: 2.0
    Le16(header, kUtf8Names);
    Le16(header, e.method);
    Le16(header, dos_time_);
    Le16(header, dos_date_);
    Le32(header, e.crc);
    Le32(header, e.compressed);
    Le32(header, e.size);
    Le16(header, static_cast<std::uint16_t>(name.size()));
    Le16(header, 0);  // extra field length
    header += name;
    Write(header.data(), header.size());
    Write(body.data(), body.size());
    entries_.push_back(std::move(e));
}

void ZipWriter::Finish() {
    const std::uint64_t directory_offset = offset_;
    std::string directory;
    for (const Entry& e : entries_) {
        Le32(directory, kCentralSignature);
        Le16(directory, 20);  // made by: 2.0, MS-DOS attributes
        Le16(directory, 20);
        Le16(directory, kUtf8Names);
        Le16(directory, e.method);
        Le16(directory, dos_time_);
        Le16(directory, dos_date_);
        Le32(directory, e.crc);
        Le32(directory, e.compressed);
        Le32(directory, e.size);
        Le16(directory, static_cast<std::uint16_t>(e.name.size()));
        Le16(directory, 0);  // extra
        Le16(directory, 0);  // comment
        Le16(directory, 0);  // disk
        Le16(directory, 0);  // internal attributes
        Le32(directory, 0);  // external attributes
        Le32(directory, e.offset);
        directory += e.name;
    }
    std::string end;
    Le32(end, kEndSignature);
    Le16(end, 0);
    Le16(end, 0);
    Le16(end, static_cast<std::uint16_t>(entries_.size()));
    Le16(end, static_cast<std::uint16_t>(entries_.size()));
    Le32(end, static_cast<std::uint32_t>(directory.size()));
    Le32(end, static_cast<std::uint32_t>(directory_offset));
    Le16(end, 0);  // comment length
    Write(directory.data(), directory.size());
    Write(end.data(), end.size());
    std::FILE* f = file_;
    file_ = nullptr;
    if (std::fclose(f) != 0) {
        throw IoError(fmt::format("cannot write '{}': {}", path_, std::strerror(errno)));
    }
}

ZipReader::ZipReader(const std::string& path) : path_(path), data_(ReadFileToString(path)) {
    auto fail = [&](const std::string& why) {
        return DataError(fmt::format("'{}' is not a zip archive this reader takes: {}", path, why));
    };
    // The end record: the last signature within the final 64 KiB + 22 bytes.
    if (data_.size() < 22) throw fail("too short");
    std::size_t end = std::string::npos;
    const std::size_t lowest = data_.size() > 65557 ? data_.size() - 65557 : 0;
    for (std::size_t at = data_.size() - 22 + 1; at-- > lowest;) {
        if (Get32(data_, at) == kEndSignature) {
            end = at;
            break;
        }
    }
    if (end == std::string::npos) throw fail("no end-of-central-directory record");
    const std::size_t count = Get16(data_, end + 10);
    std::size_t at = Get32(data_, end + 16);
    for (std::size_t k = 0; k < count; ++k) {
        if (at + 46 > data_.size() || Get32(data_, at) != kCentralSignature) {
            throw fail(fmt::format("central directory entry {} is damaged", k));
        }
        Entry e{Get32(data_, at + 16), Get32(data_, at + 20), Get32(data_, at + 24),
                Get32(data_, at + 42), Get16(data_, at + 10)};
        const std::size_t name_length = Get16(data_, at + 28);
        const std::size_t skip = name_length + Get16(data_, at + 30) + Get16(data_, at + 32);
        if (at + 46 + skip > data_.size()) throw fail(fmt::format("entry {} is truncated", k));
        std::string name = data_.substr(at + 46, name_length);
        if (e.method != 0 && e.method != 8) {
            throw fail(fmt::format("'{}' uses compression method {} (only stored and deflate)",
                                   name, e.method));
        }
        names_.push_back(name);
        entries_[name] = e;
        at += 46 + skip;
    }
}

std::string ZipReader::Read(const std::string& name) const {
    const auto it = entries_.find(name);
    if (it == entries_.end()) {
        throw DataError(fmt::format("'{}' has no entry '{}'", path_, name));
    }
    const Entry& e = it->second;
    auto fail = [&](const std::string& why) {
        return DataError(fmt::format("'{}': entry '{}' {}", path_, name, why));
    };
    const std::size_t at = e.local_offset;
    if (at + 30 > data_.size() || Get32(data_, at) != kLocalSignature) {
        throw fail("has a damaged local header");
    }
    const std::size_t start = at + 30 + Get16(data_, at + 26) + Get16(data_, at + 28);
    if (start + e.compressed > data_.size()) throw fail("is truncated");
    std::string out;
    if (e.method == 0) {
        out = data_.substr(start, e.compressed);
    } else {
        out.assign(e.size, '\0');
        z_stream z{};
        if (inflateInit2(&z, -15) != Z_OK) throw RuntimeFailure("zlib: inflateInit2 failed");
        z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data_.data() + start));
        z.avail_in = e.compressed;
        z.next_out = reinterpret_cast<Bytef*>(out.data());
        z.avail_out = e.size;
        const int rc = inflate(&z, Z_FINISH);
        inflateEnd(&z);
        if (rc != Z_STREAM_END) throw fail("does not inflate");
    }
    const auto crc =
        crc32(0, reinterpret_cast<const Bytef*>(out.data()), static_cast<uInt>(out.size()));
    if (crc != e.crc || out.size() != e.size) throw fail("fails its CRC check");
    return out;
}

}  // namespace microscatter::dlp::detail
