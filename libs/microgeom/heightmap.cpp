// Heightmap files and heightmap meshes (thesis §3.3.1). Images are read and
// written through OpenImageIO directly (not microscatter::image) so that 8-
// and 16-bit codes are converted exactly and the pitch travels in the file.
#include "microscatter/microgeom/heightmap.h"

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iterator>
#include <limits>
#include <string>
#include <system_error>
#include <vector>

#include "huge_pages.h"
#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "microscatter/core/strings.h"

namespace microscatter::microgeom {

namespace {

constexpr std::string_view kMetadataTag = "microscatter-heightmap";

std::string Label(const std::string& source) { return source.empty() ? "heightmap" : source; }

bool IsTextExtension(const std::string& ext) {
    return ext == ".txt" || ext == ".asc" || ext == ".dat" || ext == ".csv";
}

std::string OiioMessage(std::string message) {
    while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) {
        message.pop_back();
    }
    std::replace(message.begin(), message.end(), '\n', ';');
    return message.empty() ? std::string("no details from OpenImageIO") : message;
}

// What WriteHeightmap records in a file; unset fields were not found.
struct StoredMetadata {
    std::optional<double> pitch_x_um, pitch_y_um, height_scale_um, offset_um;
};

std::string FormatMetadata(double pitch_x_um, double pitch_y_um, double height_scale_um,
                           double offset_um) {
    // fmt's "{}" prints the shortest decimal that reads back as the same double.
    return fmt::format("{} pitch_x_um={} pitch_y_um={} height_scale_um={} offset_um={}",
                       kMetadataTag, pitch_x_um, pitch_y_um, height_scale_um, offset_um);
}

bool ParseDouble(std::string_view text, double& value) {
    const char* begin = text.data();
    const char* end = text.data() + text.size();
    const auto result = std::from_chars(begin, end, value);
    return result.ec == std::errc() && result.ptr == end && std::isfinite(value);
}

// Parses "microscatter-heightmap key=value ..." anywhere in `text` (an image
// description may hold other words around it). Unknown keys are ignored, so
// later versions may add fields.
StoredMetadata ParseMetadata(std::string_view text) {
    StoredMetadata meta;
    const std::size_t at = text.find(kMetadataTag);
    if (at == std::string_view::npos) return meta;
    std::string_view rest = text.substr(at + kMetadataTag.size());
    while (!rest.empty()) {
        const std::size_t start = rest.find_first_not_of(" \t\r\n");
        if (start == std::string_view::npos) break;
        rest.remove_prefix(start);
        const std::size_t stop = std::min(rest.find_first_of(" \t\r\n"), rest.size());
        const std::string_view token = rest.substr(0, stop);
        rest.remove_prefix(stop);
        const std::size_t eq = token.find('=');
        if (eq == std::string_view::npos) continue;
        const std::string_view key = token.substr(0, eq);
        double value = 0.0;
        if (!ParseDouble(token.substr(eq + 1), value)) continue;
        if (key == "pitch_x_um") meta.pitch_x_um = value;
        if (key == "pitch_y_um") meta.pitch_y_um = value;
        if (key == "height_scale_um") meta.height_scale_um = value;
        if (key == "offset_um") meta.offset_um = value;
    }
    return meta;
}

void CheckPitch(const std::string& source, const char* field, double value) {
    if (!std::isfinite(value) || value <= 0.0) {
        throw InvalidArgument(
            fmt::format("{}: {} = {} µm; it must be finite and > 0", Label(source), field, value));
    }
}

// The caller's options checked before any work, so a bad pitch is reported
// even for a file that would also fail to read.
void CheckOptions(const std::string& source, const HeightmapReadOptions& options) {
    if (options.pitch_um) CheckPitch(source, "pitch_um", *options.pitch_um);
    if (options.pitch_y_um) CheckPitch(source, "pitch_y_um", *options.pitch_y_um);
    if (options.height_scale_um &&
        (!std::isfinite(*options.height_scale_um) || *options.height_scale_um == 0.0)) {
        throw InvalidArgument(fmt::format("{}: height_scale_um = {}; it must be finite and not 0",
                                          Label(source), *options.height_scale_um));
    }
    if (options.offset_um && !std::isfinite(*options.offset_um)) {
        throw InvalidArgument(fmt::format("{}: offset_um = {}; it must be finite", Label(source),
                                          *options.offset_um));
    }
    if (options.channel < -1) {
        throw InvalidArgument(
            fmt::format("{}: channel = {}; use −1 (single-channel files) or a "
                        "channel index ≥ 0",
                        Label(source), options.channel));
    }
}

struct Resolved {
    double pitch_x_um, pitch_y_um, scale, offset;
};

// Options first, then the file's stored values, then the defaults (1, 0) for
// scale and offset; the pitch has no default.
Resolved Resolve(const std::string& source, const HeightmapReadOptions& options,
                 const StoredMetadata& stored) {
    Resolved r{};
    if (options.pitch_um) {
        r.pitch_x_um = *options.pitch_um;
        r.pitch_y_um = options.pitch_y_um ? *options.pitch_y_um : *options.pitch_um;
    } else if (stored.pitch_x_um) {
        r.pitch_x_um = *stored.pitch_x_um;
        r.pitch_y_um = options.pitch_y_um  ? *options.pitch_y_um
                       : stored.pitch_y_um ? *stored.pitch_y_um
                                           : *stored.pitch_x_um;
    } else {
        throw InvalidArgument(fmt::format(
            "{}: no pixel pitch given and the file stores none; pass the pitch in µm (> 0)",
            Label(source)));
    }
    CheckPitch(source, "pitch_x_um", r.pitch_x_um);
    CheckPitch(source, "pitch_y_um", r.pitch_y_um);
    r.scale = options.height_scale_um  ? *options.height_scale_um
              : stored.height_scale_um ? *stored.height_scale_um
                                       : 1.0;
    r.offset = options.offset_um ? *options.offset_um : stored.offset_um ? *stored.offset_um : 0.0;
    if (!std::isfinite(r.scale) || r.scale == 0.0 || !std::isfinite(r.offset)) {
        throw DataError(fmt::format("{}: stored height scale {} / offset {} µm are invalid",
                                    Label(source), r.scale, r.offset));
    }
    return r;
}

[[noreturn]] void ThrowNonFinite(const Heightmap& map, std::size_t index, double stored_value) {
    const int i = static_cast<int>(index % static_cast<std::size_t>(map.width));
    const int j = static_cast<int>(index / static_cast<std::size_t>(map.width));
    std::size_t count = 0;
    for (float z : map.heights_um) count += std::isfinite(z) ? 0u : 1u;
    throw DataError(fmt::format(
        "{}: pixel (column {}, row {} from the top) has the non-finite height {} (stored value "
        "{}); {} of {} pixels are not finite (fill missing data before importing)",
        Label(map.source), i, j, map.heights_um[index], stored_value, count, map.size()));
}

// ---------------------------------------------------------------------------
// Text grids

bool IsFieldSeparator(char c) { return c == ' ' || c == '\t' || c == ',' || c == ';' || c == '\r'; }

}  // namespace

