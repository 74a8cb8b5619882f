// Mesh file formats: own readers and writers, no CGAL here. On the 2048 x 2048
// grid (8.4 M triangles), on the shared 2-core development machine under the
// same load, CGAL 5.5's CGAL::IO::read_polygon_soup took 15 s (binary PLY) and
// 30-38 s (OBJ, OFF, binary STL) of wall time; these readers take 2-15 s of
// wall time there, 0.7 s (binary PLY) to 5.4 s (binary STL: 25 M corners
// welded) of CPU time. Numbers: tests/bench/microgeom_io_benchmark.cpp.
// Validation and repair live in validate.cpp.
#include "microscatter/microgeom/io.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "microscatter/core/error.h"
#include "microscatter/core/files.h"

namespace microscatter::microgeom {

namespace {

constexpr std::uint32_t kNoIndex = 0xffffffffu;

// ---------------------------------------------------------------------------
// Files

// The whole file, memory-mapped read-only (and pre-faulted: page faults one
// by one cost more than the parsing on a large mesh); IoError naming the
// path if it cannot be opened, DataError if it is empty.
class MappedFile {
  public:
    explicit MappedFile(const std::string& path) {
        std::error_code ec;
        if (std::filesystem::is_directory(path, ec)) {
            throw IoError(fmt::format("{}: is a directory, expected a mesh file", path));
        }
        const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0) {
            throw IoError(
                fmt::format("{}: cannot open for reading ({})", path, std::strerror(errno)));
        }
        struct stat st {};
        if (::fstat(fd, &st) != 0) {
            const int err = errno;
            ::close(fd);
            throw IoError(fmt::format("{}: cannot read ({})", path, std::strerror(err)));
        }
        size_ = static_cast<std::size_t>(st.st_size);
        if (size_ == 0) {
            ::close(fd);
            throw DataError(fmt::format("{}: file is empty", path));
        }
        void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
        const int err = errno;
        ::close(fd);
        if (p == MAP_FAILED) {
            throw IoError(fmt::format("{}: cannot read ({})", path, std::strerror(err)));
        }
        data_ = static_cast<const char*>(p);
    }
    ~MappedFile() { ::munmap(const_cast<char*>(data_), size_); }
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;
    std::string_view view() const { return {data_, size_}; }

  private:
    const char* data_ = nullptr;
    std::size_t size_ = 0;
};

// Buffered writer to a temporary file; IoError naming the final path on any
// short write (disk full, file size limit).
class Writer {
  public:
    Writer(std::string temp_path, std::string final_path)
        : temp_path_(std::move(temp_path)), final_path_(std::move(final_path)) {
        file_ = std::fopen(temp_path_.c_str(), "wb");
        if (file_ == nullptr) {
            throw IoError(fmt::format("{}: cannot open {} for writing ({})", final_path_,
                                      temp_path_, std::strerror(errno)));
        }
    }
    ~Writer() {
        if (file_ != nullptr) std::fclose(file_);
    }
    Writer(const Writer&) = delete;
    Writer& operator=(const Writer&) = delete;

    fmt::memory_buffer& buffer() { return buffer_; }
    void Bytes(const void* data, std::size_t n) {
        const char* p = static_cast<const char*>(data);
        buffer_.append(p, p + n);
        MaybeFlush();
    }
    template <typename T>
    void Pod(const T& value) {
        Bytes(&value, sizeof(T));
    }
    void MaybeFlush() {
        if (buffer_.size() >= kFlushBytes) Flush();
    }
    void Flush() {
        if (buffer_.size() == 0) return;
        if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) Fail();
        buffer_.clear();
    }
    void Close() {
        Flush();
        const int rc = std::fclose(file_);
        file_ = nullptr;
        if (rc != 0) Fail();
    }

  private:
    [[noreturn]] void Fail() {
        throw IoError(fmt::format("{}: write failed ({})", final_path_, std::strerror(errno)));
    }
    static constexpr std::size_t kFlushBytes = std::size_t{1} << 22;
    std::string temp_path_, final_path_;
    std::FILE* file_ = nullptr;
    fmt::memory_buffer buffer_;
};

// ---------------------------------------------------------------------------
// Text scanning

// Lines of a text buffer, with 1-based numbers for messages; '\r' stripped.
class LineReader {
  public:
    LineReader(std::string_view text, std::size_t offset = 0) : text_(text), pos_(offset) {}
    bool Next(std::string_view& line) {
        if (pos_ >= text_.size()) return false;
        const char* begin = text_.data() + pos_;
        const void* nl = std::memchr(begin, '\n', text_.size() - pos_);
        const std::size_t len = nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - begin)
                                   : text_.size() - pos_;
        pos_ += len + 1;
        ++line_number_;
        line = std::string_view(begin, len);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        return true;
    }
    std::size_t line_number() const { return line_number_; }
    std::size_t offset() const { return pos_; }

  private:
    std::string_view text_;
    std::size_t pos_;
    std::size_t line_number_ = 0;
};

inline bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Whitespace-separated tokens of one line.
class Tokens {
  public:
    explicit Tokens(std::string_view line) : line_(line) {}
    bool Next(std::string_view& token) {
        while (pos_ < line_.size() && IsSpace(line_[pos_])) ++pos_;
        if (pos_ >= line_.size()) return false;
        const std::size_t start = pos_;
        while (pos_ < line_.size() && !IsSpace(line_[pos_])) ++pos_;
        token = line_.substr(start, pos_ - start);
        return true;
    }
    std::string_view Rest() const {
        std::size_t p = pos_;
        while (p < line_.size() && IsSpace(line_[p])) ++p;
        return line_.substr(p);
    }

  private:
    std::string_view line_;
    std::size_t pos_ = 0;
};

template <typename T>
bool ParseNumber(std::string_view token, T& value) {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    const char* end = token.data() + token.size();
    const auto result = std::from_chars(token.data(), end, value);
    return result.ec == std::errc() && result.ptr == end;
}

bool EqualsIgnoreCase(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (std::tolower(static_cast<unsigned char>(a[i])) !=
            std::tolower(static_cast<unsigned char>(b[i]))) {
            return false;
        }
    }
    return true;
}

// Float as the shortest decimal that reads back as the same float (fmt's
// Dragonbox): exact round trips with at most max_digits10 significant digits.
void AppendFloat(fmt::memory_buffer& out, float value) {
    fmt::format_to(fmt::appender(out), "{}", value);
}

// "x y z", each coordinate as AppendFloat writes it.
void AppendVec3(fmt::memory_buffer& out, const Vec3f& v) {
    AppendFloat(out, v.x);
    out.push_back(' ');
    AppendFloat(out, v.y);
    out.push_back(' ');
    AppendFloat(out, v.z);
}

// ---------------------------------------------------------------------------
// Metadata comments: "microscatter tiling min_x min_y max_x max_y periodic|open"
// and "microscatter normals none|face|angle-weighted".

struct Metadata {
    std::optional<Tiling> tiling;
    std::optional<NormalKind> normal_kind;
};

// `text` is a comment's content (without "#" or "comment").
void ParseMetadataComment(std::string_view text, Metadata& meta) {
    Tokens tokens(text);
    std::string_view word;
    if (!tokens.Next(word) || word != "microscatter") return;
    if (!tokens.Next(word)) return;
    if (word == "tiling") {
        Tiling tiling;
        std::string_view a, b, c, d, kind;
        if (tokens.Next(a) && tokens.Next(b) && tokens.Next(c) && tokens.Next(d) &&
            tokens.Next(kind) && ParseNumber(a, tiling.tile.min_x) &&
            ParseNumber(b, tiling.tile.min_y) && ParseNumber(c, tiling.tile.max_x) &&
            ParseNumber(d, tiling.tile.max_y) && (kind == "periodic" || kind == "open")) {
            tiling.periodic = kind == "periodic";
            meta.tiling = tiling;
        }
    } else if (word == "normals") {
        std::string_view kind;
        if (!tokens.Next(kind)) return;
        if (kind == "none") meta.normal_kind = NormalKind::kNone;
        if (kind == "face") meta.normal_kind = NormalKind::kFace;
        if (kind == "angle-weighted") meta.normal_kind = NormalKind::kAngleWeighted;
    }
}

