// Picture files through OpenImageIO, always via AtomicOutput: the writer gets
// a temporary name (whose extension is not the final one, so the OIIO plugin
// is chosen by format name, not by file name) and the file is renamed into
// place only once it is complete.
#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <type_traits>

#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "microscatter/core/strings.h"
#include "microscatter/image/image.h"

namespace microscatter::image {

namespace {

enum class FileFormat { kPng, kExr, kTiff, kPfm };

const char* SampleFormatName(SampleFormat format) {
    switch (format) {
        case SampleFormat::kAuto:
            return "auto";
        case SampleFormat::kUint8:
            return "uint8";
        case SampleFormat::kUint16:
            return "uint16";
        case SampleFormat::kHalf:
            return "half";
        case SampleFormat::kFloat:
            return "float";
    }
    return "?";
}

FileFormat FormatForPath(const std::string& path) {
    const std::string ext = LowerExtension(path);
    if (ext == ".png") return FileFormat::kPng;
    if (ext == ".exr") return FileFormat::kExr;
    if (ext == ".tif" || ext == ".tiff") return FileFormat::kTiff;
    if (ext == ".pfm") return FileFormat::kPfm;
    throw InvalidArgument(fmt::format("{}: unknown image extension '{}'; allowed: {}", path, ext,
                                      fmt::join(WritableExtensions(), ", ")));
}

// The stored sample type for `file`, given what the caller asked for and
// whether the memory image is 8-bit.
SampleFormat ResolveSampleFormat(const std::string& path, FileFormat file, SampleFormat requested,
                                 bool byte_image) {
    switch (file) {
        case FileFormat::kPng:
            if (requested == SampleFormat::kAuto) return SampleFormat::kUint8;
            if (requested == SampleFormat::kUint8 || requested == SampleFormat::kUint16) {
                return requested;
            }
            throw InvalidArgument(
                fmt::format("{}: PNG cannot store {} samples; allowed: uint8, uint16", path,
                            SampleFormatName(requested)));
        case FileFormat::kExr:
            if (requested == SampleFormat::kAuto) return SampleFormat::kFloat;
            if (requested == SampleFormat::kHalf || requested == SampleFormat::kFloat) {
                return requested;
            }
            throw InvalidArgument(
                fmt::format("{}: EXR cannot store {} samples; allowed: half, float", path,
                            SampleFormatName(requested)));
        case FileFormat::kTiff:
            if (requested == SampleFormat::kAuto) {
                return byte_image ? SampleFormat::kUint8 : SampleFormat::kFloat;
            }
            return requested;
        case FileFormat::kPfm:
            if (requested == SampleFormat::kAuto || requested == SampleFormat::kFloat) {
                return SampleFormat::kFloat;
            }
            throw InvalidArgument(fmt::format("{}: PFM cannot store {} samples; allowed: float",
                                              path, SampleFormatName(requested)));
    }
    return requested;
}

OIIO::TypeDesc OiioType(SampleFormat format) {
    switch (format) {
        case SampleFormat::kUint8:
            return OIIO::TypeDesc::UINT8;
        case SampleFormat::kUint16:
            return OIIO::TypeDesc::UINT16;
        case SampleFormat::kHalf:
            return OIIO::TypeDesc::HALF;
        case SampleFormat::kFloat:
        case SampleFormat::kAuto:
            break;
    }
    return OIIO::TypeDesc::FLOAT;
}

const char* OiioFormatName(FileFormat file) {
    switch (file) {
        case FileFormat::kPng:
            return "png";
        case FileFormat::kExr:
            return "openexr";
        case FileFormat::kTiff:
            return "tiff";
        case FileFormat::kPfm:
            break;
    }
    return "pnm";
}

// OIIO collects error text per object; an empty message is replaced by a
// generic one so that the user always reads something.
std::string Message(std::string message) {
    while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) {
        message.pop_back();
    }
    std::replace(message.begin(), message.end(), '\n', ';');
    return message.empty() ? std::string("no details from OpenImageIO") : message;
}

template <typename T>
void WriteWithOiio(const std::string& path, FileFormat file, const BasicImage<T>& image,
                   SampleFormat stored) {
    const OIIO::TypeDesc memory_type =
        std::is_same_v<T, float> ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8;
    AtomicOutput out(path);
    auto output = OIIO::ImageOutput::create(OiioFormatName(file));
    if (!output) {
        throw IoError(fmt::format("{}: OpenImageIO has no {} writer ({})", path,
                                  OiioFormatName(file), Message(OIIO::geterror())));
    }
    OIIO::ImageSpec spec(image.width(), image.height(), image.channels(), OiioType(stored));
    if (!output->open(out.temp_path(), spec)) {
        throw IoError(fmt::format("{}: cannot write image: {}", path, Message(output->geterror())));
    }
    if (!output->write_image(memory_type, image.data())) {
        const std::string message = Message(output->geterror());
        output->close();
        throw IoError(fmt::format("{}: cannot write image: {}", path, message));
    }
    if (!output->close()) {
        throw IoError(
            fmt::format("{}: cannot finish image: {}", path, Message(output->geterror())));
    }
    output.reset();
    out.Commit();
}

// OpenImageIO 2.4 reads PFM but does not write it, so PFM is written here:
// "PF" (RGB) or "Pf" (grey), width and height, a negative scale meaning little
// endian, then 32-bit float rows from the bottom of the picture to the top.
template <typename T>
void WritePfm(const std::string& path, const BasicImage<T>& image) {
    if (image.channels() == 4) {
        throw InvalidArgument(
            fmt::format("{}: PFM stores 1 or 3 channels, the image has 4 (RGBA)", path));
    }
    static_assert(sizeof(float) == 4, "PFM stores 32-bit floats");
    const std::uint32_t probe = 1;
    unsigned char first_byte = 0;
    std::memcpy(&first_byte, &probe, 1);
    const bool little_endian = first_byte == 1;

    AtomicOutput out(path);
    {
        std::ofstream file(out.temp_path(), std::ios::binary | std::ios::trunc);
        if (!file) {
            throw IoError(
                fmt::format("{}: cannot open for writing ({})", path, std::strerror(errno)));
        }
        file << (image.channels() == 3 ? "PF" : "Pf") << '\n'
             << image.width() << ' ' << image.height() << '\n'
             << (little_endian ? "-1.0" : "1.0") << '\n';
        const std::size_t row_samples =
            static_cast<std::size_t>(image.width()) * static_cast<std::size_t>(image.channels());
        std::vector<float> row(row_samples);
        for (int y = image.height() - 1; y >= 0; --y) {
            const T* source = image.data() + image.Index(0, y);
            for (std::size_t i = 0; i < row_samples; ++i) {
                if constexpr (std::is_same_v<T, float>) {
                    row[i] = source[i];
                } else {
                    row[i] = static_cast<float>(source[i]) / 255.0f;
                }
            }
            file.write(reinterpret_cast<const char*>(row.data()),
                       static_cast<std::streamsize>(row_samples * sizeof(float)));
        }
        file.flush();
        if (!file) throw IoError(fmt::format("{}: write failed ({})", path, std::strerror(errno)));
    }
    out.Commit();
}

template <typename T>
void WriteAny(const std::string& path, const BasicImage<T>& image, const WriteOptions& options) {
    const FileFormat file = FormatForPath(path);
    if (image.empty()) {
        throw InvalidArgument(fmt::format("{}: cannot write an empty (0×0) image", path));
    }
    const SampleFormat stored =
        ResolveSampleFormat(path, file, options.format, std::is_same_v<T, std::uint8_t>);
    if (file == FileFormat::kPfm) {
        WritePfm(path, image);
    } else {
        WriteWithOiio(path, file, image, stored);
    }
}

}  // namespace