void CheckHeightmap(const Heightmap& heightmap) {
    const std::string label = Label(heightmap.source);
    if (heightmap.width < 1 || heightmap.height < 1) {
        throw InvalidArgument(fmt::format("{}: size {}×{} pixels; width and height must be ≥ 1",
                                          label, heightmap.width, heightmap.height));
    }
    CheckPitch(heightmap.source, "pitch_x_um", heightmap.pitch_x_um);
    CheckPitch(heightmap.source, "pitch_y_um", heightmap.pitch_y_um);
    const std::size_t expected =
        static_cast<std::size_t>(heightmap.width) * static_cast<std::size_t>(heightmap.height);
    if (heightmap.heights_um.size() != expected) {
        throw InvalidArgument(fmt::format("{}: {} heights for {}×{} = {} pixels", label,
                                          heightmap.heights_um.size(), heightmap.width,
                                          heightmap.height, expected));
    }
    for (std::size_t k = 0; k < expected; ++k) {
        if (!std::isfinite(heightmap.heights_um[k])) {
            throw InvalidArgument(fmt::format(
                "{}: pixel (column {}, row {}) has the non-finite height {}", label,
                k % static_cast<std::size_t>(heightmap.width),
                k / static_cast<std::size_t>(heightmap.width), heightmap.heights_um[k]));
        }
    }
}

