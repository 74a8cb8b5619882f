// PRIVATE header (libs/dlp): the zip container of SL1 archives (PKWARE's
// APPNOTE: local headers, data, central directory, end record; no zip64, so
// at most 65535 entries and 4 GiB). Entries are stored (PNGs are compressed
// already) or deflated; CRC-32 and deflate from zlib.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace microscatter::dlp::detail {

class ZipWriter {
  public:
    // Writes to `path` (a temporary file: the caller renames it). IoError if it
    // cannot be created.
    explicit ZipWriter(const std::string& path);
    ~ZipWriter();
    ZipWriter(const ZipWriter&) = delete;
    ZipWriter& operator=(const ZipWriter&) = delete;

    void Add(const std::string& name, const std::string& data, bool deflate);
    // Writes the central directory and closes the file; IoError on failure.
    void Finish();

  private:
    struct Entry {
        std::string name;
        std::uint32_t crc, compressed, size, offset;
        std::uint16_t method;
    };
    void Write(const void* data, std::size_t size);
    std::string path_;
    std::FILE* file_ = nullptr;
    std::uint64_t offset_ = 0;
    std::uint16_t dos_time_ = 0, dos_date_ = 0;
    std::vector<Entry> entries_;
};

// A whole archive read into memory.
class ZipReader {
  public:
    // IoError if `path` cannot be read; DataError naming it for anything but
    // a zip of stored and deflated entries.
    explicit ZipReader(const std::string& path);
    const std::vector<std::string>& names() const { return names_; }
    bool contains(const std::string& name) const { return entries_.count(name) != 0; }
    // The entry's content, checked against its CRC; DataError if absent or bad.
    std::string Read(const std::string& name) const;

  private:
    struct Entry {
        std::uint32_t crc, compressed, size, local_offset;
        std::uint16_t method;
    };
    std::string path_;
    std::string data_;
    std::vector<std::string> names_;
    std::map<std::string, Entry> entries_;
};

}  // namespace microscatter::dlp::detail