std::vector<std::string> MetadataComments(const Mesh& mesh, bool with_normals) {
    const Box2& t = mesh.tiling.tile;
    std::vector<std::string> lines;
    lines.push_back(fmt::format("microscatter tiling {} {} {} {} {}", t.min_x, t.min_y, t.max_x,
                                t.max_y, mesh.tiling.periodic ? "periodic" : "open"));
    const NormalKind kind = !with_normals && mesh.normal_kind == NormalKind::kAngleWeighted
                                ? NormalKind::kNone
                                : mesh.normal_kind;
    lines.push_back(fmt::format("microscatter normals {}", kind == NormalKind::kFace ? "face"
                                                           : kind == NormalKind::kAngleWeighted
                                                               ? "angle-weighted"
                                                               : "none"));
    return lines;
}

// The tiling and normal kind from the metadata comments read (a file without
// a tiling comment gets its lateral extent, not periodic); `report` records
// whether there was one.
void ApplyMetadata(const Metadata& meta, Mesh& mesh, ReadReport& report) {
    report.tiling_recorded = meta.tiling.has_value();
    if (meta.tiling) {
        mesh.tiling = *meta.tiling;
    } else {
        // A file from elsewhere: its lateral extent, not periodic.
        const Box3 box = Bounds(mesh);
        mesh.tiling.tile = {box.min.x, box.min.y, box.max.x, box.max.y};
        mesh.tiling.periodic = false;
    }
    if (!mesh.normals.empty()) {
        mesh.normal_kind = NormalKind::kAngleWeighted;
    } else if (meta.normal_kind == NormalKind::kFace) {
        mesh.normal_kind = NormalKind::kFace;
    } else {
        mesh.normal_kind = NormalKind::kNone;
    }
}

// ---------------------------------------------------------------------------
// Polygon triangulation