Heightmap MakeHeightmap(int width, int height, double pitch_x_um, double pitch_y_um,
                        float fill_um) {
    Heightmap map;
    map.width = width;
    map.height = height;
    map.pitch_x_um = pitch_x_um;
    map.pitch_y_um = pitch_y_um;
    if (width >= 1 && height >= 1) {
        map.heights_um.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height),
                              fill_um);
    }
    CheckHeightmap(map);
    return map;
}

Heightmap ParseHeightmapText(std::string_view text, const std::string& source,
                             const HeightmapReadOptions& options) {
    CheckOptions(source, options);
    if (options.channel > 0) {
        throw InvalidArgument(fmt::format("{}: channel = {}, but a text grid has one channel (0)",
                                          Label(source), options.channel));
    }
    StoredMetadata stored;
    std::vector<double> values;
    values.reserve(text.size() / 4);
    std::size_t width = 0;
    std::size_t first_row_line = 0;
    std::size_t rows = 0;
    std::size_t line_number = 0;
    std::size_t pos = 0;
    while (pos < text.size()) {
        std::size_t eol = text.find('\n', pos);
        if (eol == std::string_view::npos) eol = text.size();
        const std::string_view line = text.substr(pos, eol - pos);
        pos = eol + 1;
        ++line_number;
        std::size_t i = 0;
        while (i < line.size() && IsFieldSeparator(line[i]) && line[i] != ',' && line[i] != ';') {
            ++i;
        }
        if (i == line.size()) continue;  // blank
        if (line[i] == '#') {
            const StoredMetadata meta = ParseMetadata(line.substr(i + 1));
            if (meta.pitch_x_um) stored = meta;
            continue;
        }
        std::size_t count = 0;
        while (i < line.size()) {
            const char* begin = line.data() + i;
            const char* end = line.data() + line.size();
            // from_chars takes no leading '+'; other programs write one.
            if (*begin == '+' && begin + 1 < end && *(begin + 1) != '-') ++begin;
            double value = 0.0;
            const auto result = std::from_chars(begin, end, value);
            const char* stop = result.ptr;
            const bool separated = stop == end || IsFieldSeparator(*stop);
            if (result.ec != std::errc() || !separated || !std::isfinite(value)) {
                std::size_t field_end = i;
                while (field_end < line.size() && !IsFieldSeparator(line[field_end])) ++field_end;
                throw DataError(fmt::format("{}:{}: value {} ('{}') is not a finite number",
                                            Label(source), line_number, count + 1,
                                            line.substr(i, field_end - i)));
            }
            values.push_back(value);
            ++count;
            i = static_cast<std::size_t>(stop - line.data());
            // One comma or semicolon and any blanks around it end a field.
            while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
            if (i < line.size() && (line[i] == ',' || line[i] == ';')) {
                ++i;
                while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) {
                    ++i;
                }
            }
        }
        if (rows == 0) {
            width = count;
            first_row_line = line_number;
        } else if (count != width) {
            throw DataError(
                fmt::format("{}:{}: row has {} values, expected {} as in the first row (line {})",
                            Label(source), line_number, count, width, first_row_line));
        }
        ++rows;
    }
    if (rows == 0) {
        throw DataError(fmt::format("{}: no heights (the grid is empty)", Label(source)));
    }
    if (width > static_cast<std::size_t>(std::numeric_limits<int>::max()) ||
        rows > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
        throw DataError(
            fmt::format("{}: grid of {}×{} values is too large", Label(source), width, rows));
    }
    const Resolved r = Resolve(source, options, stored);
    Heightmap map;
    map.width = static_cast<int>(width);
    map.height = static_cast<int>(rows);
    map.pitch_x_um = r.pitch_x_um;
    map.pitch_y_um = r.pitch_y_um;
    map.source = source;
    ResizeWithHugePages(map.heights_um, values.size());
    // Converting a double that was parsed from the shortest decimal of a float
    // back to float gives that float (fmt and from_chars round correctly), so
    // with scale 1 and offset 0 written text reads back exactly.
    for (std::size_t k = 0; k < values.size(); ++k) {
        map.heights_um[k] = static_cast<float>(values[k] * r.scale + r.offset);
    }
    for (std::size_t k = 0; k < values.size(); ++k) {
        if (!std::isfinite(map.heights_um[k])) ThrowNonFinite(map, k, values[k]);
    }
    return map;
}