const std::vector<std::string>& WritableExtensions() {
    static const std::vector<std::string> extensions = {".png", ".exr", ".tif", ".tiff", ".pfm"};
    return extensions;
}

void WriteImage(const std::string& path, const FloatImage& image, const WriteOptions& options) {
    WriteAny(path, image, options);
}

void WriteImage(const std::string& path, const ByteImage& image, const WriteOptions& options) {
    WriteAny(path, image, options);
}

FloatImage ReadImage(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
        throw IoError(fmt::format("{}: no such file", path));
    }
    if (std::filesystem::is_directory(path, ec)) {
        throw IoError(fmt::format("{}: is a directory, expected an image file", path));
    }
    auto input = OIIO::ImageInput::open(path);
    if (!input) {
        throw IoError(fmt::format("{}: cannot read image: {}", path, Message(OIIO::geterror())));
    }
    const OIIO::ImageSpec& spec = input->spec();
    const int width = spec.width;
    const int height = spec.height;
    const int stored_channels = spec.nchannels;
    if (stored_channels < 1 || stored_channels > 4) {
        throw DataError(
            fmt::format("{}: has {} channels; supported are 1 to 4", path, stored_channels));
    }
    if (spec.deep) throw DataError(fmt::format("{}: deep images are not supported", path));
    if (width < 1 || height < 1 || width > kMaxImageDimension || height > kMaxImageDimension) {
        throw DataError(fmt::format("{}: image size {}×{} is outside [1, {}]", path, width, height,
                                    kMaxImageDimension));
    }
    std::vector<float> samples(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
                               static_cast<std::size_t>(stored_channels));
    if (!input->read_image(0, 0, 0, stored_channels, OIIO::TypeDesc::FLOAT, samples.data())) {
        throw IoError(fmt::format("{}: cannot read image: {}", path, Message(input->geterror())));
    }
    input->close();
    if (stored_channels != 2) {
        return FloatImage(width, height, stored_channels, std::move(samples));
    }
    FloatImage rgba(width, height, 4);
    const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    for (std::size_t i = 0; i < pixels; ++i) {
        const float grey = samples[2 * i];
        rgba.samples()[4 * i + 0] = grey;
        rgba.samples()[4 * i + 1] = grey;
        rgba.samples()[4 * i + 2] = grey;
        rgba.samples()[4 * i + 3] = samples[2 * i + 1];
    }
    return rgba;
}

}  // namespace microscatter::image