struct V3d {
    double x, y, z;
};
V3d ToD(const Vec3f& p) { return {p.x, p.y, p.z}; }
V3d Sub(V3d a, V3d b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3d Cross(V3d a, V3d b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
double Dot(V3d a, V3d b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// Triangulates polygons as they are read (or, when a PLY file lists faces
// before vertices, once the vertices are known), and counts what it did.
class PolygonSink {
  public:
    PolygonSink(Mesh& mesh) : mesh_(mesh) {}

    // `where()` names the polygon in messages (line or element); called only
    // on errors, so that the hot path formats nothing.
    template <typename Where>
    void Add(const std::uint32_t* indices, std::size_t n, std::size_t vertex_count,
             const std::string& file, const Where& where) {
        if (n < 3) {
            throw DataError(fmt::format("{}: {}: a face needs at least 3 vertices, this one has {}",
                                        file, where(), n));
        }
        for (std::size_t k = 0; k < n; ++k) {
            if (indices[k] >= vertex_count) {
                throw DataError(
                    fmt::format("{}: {}: vertex index {} out of range (the file has {} vertices{})",
                                file, where(), indices[k] + (one_based_ ? 1 : 0), vertex_count,
                                one_based_ ? ", indices start at 1" : ""));
            }
        }
        if (n == 3) {
            mesh_.triangles.push_back({indices[0], indices[1], indices[2]});
            return;
        }
        if (n == 4) {
            ++quads_;
        } else {
            ++polygons_;
        }
        if (defer_) {
            pending_offsets_.push_back(pending_.size());
            pending_.insert(pending_.end(), indices, indices + n);
            return;
        }
        Triangulate(indices, n);
    }
    void set_one_based(bool one_based) { one_based_ = one_based; }
    void set_defer(bool defer) { defer_ = defer; }
    void Finish() {
        pending_offsets_.push_back(pending_.size());
        for (std::size_t i = 0; i + 1 < pending_offsets_.size(); ++i) {
            Triangulate(pending_.data() + pending_offsets_[i],
                        pending_offsets_[i + 1] - pending_offsets_[i]);
        }
        pending_.clear();
        pending_offsets_.clear();
    }
    void Note(std::vector<std::string>& notes) const {
        if (quads_ + polygons_ == 0) return;
        notes.push_back(fmt::format(
            "triangulated {} quads (shorter diagonal) and {} larger polygons (ear clipping)",
            quads_, polygons_));
    }

  private:
    V3d P(std::uint32_t i) const { return ToD(mesh_.positions[i]); }

    // Newell's normal of the polygon: its area vector, robust for non-planar
    // and non-convex polygons.
    V3d Newell(const std::uint32_t* v, std::size_t n) const {
        V3d normal{0, 0, 0};
        for (std::size_t k = 0; k < n; ++k) {
            const V3d a = P(v[k]), b = P(v[(k + 1) % n]);
            normal.x += (a.y - b.y) * (a.z + b.z);
            normal.y += (a.z - b.z) * (a.x + b.x);
            normal.z += (a.x - b.x) * (a.y + b.y);
        }
        return normal;
    }

    void Triangulate(const std::uint32_t* v, std::size_t n) {
        const V3d normal = Newell(v, n);
        if (n == 4) {
            // Diagonal 0-2 gives (0,1,2),(0,2,3); diagonal 1-3 gives (0,1,3),(1,2,3).
            auto faces_up = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
                return Dot(Cross(Sub(P(b), P(a)), Sub(P(c), P(a))), normal) > 0.0;
            };
            const bool ok02 = faces_up(v[0], v[1], v[2]) && faces_up(v[0], v[2], v[3]);
            const bool ok13 = faces_up(v[0], v[1], v[3]) && faces_up(v[1], v[2], v[3]);
            const V3d d02 = Sub(P(v[2]), P(v[0])), d13 = Sub(P(v[3]), P(v[1]));
            const bool use13 = ok13 && (!ok02 || Dot(d13, d13) < Dot(d02, d02));
            if (use13) {
                mesh_.triangles.push_back({v[0], v[1], v[3]});
                mesh_.triangles.push_back({v[1], v[2], v[3]});
            } else {
                mesh_.triangles.push_back({v[0], v[1], v[2]});
                mesh_.triangles.push_back({v[0], v[2], v[3]});
            }
            return;
        }
        // Ear clipping in the plane of the Newell normal: drop its largest
        // component, and swap the two kept axes if that component is negative
        // so that the polygon stays counter-clockwise in 2D.
        const double ax = std::abs(normal.x), ay = std::abs(normal.y), az = std::abs(normal.z);
        int drop = 2;
        if (ax >= ay && ax >= az) {
            drop = 0;
        } else if (ay >= az) {
            drop = 1;
        }
        const double sign = drop == 0 ? normal.x : drop == 1 ? normal.y : normal.z;
        std::vector<std::array<double, 2>> q(n);
        for (std::size_t k = 0; k < n; ++k) {
            const V3d p = P(v[k]);
            std::array<double, 2> uv = drop == 0   ? std::array<double, 2>{p.y, p.z}
                                       : drop == 1 ? std::array<double, 2>{p.z, p.x}
                                                   : std::array<double, 2>{p.x, p.y};
            if (sign < 0) std::swap(uv[0], uv[1]);
            q[k] = uv;
        }
        auto cross2 = [&](std::size_t a, std::size_t b, std::size_t c) {
            return (q[b][0] - q[a][0]) * (q[c][1] - q[a][1]) -
                   (q[b][1] - q[a][1]) * (q[c][0] - q[a][0]);
        };
        std::vector<std::size_t> ring(n);
        for (std::size_t k = 0; k < n; ++k) ring[k] = k;
        while (ring.size() > 3) {
            bool clipped = false;
            const std::size_t m = ring.size();
            for (std::size_t i = 0; i < m && !clipped; ++i) {
                const std::size_t a = ring[(i + m - 1) % m], b = ring[i], c = ring[(i + 1) % m];
                if (cross2(a, b, c) <= 0.0) continue;  // reflex or flat corner
                bool empty = true;
                for (std::size_t j = 0; j < m && empty; ++j) {
                    const std::size_t p = ring[j];
                    if (p == a || p == b || p == c) continue;
                    if (cross2(a, b, p) >= 0.0 && cross2(b, c, p) >= 0.0 &&
                        cross2(c, a, p) >= 0.0) {
                        empty = false;
                    }
                }
                if (!empty) continue;
                mesh_.triangles.push_back({v[a], v[b], v[c]});
                ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(i));
                clipped = true;
            }
            if (!clipped) break;  // degenerate (collinear or self-intersecting): fan the rest
        }
        for (std::size_t k = 1; k + 1 < ring.size(); ++k) {
            mesh_.triangles.push_back({v[ring[0]], v[ring[k]], v[ring[k + 1]]});
        }
    }

    Mesh& mesh_;
    bool one_based_ = false;
    bool defer_ = false;
    std::size_t quads_ = 0, polygons_ = 0;
    std::vector<std::uint32_t> pending_;
    std::vector<std::size_t> pending_offsets_;
};

[[noreturn]] void LineError(const std::string& path, std::size_t line, const std::string& what) {
    throw DataError(fmt::format("{}:{}: {}", path, line, what));
}

void RequireTriangles(const Mesh& mesh, const std::string& path) {
    if (mesh.triangles.empty()) {
        throw DataError(fmt::format("{}: no faces ({} vertices): a mesh needs triangles", path,
                                    mesh.positions.size()));
    }
}

// ---------------------------------------------------------------------------
// OBJ

Mesh ReadObj(const std::string& path, std::string_view text, const ReadOptions& options,
             ReadReport& report) {
    std::vector<std::string>& notes = report.notes;
    Mesh mesh;
    Metadata meta;
    PolygonSink sink(mesh);
    sink.set_one_based(true);
    std::vector<Vec3f> vn;
    std::vector<std::uint32_t> vertex_normal;  // per vertex: index into vn, or kNoIndex
    bool normals_conflict = false, normals_missing = false, any_normal = false;
    std::uint32_t conflict_vertex = 0;
    std::size_t skipped = 0, skipped_elements = 0;
    std::vector<std::uint32_t> poly, poly_normals;
    LineReader lines(text);
    std::string_view line;

    auto resolve = [&](std::string_view token, std::size_t count, const char* what) {
        long long i = 0;
        if (!ParseNumber(token, i) || i == 0) {
            LineError(path, lines.line_number(),
                      fmt::format("bad {} index '{}' (OBJ indices start at 1, negative ones count "
                                  "back from the last)",
                                  what, token));
        }
        const long long resolved = i > 0 ? i - 1 : static_cast<long long>(count) + i;
        if (resolved < 0 || resolved >= static_cast<long long>(count)) {
            LineError(path, lines.line_number(),
                      fmt::format("{} index {} out of range ({} defined so far)", what, i, count));
        }
        return static_cast<std::uint32_t>(resolved);
    };

    while (lines.Next(line)) {
        Tokens tokens(line);
        std::string_view key;
        if (!tokens.Next(key)) continue;
        if (key[0] == '#') {
            ParseMetadataComment(line.substr(line.find('#') + 1), meta);
            continue;
        }
        if (key == "v" || key == "vn") {
            float xyz[3];
            for (float& c : xyz) {
                std::string_view t;
                if (!tokens.Next(t) || !ParseNumber(t, c)) {
                    LineError(path, lines.line_number(),
                              fmt::format("'{}' needs three numbers: '{}'", key, line));
                }
            }
            if (key == "v") {
                mesh.positions.push_back({xyz[0], xyz[1], xyz[2]});
            } else {
                vn.push_back({xyz[0], xyz[1], xyz[2]});
            }
        } else if (key == "f") {
            poly.clear();
            poly_normals.clear();
            std::string_view t;
            while (tokens.Next(t)) {
                const std::size_t s1 = t.find('/');
                poly.push_back(resolve(t.substr(0, s1), mesh.positions.size(), "vertex"));
                std::uint32_t n = kNoIndex;
                if (s1 != std::string_view::npos) {
                    const std::size_t s2 = t.find('/', s1 + 1);
                    if (s2 != std::string_view::npos && s2 + 1 < t.size()) {
                        n = resolve(t.substr(s2 + 1), vn.size(), "normal");
                    }
                }
                poly_normals.push_back(n);
            }
            if (options.normals) {
                vertex_normal.resize(mesh.positions.size(), kNoIndex);
                for (std::size_t k = 0; k < poly.size(); ++k) {
                    const std::uint32_t n = poly_normals[k];
                    if (n == kNoIndex) {
                        normals_missing = true;
                        continue;
                    }
                    any_normal = true;
                    std::uint32_t& slot = vertex_normal[poly[k]];
                    if (slot == kNoIndex) {
                        slot = n;
                    } else if (slot != n && !normals_conflict) {
                        const Vec3f a = vn[slot], b = vn[n];
                        if (a.x != b.x || a.y != b.y || a.z != b.z) {
                            normals_conflict = true;
                            conflict_vertex = poly[k];
                        }
                    }
                }
            }
            sink.Add(poly.data(), poly.size(), mesh.positions.size(), path,
                     [&] { return fmt::format("line {}", lines.line_number()); });
        } else if (key == "l" || key == "p" || key == "curv" || key == "surf") {
            ++skipped_elements;
        } else if (key == "vt" || key == "vp" || key == "o" || key == "g" || key == "s" ||
                   key == "usemtl" || key == "mtllib") {
            // texture coordinates, names, groups and materials: not geometry
        } else {
            ++skipped;
        }
    }
    sink.Note(notes);
    if (skipped_elements > 0) {
        notes.push_back(
            fmt::format("skipped {} point, line, curve or surface statements", skipped_elements));
    }
    if (skipped > 0) notes.push_back(fmt::format("skipped {} unknown statements", skipped));
    if (any_normal) {
        if (normals_conflict) {
            notes.push_back(fmt::format(
                "dropped the normals: vertex {} has different normals at different corners "
                "(per-vertex normals need one each)",
                conflict_vertex + 1));
        } else if (normals_missing ||
                   std::count(vertex_normal.begin(), vertex_normal.end(), kNoIndex) > 0 ||
                   vertex_normal.size() < mesh.positions.size()) {
            notes.push_back("dropped the normals: some vertices have none");
        } else {
            mesh.normals.resize(mesh.positions.size());
            for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
                mesh.normals[v] = vn[vertex_normal[v]];
            }
        }
    }
    ApplyMetadata(meta, mesh, report);
    return mesh;
}