namespace {

Heightmap ReadImageHeightmap(const std::string& path, const HeightmapReadOptions& options) {
    auto input = OIIO::ImageInput::open(path);
    if (!input) {
        throw IoError(
            fmt::format("{}: cannot read image: {}", path, OiioMessage(OIIO::geterror())));
    }
    const OIIO::ImageSpec spec = input->spec();
    if (spec.deep) throw DataError(fmt::format("{}: deep images are not heightmaps", path));
    if (spec.depth > 1) throw DataError(fmt::format("{}: volume images are not heightmaps", path));
    if (spec.width < 1 || spec.height < 1) {
        throw DataError(fmt::format("{}: image size {}×{}", path, spec.width, spec.height));
    }
    int channel = options.channel;
    if (channel < 0) {
        if (spec.nchannels != 1) {
            throw DataError(fmt::format(
                "{}: has {} channels; a heightmap must have one, or choose a channel (0 to {})",
                path, spec.nchannels, spec.nchannels - 1));
        }
        channel = 0;
    } else if (channel >= spec.nchannels) {
        throw InvalidArgument(fmt::format("{}: channel = {}, but the image has {} channel(s)", path,
                                          channel, spec.nchannels));
    }
    const StoredMetadata stored = ParseMetadata(spec.get_string_attribute("ImageDescription"));
    const Resolved r = Resolve(path, options, stored);

    Heightmap map;
    map.width = spec.width;
    map.height = spec.height;
    map.pitch_x_um = r.pitch_x_um;
    map.pitch_y_um = r.pitch_y_um;
    map.source = path;
    const std::size_t pixels =
        static_cast<std::size_t>(spec.width) * static_cast<std::size_t>(spec.height);

    const OIIO::TypeDesc stored_type = spec.channelformat(channel);
    auto read = [&](OIIO::TypeDesc type, void* data) {
        if (!input->read_image(0, 0, channel, channel + 1, type, data)) {
            throw IoError(
                fmt::format("{}: cannot read image: {}", path, OiioMessage(input->geterror())));
        }
    };
    std::vector<double> lookup;
    if (stored_type == OIIO::TypeDesc::UINT8 || stored_type == OIIO::TypeDesc::UINT16) {
        // Integer codes are read as they are and converted here in double, so
        // that a code maps to exactly code/max·scale + offset.
        ResizeWithHugePages(map.heights_um, pixels);
        const bool eight = stored_type == OIIO::TypeDesc::UINT8;
        const int max_code = eight ? 255 : 65535;
        lookup.resize(static_cast<std::size_t>(max_code) + 1);
        for (int c = 0; c <= max_code; ++c) {
            lookup[static_cast<std::size_t>(c)] =
                static_cast<double>(c) / static_cast<double>(max_code) * r.scale + r.offset;
        }
        if (!std::isfinite(static_cast<float>(lookup.front())) ||
            !std::isfinite(static_cast<float>(lookup.back()))) {
            throw InvalidArgument(fmt::format(
                "{}: height_scale_um = {} and offset_um = {} give heights beyond float range", path,
                r.scale, r.offset));
        }
        if (eight) {
            std::vector<std::uint8_t> codes;
            ResizeWithHugePages(codes, pixels);
            read(OIIO::TypeDesc::UINT8, codes.data());
            for (std::size_t k = 0; k < pixels; ++k) {
                map.heights_um[k] = static_cast<float>(lookup[codes[k]]);
            }
        } else {
            std::vector<std::uint16_t> codes;
            ResizeWithHugePages(codes, pixels);
            read(OIIO::TypeDesc::UINT16, codes.data());
            for (std::size_t k = 0; k < pixels; ++k) {
                map.heights_um[k] = static_cast<float>(lookup[codes[k]]);
            }
        }
        input->close();
        return map;
    }
    // Half, float, double, and other integer types (normalised by OIIO).
    std::vector<float> values;
    ResizeWithHugePages(values, pixels);
    read(OIIO::TypeDesc::FLOAT, values.data());
    input->close();
    const bool identity = r.scale == 1.0 && r.offset == 0.0;
    if (identity) {
        map.heights_um = std::move(values);
    } else {
        ResizeWithHugePages(map.heights_um, pixels);
        for (std::size_t k = 0; k < pixels; ++k) {
            map.heights_um[k] =
                static_cast<float>(static_cast<double>(values[k]) * r.scale + r.offset);
        }
    }
    for (std::size_t k = 0; k < pixels; ++k) {
        if (!std::isfinite(map.heights_um[k])) {
            ThrowNonFinite(map, k, identity ? map.heights_um[k] : values[k]);
        }
    }
    return map;
}

}  // namespace

Heightmap ReadHeightmap(const std::string& path, const HeightmapReadOptions& options) {
    CheckOptions(path, options);
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw IoError(fmt::format("{}: no such file", path));
    if (std::filesystem::is_directory(path, ec)) {
        throw IoError(fmt::format("{}: is a directory, expected a heightmap file", path));
    }
    if (IsTextExtension(LowerExtension(path))) {
        return ParseHeightmapText(ReadFileToString(path), path, options);
    }
    return ReadImageHeightmap(path, options);
}

// ---------------------------------------------------------------------------
// Writing

namespace {

enum class FileKind { kExr, kTiff, kPng, kText };

const char* FormatName(HeightmapSampleFormat format) {
    switch (format) {
        case HeightmapSampleFormat::kAuto:
            return "auto";
        case HeightmapSampleFormat::kFloat:
            return "float";
        case HeightmapSampleFormat::kHalf:
            return "half";
        case HeightmapSampleFormat::kUint16:
            return "uint16";
        case HeightmapSampleFormat::kUint8:
            return "uint8";
    }
    return "?";
}

FileKind KindForPath(const std::string& path) {
    const std::string ext = LowerExtension(path);
    if (ext == ".exr") return FileKind::kExr;
    if (ext == ".tif" || ext == ".tiff") return FileKind::kTiff;
    if (ext == ".png") return FileKind::kPng;
    if (IsTextExtension(ext)) return FileKind::kText;
    throw InvalidArgument(fmt::format(
        "{}: unknown heightmap extension '{}'; allowed: .exr, .tif, .tiff, .png, .txt, .asc, "
        ".dat, .csv",
        path, ext));
}

HeightmapSampleFormat ResolveFormat(const std::string& path, FileKind kind,
                                    HeightmapSampleFormat format) {
    using F = HeightmapSampleFormat;
    auto refuse = [&](const char* allowed) {
        throw InvalidArgument(fmt::format("{}: this file type cannot store {} samples; allowed: {}",
                                          path, FormatName(format), allowed));
    };
    switch (kind) {
        case FileKind::kExr:
            if (format == F::kAuto) return F::kFloat;
            if (format != F::kFloat && format != F::kHalf) refuse("float, half");
            return format;
        case FileKind::kTiff:
            if (format == F::kAuto) return F::kFloat;
            if (format == F::kHalf) refuse("float, uint16, uint8");
            return format;
        case FileKind::kPng:
            if (format == F::kAuto) return F::kUint16;
            if (format != F::kUint16 && format != F::kUint8) refuse("uint16, uint8");
            return format;
        case FileKind::kText:
            if (format != F::kAuto && format != F::kFloat) refuse("float (auto)");
            return F::kFloat;
    }
    return format;
}

}  // namespace