void WriteObj(Writer& out, const Mesh& mesh, bool normals) {
    fmt::memory_buffer& b = out.buffer();
    fmt::format_to(fmt::appender(b), "# microscatter mesh: {} vertices, {} triangles{}\n",
                   mesh.positions.size(), mesh.triangles.size(),
                   mesh.source.empty() ? "" : ", from " + mesh.source);
    for (const std::string& c : MetadataComments(mesh, normals)) {
        fmt::format_to(fmt::appender(b), "# {}\n", c);
    }
    auto vec = [&](const char* key, const Vec3f& p) {
        b.append(std::string_view(key));
        b.push_back(' ');
        AppendVec3(b, p);
        b.push_back('\n');
        out.MaybeFlush();
    };
    for (const Vec3f& p : mesh.positions) vec("v", p);
    if (normals) {
        for (const Vec3f& n : mesh.normals) vec("vn", n);
    }
    for (const Triangle& t : mesh.triangles) {
        if (normals) {
            fmt::format_to(fmt::appender(b), "f {0}//{0} {1}//{1} {2}//{2}\n", t[0] + 1, t[1] + 1,
                           t[2] + 1);
        } else {
            fmt::format_to(fmt::appender(b), "f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
        }
        out.MaybeFlush();
    }
}

// ---------------------------------------------------------------------------
// OFF

// The body OFF and ASCII PLY share: a line "x y z [nx ny nz]" per vertex,
// then "3 a b c" per triangle (0-based indices).
void AppendTextBody(Writer& out, const Mesh& mesh, bool normals) {
    fmt::memory_buffer& b = out.buffer();
    for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
        AppendVec3(b, mesh.positions[v]);
        if (normals) {
            b.push_back(' ');
            AppendVec3(b, mesh.normals[v]);
        }
        b.push_back('\n');
        out.MaybeFlush();
    }
    for (const Triangle& t : mesh.triangles) {
        fmt::format_to(fmt::appender(b), "3 {} {} {}\n", t[0], t[1], t[2]);
        out.MaybeFlush();
    }
}

Mesh ReadOff(const std::string& path, std::string_view text, const ReadOptions& options,
             ReadReport& report) {
    std::vector<std::string>& notes = report.notes;
    Mesh mesh;
    Metadata meta;
    PolygonSink sink(mesh);
    LineReader lines(text);
    std::string_view line;
    // Next line with content; '#' starts a comment (metadata comments kept).
    auto next_content = [&](std::string_view& out) {
        while (lines.Next(out)) {
            const std::size_t hash = out.find('#');
            if (hash != std::string_view::npos) {
                ParseMetadataComment(out.substr(hash + 1), meta);
                out = out.substr(0, hash);
            }
            Tokens t(out);
            std::string_view first;
            if (t.Next(first)) return true;
        }
        return false;
    };
    if (!next_content(line)) throw DataError(fmt::format("{}: no OFF header", path));
    Tokens header(line);
    std::string_view key;
    header.Next(key);
    const bool has_normals = key == "NOFF" || key == "CNOFF" || key == "NCOFF";
    if (key != "OFF" && key != "COFF" && !has_normals) {
        LineError(path, lines.line_number(),
                  fmt::format("expected the OFF header (OFF, COFF, NOFF), found '{}'", key));
    }
    std::string_view rest = header.Rest();
    if (rest.rfind("BINARY", 0) == 0) {
        LineError(path, lines.line_number(), "binary OFF is not supported; write it as text OFF");
    }
    if (Tokens(rest).Rest().empty()) {
        if (!next_content(line)) throw DataError(fmt::format("{}: no OFF counts line", path));
        rest = line;
    }
    std::size_t nv = 0, nf = 0;
    {
        Tokens counts(rest);
        std::string_view a, b;
        if (!counts.Next(a) || !counts.Next(b) || !ParseNumber(a, nv) || !ParseNumber(b, nf)) {
            LineError(
                path, lines.line_number(),
                fmt::format("expected 'vertex_count face_count [edge_count]', found '{}'", rest));
        }
    }
    if (nv > 0xfffffff0u)
        LineError(path, lines.line_number(), "too many vertices for uint32 indices");
    mesh.positions.reserve(nv);
    if (has_normals && options.normals) mesh.normals.reserve(nv);
    for (std::size_t v = 0; v < nv; ++v) {
        if (!next_content(line)) {
            throw DataError(fmt::format("{}: truncated: {} of {} vertices", path, v, nv));
        }
        Tokens t(line);
        float c[6];
        const int need = has_normals ? 6 : 3;
        for (int k = 0; k < need; ++k) {
            std::string_view tok;
            if (!t.Next(tok) || !ParseNumber(tok, c[k])) {
                LineError(path, lines.line_number(),
                          fmt::format("vertex {} needs {} numbers: '{}'", v, need, line));
            }
        }
        mesh.positions.push_back({c[0], c[1], c[2]});
        if (has_normals && options.normals) mesh.normals.push_back({c[3], c[4], c[5]});
    }
    std::vector<std::uint32_t> poly;
    for (std::size_t f = 0; f < nf; ++f) {
        if (!next_content(line)) {
            throw DataError(fmt::format("{}: truncated: {} of {} faces", path, f, nf));
        }
        Tokens t(line);
        std::string_view tok;
        std::size_t n = 0;
        if (!t.Next(tok) || !ParseNumber(tok, n)) {
            LineError(path, lines.line_number(),
                      fmt::format("face {}: bad vertex count '{}'", f, tok));
        }
        poly.resize(n);
        for (std::size_t k = 0; k < n; ++k) {
            if (!t.Next(tok) || !ParseNumber(tok, poly[k])) {
                LineError(path, lines.line_number(),
                          fmt::format("face {}: expected {} vertex indices: '{}'", f, n, line));
            }
        }
        sink.Add(poly.data(), n, nv, path,
                 [&] { return fmt::format("line {} (face {})", lines.line_number(), f); });
    }
    sink.Note(notes);
    ApplyMetadata(meta, mesh, report);
    return mesh;
}

void WriteOff(Writer& out, const Mesh& mesh, bool normals) {
    fmt::memory_buffer& b = out.buffer();
    fmt::format_to(fmt::appender(b), "{}\n# microscatter mesh{}\n", normals ? "NOFF" : "OFF",
                   mesh.source.empty() ? "" : ", from " + mesh.source);
    for (const std::string& c : MetadataComments(mesh, normals)) {
        fmt::format_to(fmt::appender(b), "# {}\n", c);
    }
    fmt::format_to(fmt::appender(b), "{} {} 0\n", mesh.positions.size(), mesh.triangles.size());
    AppendTextBody(out, mesh, normals);
}

// ---------------------------------------------------------------------------
// PLY

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::optional<PlyType> ParsePlyType(std::string_view s) {
    if (s == "char" || s == "int8") return PlyType::kInt8;
    if (s == "uchar" || s == "uint8") return PlyType::kUint8;
    if (s == "short" || s == "int16") return PlyType::kInt16;
    if (s == "ushort" || s == "uint16") return PlyType::kUint16;
    if (s == "int" || s == "int32") return PlyType::kInt32;
    if (s == "uint" || s == "uint32") return PlyType::kUint32;
    if (s == "float" || s == "float32") return PlyType::kFloat32;
    if (s == "double" || s == "float64") return PlyType::kFloat64;
    return std::nullopt;
}

std::size_t PlyTypeSize(PlyType t) {
    switch (t) {
        case PlyType::kInt8:
        case PlyType::kUint8:
            return 1;
        case PlyType::kInt16:
        case PlyType::kUint16:
            return 2;
        case PlyType::kInt32:
        case PlyType::kUint32:
        case PlyType::kFloat32:
            return 4;
        case PlyType::kFloat64:
            return 8;
    }
    return 0;
}

bool PlyTypeIsInteger(PlyType t) { return t != PlyType::kFloat32 && t != PlyType::kFloat64; }

struct PlyProperty {
    std::string name;
    PlyType type = PlyType::kFloat32;  // the item type for lists
    bool is_list = false;
    PlyType count_type = PlyType::kUint8;
};

struct PlyElement {
    std::string name;
    std::size_t count = 0;
    std::vector<PlyProperty> properties;
};

enum class PlyEncoding { kAscii, kBinaryLittle, kBinaryBig };

constexpr bool kHostLittleEndian = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;

// A binary value in the host's byte order.
double DecodeNative(PlyType type, const char* p) {
    auto get = [p](auto value) {
        std::memcpy(&value, p, sizeof(value));
        return static_cast<double>(value);
    };
    switch (type) {
        case PlyType::kInt8:
            return get(std::int8_t{});
        case PlyType::kUint8:
            return get(std::uint8_t{});
        case PlyType::kInt16:
            return get(std::int16_t{});
        case PlyType::kUint16:
            return get(std::uint16_t{});
        case PlyType::kInt32:
            return get(std::int32_t{});
        case PlyType::kUint32:
            return get(std::uint32_t{});
        case PlyType::kFloat32:
            return get(float{});
        case PlyType::kFloat64:
            return get(double{});
    }
    return 0.0;
}

// Reads PLY values either from binary data or from whitespace-separated text.
class PlyValueReader {
  public:
    PlyValueReader(const std::string& path, std::string_view data, std::size_t offset,
                   PlyEncoding encoding, std::size_t header_lines)
        : path_(path), data_(data), pos_(offset), encoding_(encoding), line_(header_lines + 1) {}

    // Numbers read as double (exact for every PLY type but 64-bit floats,
    // which are what they are). Float properties are read as float in text.
    template <typename Where>
    double Read(PlyType type, const Where& where) {
        if (encoding_ == PlyEncoding::kAscii) return ReadText(type, where);
        const std::size_t size = PlyTypeSize(type);
        if (pos_ + size > data_.size()) {
            throw DataError(fmt::format("{}: truncated at {} (byte {} of {})", path_, where(), pos_,
                                        data_.size()));
        }
        char bytes[8];
        std::memcpy(bytes, data_.data() + pos_, size);
        pos_ += size;
        if ((encoding_ == PlyEncoding::kBinaryLittle) != kHostLittleEndian) {
            std::reverse(bytes, bytes + size);
        }
        return DecodeNative(type, bytes);
    }
    std::size_t line() const { return line_; }
    bool ascii() const { return encoding_ == PlyEncoding::kAscii; }
    std::size_t offset() const { return pos_; }
    void set_offset(std::size_t pos) { pos_ = pos; }

  private:
    template <typename Where>
    double ReadText(PlyType type, const Where& where) {
        while (pos_ < data_.size() && (IsSpace(data_[pos_]) || data_[pos_] == '\n')) {
            if (data_[pos_] == '\n') ++line_;
            ++pos_;
        }
        if (pos_ >= data_.size()) {
            throw DataError(
                fmt::format("{}: truncated at {} (end of file at line {})", path_, where(), line_));
        }
        const std::size_t start = pos_;
        while (pos_ < data_.size() && !IsSpace(data_[pos_]) && data_[pos_] != '\n') ++pos_;
        const std::string_view token = data_.substr(start, pos_ - start);
        bool ok = false;
        double value = 0.0;
        if (type == PlyType::kFloat32) {
            float f = 0.0f;
            ok = ParseNumber(token, f);
            value = f;
        } else if (type == PlyType::kFloat64) {
            ok = ParseNumber(token, value);
        } else {
            long long i = 0;
            ok = ParseNumber(token, i);
            value = static_cast<double>(i);
        }
        if (!ok) {
            throw DataError(
                fmt::format("{}:{}: {}: '{}' is not a valid number", path_, line_, where(), token));
        }
        return value;
    }

    const std::string& path_;
    std::string_view data_;
    std::size_t pos_;
    PlyEncoding encoding_;
    std::size_t line_;
};