void WriteHeightmap(const std::string& path, const Heightmap& heightmap,
                    const HeightmapWriteOptions& options) {
    const FileKind kind = KindForPath(path);
    const HeightmapSampleFormat format = ResolveFormat(path, kind, options.format);
    CheckHeightmap(heightmap);
    const double scale = options.height_scale_um;
    const double offset = options.offset_um;
    if (!std::isfinite(scale) || scale == 0.0 || !std::isfinite(offset)) {
        throw InvalidArgument(fmt::format(
            "{}: height_scale_um = {} and offset_um = {}; both must be finite, the scale not 0",
            path, scale, offset));
    }
    const std::string metadata =
        FormatMetadata(heightmap.pitch_x_um, heightmap.pitch_y_um, scale, offset);
    const std::size_t pixels = heightmap.size();
    const bool identity = scale == 1.0 && offset == 0.0;
    auto stored_value = [&](std::size_t k) {
        return (static_cast<double>(heightmap.heights_um[k]) - offset) / scale;
    };

    if (kind == FileKind::kText) {
        fmt::memory_buffer out;
        fmt::format_to(std::back_inserter(out),
                       "# {}\n# {}×{} heights in µm (z = value·height_scale_um + offset_um), one "
                       "image row per line from the top (largest y)\n",
                       metadata, heightmap.width, heightmap.height);
        for (int j = 0; j < heightmap.height; ++j) {
            for (int i = 0; i < heightmap.width; ++i) {
                if (i > 0) out.push_back(' ');
                const std::size_t k = heightmap.Index(i, j);
                // Shortest exact decimal: of the float itself with the default
                // scale, else of the double value (read back to within
                // rounding of the final float).
                if (identity) {
                    fmt::format_to(std::back_inserter(out), "{}", heightmap.heights_um[k]);
                } else {
                    fmt::format_to(std::back_inserter(out), "{}", stored_value(k));
                }
            }
            out.push_back('\n');
        }
        WriteFileAtomically(path, std::string_view(out.data(), out.size()));
        return;
    }

    OIIO::TypeDesc file_type = OIIO::TypeDesc::FLOAT;
    const void* data = nullptr;
    std::vector<float> floats;
    std::vector<std::uint16_t> codes16;
    std::vector<std::uint8_t> codes8;
    if (format == HeightmapSampleFormat::kFloat || format == HeightmapSampleFormat::kHalf) {
        file_type =
            format == HeightmapSampleFormat::kHalf ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT;
        if (identity) {
            data = heightmap.heights_um.data();
        } else {
            floats.resize(pixels);
            for (std::size_t k = 0; k < pixels; ++k)
                floats[k] = static_cast<float>(stored_value(k));
            data = floats.data();
        }
    } else {
        const bool eight = format == HeightmapSampleFormat::kUint8;
        const double max_code = eight ? 255.0 : 65535.0;
        file_type = eight ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16;
        (eight ? codes8.resize(pixels) : codes16.resize(pixels));
        for (std::size_t k = 0; k < pixels; ++k) {
            const double v = stored_value(k);
            if (!(v >= 0.0 && v <= 1.0)) {
                throw InvalidArgument(fmt::format(
                    "{}: pixel (column {}, row {}) height {} µm is outside the range [{}, {}] µm "
                    "that {}-bit codes hold with height_scale_um = {} and offset_um = {}",
                    path, k % static_cast<std::size_t>(heightmap.width),
                    k / static_cast<std::size_t>(heightmap.width), heightmap.heights_um[k],
                    std::min(offset, offset + scale), std::max(offset, offset + scale),
                    eight ? 8 : 16, scale, offset));
            }
            const double code = std::round(v * max_code);
            if (eight) {
                codes8[k] = static_cast<std::uint8_t>(code);
            } else {
                codes16[k] = static_cast<std::uint16_t>(code);
            }
        }
        data = eight ? static_cast<const void*>(codes8.data())
                     : static_cast<const void*>(codes16.data());
    }

    const char* plugin = kind == FileKind::kExr    ? "openexr"
                         : kind == FileKind::kTiff ? "tiff"
                                                   : "png";
    AtomicOutput out(path);
    auto output = OIIO::ImageOutput::create(plugin);
    if (!output) {
        throw IoError(fmt::format("{}: OpenImageIO has no {} writer ({})", path, plugin,
                                  OiioMessage(OIIO::geterror())));
    }
    OIIO::ImageSpec spec(heightmap.width, heightmap.height, 1, file_type);
    spec.channelnames = {"Z"};
    spec.attribute("ImageDescription", metadata);
    if (kind == FileKind::kExr) spec.attribute("compression", "zip");
    const OIIO::TypeDesc memory_type =
        (format == HeightmapSampleFormat::kFloat || format == HeightmapSampleFormat::kHalf)
            ? OIIO::TypeDesc::FLOAT
            : file_type;
    if (!output->open(out.temp_path(), spec)) {
        throw IoError(
            fmt::format("{}: cannot write heightmap: {}", path, OiioMessage(output->geterror())));
    }
    if (!output->write_image(memory_type, data)) {
        const std::string message = OiioMessage(output->geterror());
        output->close();
        throw IoError(fmt::format("{}: cannot write heightmap: {}", path, message));
    }
    if (!output->close()) {
        throw IoError(
            fmt::format("{}: cannot finish heightmap: {}", path, OiioMessage(output->geterror())));
    }
    output.reset();
    out.Commit();
}