Mesh ReadPly(const std::string& path, std::string_view data, const ReadOptions& options,
             ReadReport& report) {
    std::vector<std::string>& notes = report.notes;
    Mesh mesh;
    Metadata meta;
    LineReader lines(data);
    std::string_view line;
    if (!lines.Next(line) || line != "ply") {
        throw DataError(fmt::format("{}: not a PLY file (the first line must be 'ply')", path));
    }
    std::optional<PlyEncoding> encoding;
    std::vector<PlyElement> elements;
    bool end_header = false;
    while (lines.Next(line)) {
        Tokens t(line);
        std::string_view key;
        if (!t.Next(key)) continue;
        if (key == "end_header") {
            end_header = true;
            break;
        }
        if (key == "comment" || key == "obj_info") {
            ParseMetadataComment(t.Rest(), meta);
        } else if (key == "format") {
            std::string_view f;
            t.Next(f);
            if (f == "ascii") {
                encoding = PlyEncoding::kAscii;
            } else if (f == "binary_little_endian") {
                encoding = PlyEncoding::kBinaryLittle;
            } else if (f == "binary_big_endian") {
                encoding = PlyEncoding::kBinaryBig;
            } else {
                LineError(path, lines.line_number(),
                          fmt::format("unknown PLY format '{}' (ascii, binary_little_endian, "
                                      "binary_big_endian)",
                                      f));
            }
        } else if (key == "element") {
            std::string_view name, count;
            PlyElement e;
            if (!t.Next(name) || !t.Next(count) || !ParseNumber(count, e.count)) {
                LineError(path, lines.line_number(), fmt::format("bad element line '{}'", line));
            }
            e.name = std::string(name);
            elements.push_back(std::move(e));
        } else if (key == "property") {
            if (elements.empty()) {
                LineError(path, lines.line_number(), "property before any element");
            }
            PlyProperty p;
            std::string_view a, b, c, name;
            t.Next(a);
            std::optional<PlyType> type;
            if (a == "list") {
                t.Next(b);
                t.Next(c);
                const auto count_type = ParsePlyType(b);
                type = ParsePlyType(c);
                if (!count_type || !PlyTypeIsInteger(*count_type) || !type) {
                    LineError(path, lines.line_number(),
                              fmt::format("bad list property '{}'", line));
                }
                p.is_list = true;
                p.count_type = *count_type;
            } else {
                type = ParsePlyType(a);
                if (!type) {
                    LineError(path, lines.line_number(),
                              fmt::format("unknown property type '{}'", a));
                }
            }
            if (!t.Next(name)) LineError(path, lines.line_number(), "property without a name");
            p.type = *type;
            p.name = std::string(name);
            elements.back().properties.push_back(std::move(p));
        } else {
            LineError(path, lines.line_number(), fmt::format("unknown PLY header line '{}'", line));
        }
    }
    if (!end_header) throw DataError(fmt::format("{}: PLY header without end_header", path));
    if (!encoding) throw DataError(fmt::format("{}: PLY header without a format line", path));

    const auto vertex_it = std::find_if(elements.begin(), elements.end(),
                                        [](const PlyElement& e) { return e.name == "vertex"; });
    if (vertex_it == elements.end()) {
        throw DataError(fmt::format("{}: no 'element vertex' in the PLY header", path));
    }
    const std::size_t nv = vertex_it->count;
    if (nv > 0xfffffff0u) throw DataError(fmt::format("{}: too many vertices ({})", path, nv));
    int slot_of[6] = {-1, -1, -1, -1, -1, -1};  // x y z nx ny nz -> property index
    const char* slot_names[6] = {"x", "y", "z", "nx", "ny", "nz"};
    for (std::size_t i = 0; i < vertex_it->properties.size(); ++i) {
        for (int s = 0; s < 6; ++s) {
            if (vertex_it->properties[i].name == slot_names[s] &&
                !vertex_it->properties[i].is_list) {
                slot_of[s] = static_cast<int>(i);
            }
        }
    }
    if (slot_of[0] < 0 || slot_of[1] < 0 || slot_of[2] < 0) {
        throw DataError(fmt::format("{}: the vertex element needs properties x, y and z", path));
    }
    const bool has_normals = slot_of[3] >= 0 && slot_of[4] >= 0 && slot_of[5] >= 0;
    const bool read_normals = has_normals && options.normals;

    PolygonSink sink(mesh);
    bool vertices_read = false;
    const bool native_binary = *encoding != PlyEncoding::kAscii &&
                               (*encoding == PlyEncoding::kBinaryLittle) == kHostLittleEndian;
    PlyValueReader reader(path, data, lines.offset(), *encoding, lines.line_number());
    std::vector<std::uint32_t> poly;
    std::vector<int> property_slot(vertex_it->properties.size(), -1);
    for (int s = 0; s < 6; ++s) {
        if (slot_of[s] >= 0) property_slot[static_cast<std::size_t>(slot_of[s])] = s;
    }
    std::size_t skipped_faces_properties = 0;
    bool face_seen = false;
    for (const PlyElement& e : elements) {
        const bool is_vertex = &e == &*vertex_it;
        const bool is_face = e.name == "face" && !face_seen;
        int index_property = -1;
        if (is_face) {
            face_seen = true;
            for (std::size_t i = 0; i < e.properties.size(); ++i) {
                const PlyProperty& p = e.properties[i];
                if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) {
                    index_property = static_cast<int>(i);
                }
            }
            if (index_property < 0) {
                throw DataError(
                    fmt::format("{}: the face element needs a list property vertex_indices", path));
            }
            if (e.properties[static_cast<std::size_t>(index_property)].type == PlyType::kFloat32 ||
                e.properties[static_cast<std::size_t>(index_property)].type == PlyType::kFloat64) {
                throw DataError(fmt::format("{}: face vertex indices must be integers", path));
            }
            skipped_faces_properties = e.properties.size() - 1;
            sink.set_defer(!vertices_read);
            mesh.triangles.reserve(e.count);
        }
        if (is_vertex) {
            mesh.positions.resize(nv);
            if (read_normals) mesh.normals.resize(nv);
        }
        // Fast paths for binary files in the host's byte order: fixed-size
        // vertex records, and faces that are only an index list (what this
        // library and most tools write). Same results as the generic loop.
        if (native_binary && is_vertex &&
            std::none_of(e.properties.begin(), e.properties.end(),
                         [](const PlyProperty& p) { return p.is_list; })) {
            std::size_t stride = 0;
            std::vector<std::size_t> offset(e.properties.size());
            for (std::size_t pi = 0; pi < e.properties.size(); ++pi) {
                offset[pi] = stride;
                stride += PlyTypeSize(e.properties[pi].type);
            }
            const std::size_t start = reader.offset();
            if (start + e.count * stride > data.size()) {
                throw DataError(fmt::format(
                    "{}: truncated in the vertex element: {} vertices need {} bytes, {} left", path,
                    e.count, e.count * stride, data.size() - start));
            }
            float* slot_ptr[6] = {};
            for (int slot = 0; slot < 6; ++slot) {
                if (slot_of[slot] < 0 || (slot >= 3 && !read_normals)) continue;
                Vec3f* base = slot < 3 ? mesh.positions.data() : mesh.normals.data();
                slot_ptr[slot] = &base->x + (slot % 3);
            }
            for (int slot = 0; slot < 6; ++slot) {
                if (slot_ptr[slot] == nullptr) continue;
                const auto pi = static_cast<std::size_t>(slot_of[slot]);
                const PlyType type = e.properties[pi].type;
                const char* src = data.data() + start + offset[pi];
                float* dst = slot_ptr[slot];
                for (std::size_t k = 0; k < e.count; ++k, src += stride, dst += 3) {
                    if (type == PlyType::kFloat32) {
                        std::memcpy(dst, src, 4);
                    } else {
                        *dst = static_cast<float>(DecodeNative(type, src));
                    }
                }
            }
            reader.set_offset(start + e.count * stride);
            vertices_read = true;
            continue;
        }
        if (native_binary && is_face && e.properties.size() == 1 &&
            PlyTypeSize(e.properties[0].count_type) == 1 &&
            PlyTypeSize(e.properties[0].type) == 4) {
            const bool is_signed = e.properties[0].type == PlyType::kInt32;
            const bool signed_count = e.properties[0].count_type == PlyType::kInt8;
            const char* p = data.data() + reader.offset();
            const char* const end = data.data() + data.size();
            for (std::size_t k = 0; k < e.count; ++k) {
                auto truncated = [&] {
                    return DataError(fmt::format("{}: truncated at face {} (byte {} of {})", path,
                                                 k, p - data.data(), data.size()));
                };
                if (p >= end) throw truncated();
                const int n = signed_count ? static_cast<int>(static_cast<signed char>(*p))
                                           : static_cast<int>(static_cast<unsigned char>(*p));
                ++p;
                if (n < 0) {
                    throw DataError(fmt::format("{}: face {}: bad list length {}", path, k, n));
                }
                if (end - p < 4 * n) throw truncated();
                poly.resize(static_cast<std::size_t>(n));
                std::memcpy(poly.data(), p, 4 * static_cast<std::size_t>(n));
                p += 4 * n;
                if (is_signed) {
                    for (std::uint32_t v : poly) {
                        if (static_cast<std::int32_t>(v) < 0) {
                            throw DataError(fmt::format("{}: face {}: vertex index {} out of range",
                                                        path, k, static_cast<std::int32_t>(v)));
                        }
                    }
                }
                sink.Add(poly.data(), poly.size(), nv, path,
                         [&] { return fmt::format("face {}", k); });
            }
            reader.set_offset(static_cast<std::size_t>(p - data.data()));
            continue;
        }
        for (std::size_t k = 0; k < e.count; ++k) {
            for (std::size_t pi = 0; pi < e.properties.size(); ++pi) {
                const PlyProperty& p = e.properties[pi];
                // Messages are formatted only on the error paths.
                auto where_text = [&]() {
                    return fmt::format("{} {} property {}", e.name, k, p.name);
                };
                if (p.is_list) {
                    const double count = reader.Read(p.count_type, where_text);
                    if (count < 0 || count > 1e6) {
                        throw DataError(
                            fmt::format("{}: {}: bad list length {}", path, where_text(), count));
                    }
                    const std::size_t n = static_cast<std::size_t>(count);
                    const bool indices = is_face && static_cast<int>(pi) == index_property;
                    if (indices) poly.resize(n);
                    for (std::size_t j = 0; j < n; ++j) {
                        const double value = reader.Read(p.type, where_text);
                        if (indices) {
                            if (value < 0 || value >= 4294967295.0) {
                                throw DataError(fmt::format(
                                    "{}: face {}: vertex index {} out of range (the file has {} "
                                    "vertices)",
                                    path, k, value, nv));
                            }
                            poly[j] = static_cast<std::uint32_t>(value);
                        }
                    }
                    if (indices) {
                        sink.Add(poly.data(), n, nv, path, [&] {
                            return reader.ascii()
                                       ? fmt::format("line {} (face {})", reader.line(), k)
                                       : fmt::format("face {}", k);
                        });
                    }
                } else {
                    const double value = reader.Read(p.type, where_text);
                    if (is_vertex) {
                        const int s = property_slot[pi];
                        const float f = static_cast<float>(value);
                        switch (s) {
                            case 0:
                                mesh.positions[k].x = f;
                                break;
                            case 1:
                                mesh.positions[k].y = f;
                                break;
                            case 2:
                                mesh.positions[k].z = f;
                                break;
                            case 3:
                                if (read_normals) mesh.normals[k].x = f;
                                break;
                            case 4:
                                if (read_normals) mesh.normals[k].y = f;
                                break;
                            case 5:
                                if (read_normals) mesh.normals[k].z = f;
                                break;
                            default:
                                break;
                        }
                    }
                }
            }
        }
        if (is_vertex) vertices_read = true;
    }
    sink.Finish();
    sink.Note(notes);
    if (skipped_faces_properties > 0) {
        notes.push_back(fmt::format("ignored {} extra face properties", skipped_faces_properties));
    }
    ApplyMetadata(meta, mesh, report);
    return mesh;
}