// ---------------------------------------------------------------------------
// Meshes

// Thesis §3.3.1: heightmaps are matched 1:1, one vertex per pixel and one quad
// (two triangles) per pixel quad; the diagonal choice and the wrap-around are
// ours (see the header).
Mesh HeightmapToMesh(const Heightmap& heightmap, const HeightmapMeshOptions& options) {
    CheckHeightmap(heightmap);
    const int w = heightmap.width;
    const int h = heightmap.height;
    const bool periodic = options.periodic;
    if (!periodic && (w < 2 || h < 2)) {
        throw InvalidArgument(fmt::format(
            "{}: a mesh needs at least 2×2 pixels (one quad), the map has {}×{}; or mesh it as "
            "periodic",
            Label(heightmap.source), w, h));
    }
    const std::size_t vw = static_cast<std::size_t>(periodic ? w + 1 : w);  // vertices per row
    const std::size_t vh = static_cast<std::size_t>(periodic ? h + 1 : h);
    const std::size_t quads_x = periodic ? static_cast<std::size_t>(w) : vw - 1;
    const std::size_t quads_y = periodic ? static_cast<std::size_t>(h) : vh - 1;
    if (vw * vh > static_cast<std::size_t>(std::numeric_limits<std::uint32_t>::max())) {
        throw InvalidArgument(fmt::format("{}: {}×{} vertices exceed 32-bit indices",
                                          Label(heightmap.source), vw, vh));
    }
    Mesh mesh;
    mesh.source = heightmap.source;
    ResizeWithHugePages(mesh.positions, vw * vh);
    ResizeWithHugePages(mesh.triangles, 2 * quads_x * quads_y);
    const double px = heightmap.pitch_x_um;
    const double py = heightmap.pitch_y_um;

    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, vh), [&](const auto& range) {
        for (std::size_t r = range.begin(); r != range.end(); ++r) {
            // Vertex row r lies at y = (vh − 1 − r)·py in both layouts; its
            // heights come from pixel row r, or (r + h − 1) mod h when periodic.
            const float y = static_cast<float>(static_cast<double>(vh - 1 - r) * py);
            const int j = periodic ? static_cast<int>((r + static_cast<std::size_t>(h) - 1) %
                                                      static_cast<std::size_t>(h))
                                   : static_cast<int>(r);
            Vec3f* row = mesh.positions.data() + r * vw;
            for (std::size_t c = 0; c < vw; ++c) {
                const int i = static_cast<int>(c % static_cast<std::size_t>(w));
                row[c] = {static_cast<float>(static_cast<double>(c) * px), y, heightmap.at(i, j)};
            }
        }
    });
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, quads_y), [&](const auto& range) {
        for (std::size_t r = range.begin(); r != range.end(); ++r) {
            Triangle* out = mesh.triangles.data() + 2 * r * quads_x;
            for (std::size_t c = 0; c < quads_x; ++c) {
                // Vertex row r is the upper edge of the quad, row r + 1 the lower.
                const auto upper_left = static_cast<std::uint32_t>(r * vw + c);
                const auto upper_right = static_cast<std::uint32_t>(upper_left + 1);
                const auto lower_left = static_cast<std::uint32_t>(upper_left + vw);
                const auto lower_right = static_cast<std::uint32_t>(lower_left + 1);
                *out++ = {lower_left, lower_right, upper_right};
                *out++ = {lower_left, upper_right, upper_left};
            }
        }
    });

    mesh.tiling.tile = {0.0, 0.0, static_cast<double>(quads_x) * px,
                        static_cast<double>(quads_y) * py};
    if (periodic) {
        mesh.tiling.periodic = true;
    } else {
        bool match = true;
        for (int j = 0; j < h && match; ++j) match = heightmap.at(0, j) == heightmap.at(w - 1, j);
        for (int i = 0; i < w && match; ++i) match = heightmap.at(i, 0) == heightmap.at(i, h - 1);
        mesh.tiling.periodic = match;
    }
    return mesh;
}

}  // namespace microscatter::microgeom