void WritePly(Writer& out, const Mesh& mesh, bool normals, bool binary) {
    fmt::memory_buffer& b = out.buffer();
    fmt::format_to(fmt::appender(b), "ply\nformat {} 1.0\ncomment microscatter mesh{}\n",
                   binary ? "binary_little_endian" : "ascii",
                   mesh.source.empty() ? "" : ", from " + mesh.source);
    for (const std::string& c : MetadataComments(mesh, normals)) {
        fmt::format_to(fmt::appender(b), "comment {}\n", c);
    }
    fmt::format_to(fmt::appender(b),
                   "element vertex {}\nproperty float x\nproperty float y\nproperty float z\n",
                   mesh.positions.size());
    if (normals)
        b.append(std::string_view("property float nx\nproperty float ny\nproperty float nz\n"));
    fmt::format_to(fmt::appender(b),
                   "element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
                   mesh.triangles.size());
    if (!binary) {
        AppendTextBody(out, mesh, normals);
        return;
    }
    // Binary little endian: packed records, built in blocks.
    auto put32 = [](unsigned char* dst, const void* src) {
        std::memcpy(dst, src, 4);
        if (!kHostLittleEndian) std::reverse(dst, dst + 4);
    };
    constexpr std::size_t kBlock = 1 << 16;
    std::vector<unsigned char> block;
    const std::size_t vertex_bytes = normals ? 24 : 12;
    for (std::size_t start = 0; start < mesh.positions.size(); start += kBlock) {
        const std::size_t end = std::min(mesh.positions.size(), start + kBlock);
        block.resize((end - start) * vertex_bytes);
        unsigned char* d = block.data();
        for (std::size_t v = start; v < end; ++v) {
            const Vec3f& p = mesh.positions[v];
            put32(d, &p.x);
            put32(d + 4, &p.y);
            put32(d + 8, &p.z);
            if (normals) {
                const Vec3f& n = mesh.normals[v];
                put32(d + 12, &n.x);
                put32(d + 16, &n.y);
                put32(d + 20, &n.z);
            }
            d += vertex_bytes;
        }
        out.Bytes(block.data(), block.size());
    }
    for (std::size_t start = 0; start < mesh.triangles.size(); start += kBlock) {
        const std::size_t end = std::min(mesh.triangles.size(), start + kBlock);
        block.resize((end - start) * 13);
        unsigned char* d = block.data();
        for (std::size_t f = start; f < end; ++f) {
            d[0] = 3;
            put32(d + 1, &mesh.triangles[f][0]);
            put32(d + 5, &mesh.triangles[f][1]);
            put32(d + 9, &mesh.triangles[f][2]);
            d += 13;
        }
        out.Bytes(block.data(), block.size());
    }
}

// ---------------------------------------------------------------------------
// STL

// Welds STL corners with bit-identical coordinates (+0 and -0 taken as equal)
// into shared vertices: an open-addressing hash table over the float bits.
class CornerWelder {
  public:
    explicit CornerWelder(Mesh& mesh, std::size_t expected_corners) : mesh_(mesh) {
        std::size_t capacity = 16;
        while (capacity < 2 * expected_corners) capacity *= 2;
        table_.assign(capacity, kNoIndex);
    }
    std::uint32_t Add(Vec3f p) {
        if (p.x == 0.0f) p.x = 0.0f;  // -0 -> +0
        if (p.y == 0.0f) p.y = 0.0f;
        if (p.z == 0.0f) p.z = 0.0f;
        std::uint32_t bits[3];
        std::memcpy(bits, &p, 12);
        std::uint64_t h = bits[0] * 0x9E3779B97F4A7C15ull;
        h ^= (h >> 29) + bits[1] * 0xBF58476D1CE4E5B9ull;
        h ^= (h >> 31) + bits[2] * 0x94D049BB133111EBull;
        h ^= h >> 32;
        std::size_t slot = static_cast<std::size_t>(h) & (table_.size() - 1);
        while (true) {
            const std::uint32_t idx = table_[slot];
            if (idx == kNoIndex) break;
            if (std::memcmp(&mesh_.positions[idx], &p, 12) == 0) return idx;
            slot = (slot + 1) & (table_.size() - 1);
        }
        const auto idx = static_cast<std::uint32_t>(mesh_.positions.size());
        mesh_.positions.push_back(p);
        table_[slot] = idx;
        if (2 * mesh_.positions.size() > table_.size()) Grow();
        return idx;
    }

  private:
    void Grow() {
        std::vector<std::uint32_t> old;
        old.swap(table_);
        table_.assign(old.size() * 2, kNoIndex);
        // Re-insert by recomputing from positions (rare: only when the guess was low).
        std::vector<Vec3f> positions;
        positions.swap(mesh_.positions);
        for (const Vec3f& p : positions) Add(p);
    }
    Mesh& mesh_;
    std::vector<std::uint32_t> table_;
};

Mesh ReadStl(const std::string& path, std::string_view data, ReadReport& report) {
    std::vector<std::string>& notes = report.notes;
    Mesh mesh;
    // Binary if the size matches the triangle count in the header, whatever
    // the first bytes say (many binary files begin with "solid").
    bool binary = false;
    std::uint32_t count = 0;
    if (data.size() >= 84) {
        std::memcpy(&count, data.data() + 80, 4);
        if (!kHostLittleEndian) count = __builtin_bswap32(count);
        binary = 84 + 50 * static_cast<std::uint64_t>(count) == data.size();
    }
    std::size_t p0 = 0;
    while (p0 < data.size() && std::isspace(static_cast<unsigned char>(data[p0]))) ++p0;
    const bool starts_solid = data.substr(p0, 5) == "solid";
    if (!binary && !starts_solid) {
        if (data.size() < 84) {
            throw DataError(
                fmt::format("{}: not an STL file ({} bytes: too short for binary STL, "
                            "and it does not begin with 'solid')",
                            path, data.size()));
        }
        throw DataError(fmt::format(
            "{}: truncated or malformed binary STL: the header announces {} triangles ({} bytes), "
            "the file has {} bytes",
            path, count, 84 + 50 * static_cast<std::uint64_t>(count), data.size()));
    }
    std::size_t corners = 0;
    if (binary) {
        CornerWelder welder(mesh, 3 * std::size_t{count} / 2 + 16);
        mesh.triangles.reserve(count);
        const char* d = data.data() + 84;
        for (std::uint32_t f = 0; f < count; ++f, d += 50) {
            float v[9];
            std::memcpy(v, d + 12, 36);
            if (!kHostLittleEndian) {
                for (float& x : v) {
                    std::uint32_t u;
                    std::memcpy(&u, &x, 4);
                    u = __builtin_bswap32(u);
                    std::memcpy(&x, &u, 4);
                }
            }
            mesh.triangles.push_back({welder.Add({v[0], v[1], v[2]}),
                                      welder.Add({v[3], v[4], v[5]}),
                                      welder.Add({v[6], v[7], v[8]})});
        }
        corners = 3 * std::size_t{count};
    } else {
        CornerWelder welder(mesh, data.size() / 60 + 16);
        PolygonSink sink(mesh);
        LineReader lines(data);
        std::string_view line;
        std::vector<std::uint32_t> loop;
        bool in_loop = false;
        std::size_t loop_line = 0;
        while (lines.Next(line)) {
            Tokens t(line);
            std::string_view key;
            if (!t.Next(key)) continue;
            if (key == "vertex") {
                if (!in_loop) LineError(path, lines.line_number(), "'vertex' outside 'outer loop'");
                float c[3];
                for (float& x : c) {
                    std::string_view tok;
                    if (!t.Next(tok) || !ParseNumber(tok, x)) {
                        LineError(path, lines.line_number(),
                                  fmt::format("'vertex' needs three numbers: '{}'", line));
                    }
                }
                loop.push_back(welder.Add({c[0], c[1], c[2]}));
                ++corners;
            } else if (key == "outer") {
                in_loop = true;
                loop.clear();
                loop_line = lines.line_number();
            } else if (key == "endloop") {
                if (!in_loop)
                    LineError(path, lines.line_number(), "'endloop' without 'outer loop'");
                in_loop = false;
                sink.Add(loop.data(), loop.size(), mesh.positions.size(), path,
                         [&] { return fmt::format("line {}", loop_line); });
            } else if (key == "solid" || key == "endsolid" || key == "facet" || key == "endfacet") {
                // structure; facet normals are recomputed from the corners
            } else {
                LineError(path, lines.line_number(),
                          fmt::format("unexpected '{}' in ASCII STL", key));
            }
        }
        if (in_loop) throw DataError(fmt::format("{}: truncated: 'outer loop' not closed", path));
        sink.Note(notes);
    }
    if (!mesh.triangles.empty()) {
        notes.push_back(fmt::format("{} STL: welded {} corners into {} shared vertices",
                                    binary ? "binary" : "ASCII", corners, mesh.positions.size()));
    }
    ApplyMetadata(Metadata{}, mesh, report);  // STL holds no comments: tiling not recorded
    return mesh;
}

Vec3f FaceNormal(const Mesh& mesh, const Triangle& t) {
    const V3d a = ToD(mesh.positions[t[0]]), b = ToD(mesh.positions[t[1]]),
              c = ToD(mesh.positions[t[2]]);
    const V3d n = Cross(Sub(b, a), Sub(c, a));
    const double len = std::sqrt(Dot(n, n));
    if (!(len > 0.0)) return {0.0f, 0.0f, 0.0f};
    return {static_cast<float>(n.x / len), static_cast<float>(n.y / len),
            static_cast<float>(n.z / len)};
}

void WriteStl(Writer& out, const Mesh& mesh, bool binary) {
    if (binary) {
        char header[80] = {};
        const std::string text =
            fmt::format("microscatter binary STL, {} triangles", mesh.triangles.size());
        std::memcpy(header, text.data(), std::min(text.size(), sizeof(header)));
        out.Bytes(header, sizeof(header));
        if (mesh.triangles.size() > 0xffffffffu) {
            throw InvalidArgument(
                fmt::format("{}: too many triangles for binary STL", mesh.source));
        }
        std::uint32_t count = static_cast<std::uint32_t>(mesh.triangles.size());
        if (!kHostLittleEndian) count = __builtin_bswap32(count);
        out.Pod(count);
        unsigned char record[50];
        for (const Triangle& t : mesh.triangles) {
            const Vec3f n = FaceNormal(mesh, t);
            std::memcpy(record, &n, 12);
            std::memcpy(record + 12, &mesh.positions[t[0]], 12);
            std::memcpy(record + 24, &mesh.positions[t[1]], 12);
            std::memcpy(record + 36, &mesh.positions[t[2]], 12);
            record[48] = record[49] = 0;
            if (!kHostLittleEndian) {
                for (int k = 0; k < 12; ++k) std::reverse(record + 4 * k, record + 4 * k + 4);
            }
            out.Bytes(record, sizeof(record));
        }
        return;
    }
    fmt::memory_buffer& b = out.buffer();
    b.append(std::string_view("solid microscatter\n"));
    auto vec = [&](const Vec3f& p) {
        AppendFloat(b, p.x);
        b.push_back(' ');
        AppendFloat(b, p.y);
        b.push_back(' ');
        AppendFloat(b, p.z);
        b.push_back('\n');
    };
    for (const Triangle& t : mesh.triangles) {
        b.append(std::string_view("facet normal "));
        vec(FaceNormal(mesh, t));
        b.append(std::string_view("outer loop\n"));
        for (std::uint32_t v : t) {
            b.append(std::string_view("vertex "));
            vec(mesh.positions[v]);
        }
        b.append(std::string_view("endloop\nendfacet\n"));
        out.MaybeFlush();
    }
    b.append(std::string_view("endsolid microscatter\n"));
}

}  // namespace

// ---------------------------------------------------------------------------

MeshFormat MeshFormatFromPath(const std::string& path) {
    const std::string ext = std::filesystem::path(path).extension().string();
    if (EqualsIgnoreCase(ext, ".obj")) return MeshFormat::kObj;
    if (EqualsIgnoreCase(ext, ".ply")) return MeshFormat::kPly;
    if (EqualsIgnoreCase(ext, ".stl")) return MeshFormat::kStl;
    if (EqualsIgnoreCase(ext, ".off")) return MeshFormat::kOff;
    throw InvalidArgument(
        fmt::format("{}: unknown mesh format '{}' (allowed extensions: .obj, .ply, .stl, .off)",
                    path, ext.empty() ? "(no extension)" : ext));
}

std::string_view MeshFormatName(MeshFormat format) {
    switch (format) {
        case MeshFormat::kObj:
            return "OBJ";
        case MeshFormat::kPly:
            return "PLY";
        case MeshFormat::kStl:
            return "STL";
        case MeshFormat::kOff:
            return "OFF";
    }
    return "?";
}

Mesh ReadMesh(const std::string& path, const ReadOptions& options, ReadReport* report) {
    const MeshFormat format = MeshFormatFromPath(path);
    ReadReport local;
    ReadReport& r = report ? *report : local;
    r = ReadReport{};
    r.format = format;
    Mesh mesh;
    {
        const MappedFile file(path);
        const std::string_view data = file.view();
        switch (format) {
            case MeshFormat::kObj:
                mesh = ReadObj(path, data, options, r);
                break;
            case MeshFormat::kPly:
                mesh = ReadPly(path, data, options, r);
                break;
            case MeshFormat::kStl:
                mesh = ReadStl(path, data, r);
                break;
            case MeshFormat::kOff:
                mesh = ReadOff(path, data, options, r);
                break;
        }
    }
    mesh.source = path;
    RequireTriangles(mesh, path);
    if (!options.normals) {
        mesh.normals.clear();
        if (mesh.normal_kind == NormalKind::kAngleWeighted) mesh.normal_kind = NormalKind::kNone;
    }
    if (options.repair) {
        r.repair = Repair(mesh);
        r.repaired = true;
        RequireTriangles(mesh, path);
    }
    if (options.validate || options.repair) {
        r.validation = Validate(mesh);
        if (r.validation.has_errors()) {
            throw DataError(fmt::format("{}: the mesh cannot be used as it is{}:\n{}", path,
                                        options.repair
                                            ? " even after repair"
                                            : " (read it with repair, --repair, to fix it)",
                                        r.validation.Summary()));
        }
    }
    return mesh;
}

void WriteMesh(const std::string& path, const Mesh& mesh, const WriteOptions& options) {
    const MeshFormat format = MeshFormatFromPath(path);
    CheckIndices(mesh);
    const bool normals = options.normals && !mesh.normals.empty();
    AtomicOutput output(path);
    {
        Writer out(output.temp_path(), path);
        switch (format) {
            case MeshFormat::kObj:
                WriteObj(out, mesh, normals);
                break;
            case MeshFormat::kPly:
                WritePly(out, mesh, normals, options.binary);
                break;
            case MeshFormat::kStl:
                WriteStl(out, mesh, options.binary);
                break;
            case MeshFormat::kOff:
                WriteOff(out, mesh, normals);
                break;
        }
        out.Close();
    }
    output.Commit();
}

}  // namespace microscatter::microgeom
