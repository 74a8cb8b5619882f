// PNG stacks and SL1 archives (output.h).
#include "microscatter/dlp/output.h"

#include <fmt/format.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>

#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "microscatter/core/strings.h"
#include "png.h"
#include "text.h"
#include "zip.h"

namespace microscatter::dlp {

namespace fs = std::filesystem;

OutputFormat OutputFormatFromPath(const std::string& path) {
    if (LowerExtension(path) == ".sl1") return OutputFormat::kSl1;
    if (!path.empty() && path.back() == '/') return OutputFormat::kPngStack;
    std::error_code ec;
    if (fs::is_directory(path, ec)) return OutputFormat::kPngStack;
    throw InvalidArgument(fmt::format(
        "-o '{}': expected an .sl1 archive or a folder for a PNG stack (end it with '/')", path));
}

namespace {

std::string StackPath(const std::string& path) {
    std::string p = path;
    while (p.size() > 1 && p.back() == '/') p.pop_back();
    return p;
}

}  // namespace

void CheckOutput(const std::string& path) {
    if (OutputFormatFromPath(path) == OutputFormat::kSl1) {
        CheckOutputPath(path);
        return;
    }
    const fs::path target = fs::absolute(StackPath(path));
    std::error_code ec;
    if (fs::exists(target, ec) && !fs::is_directory(target, ec)) {
        throw IoError(fmt::format("-o '{}' exists and is not a folder", path));
    }
    const fs::path parent = target.parent_path();
    if (!fs::is_directory(parent, ec)) {
        throw IoError(
            fmt::format("-o '{}': the folder '{}' does not exist", path, parent.string()));
    }
    if (access(parent.c_str(), W_OK) != 0) {
        throw IoError(
            fmt::format("-o '{}': the folder '{}' is not writable", path, parent.string()));
    }
}

namespace {

// One layer on its way to the file.
struct EncodedLayer {
    int index = 0;
    std::string png;
    // The layer's brightest gray per kTopBin × kTopBin block of the image
    // over blocks [bx0, bx0 + bw) × [by0, by0 + bh), for the thumbnails.
    int bx0 = 0, by0 = 0, bw = 0, bh = 0;
    std::vector<std::uint8_t> blocks;
    double coverage_sum = 0;
    std::vector<std::uint64_t> histogram = std::vector<std::uint64_t>(256, 0);
};

constexpr int kTopBin = 4;

EncodedLayer ProduceLayer(const Slicer& slicer, int k, const WriteOptions& o) {
    const PrinterProfile& printer = slicer.printer();
    EncodedLayer out;
    out.index = k;
    LayerRegion r = slicer.Layer(k);
    if (o.pattern.kind != PatternKind::kNone && !r.empty()) {
        const LayerRegion below = k > 0 ? slicer.Layer(k - 1) : LayerRegion{};
        const LayerRegion above =
            k + 1 < slicer.layer_count() ? slicer.Layer(k + 1) : LayerRegion{};
        ApplyPattern(o.pattern, printer, k, r, below, above);
    }
    // One pass over the region: coverage sum, gray values, histogram and
    // the thumbnail's blocks.
    const std::vector<std::uint8_t> bytes =
        QuantizeLayer(r.gray, r.width, r.height, o.gray, printer.layer_um);
    double coverage[4] = {0, 0, 0, 0};
    std::uint64_t* histogram = out.histogram.data();
    if (!r.empty()) {
        out.bx0 = r.x0 / kTopBin;
        out.by0 = r.y0 / kTopBin;
        out.bw = (r.x0 + r.width - 1) / kTopBin - out.bx0 + 1;
        out.bh = (r.y0 + r.height - 1) / kTopBin - out.by0 + 1;
        out.blocks.assign(static_cast<std::size_t>(out.bw) * out.bh, 0);
    }
    for (int j = 0; j < r.height; ++j) {
        std::uint8_t* block_row =
            out.blocks.data() + static_cast<std::size_t>((r.y0 + j) / kTopBin - out.by0) * out.bw;
        const std::uint8_t* row = bytes.data() + static_cast<std::size_t>(j) * r.width;
        const float* g = r.gray.data() + static_cast<std::size_t>(j) * r.width;
        int i = 0;
        for (; i + 4 <= r.width; i += 4) {
            for (int c = 0; c < 4; ++c) coverage[c] += g[i + c];
        }
        for (; i < r.width; ++i) coverage[0] += g[i];
        for (int x = 0; x < r.width;) {
            // Runs: layer rows are mostly long stretches of one value.
            const std::uint8_t v = row[x];
            const int end = detail::RunEnd(row, x, r.width);
            histogram[v] += static_cast<std::uint64_t>(end - x);
            if (v > 0) {
                for (int b = (r.x0 + x) / kTopBin; b <= (r.x0 + end - 1) / kTopBin; ++b) {
                    std::uint8_t& t = block_row[b - out.bx0];
                    t = std::max(t, v);
                }
            }
            x = end;
        }
    }
    out.coverage_sum = coverage[0] + coverage[1] + coverage[2] + coverage[3];
    out.histogram[0] +=
        static_cast<std::uint64_t>(printer.resolution_x) * printer.resolution_y - bytes.size();
    // Full-width rows: the region's bytes with zeros either side.
    out.png = detail::EncodeRunsPng(
        printer.resolution_x, printer.resolution_y, [&](int y) -> detail::RowSpan {
            if (r.empty() || y < r.y0 || y >= r.y0 + r.height) return {};
            return {bytes.data() + static_cast<std::size_t>(y - r.y0) * r.width, r.x0, r.width};
        });
    return out;
}

// A top view for the thumbnails: the brightest gray of each block of pixels
// over all layers, box-filtered into `tw` × `th` (aspect kept, centred on black), RGB.
std::string Thumbnail(const std::vector<std::uint8_t>& top, int w, int h, int tw, int th) {
    const double scale = std::min(static_cast<double>(tw) / w, static_cast<double>(th) / h);
    const int sw = std::max(1, static_cast<int>(w * scale)),
              sh = std::max(1, static_cast<int>(h * scale));
    const int ox = (tw - sw) / 2, oy = (th - sh) / 2;
    std::vector<std::uint8_t> image(static_cast<std::size_t>(tw) * th * 3, 0);
    for (int j = 0; j < sh; ++j) {
        const int y0 = j * h / sh, y1 = std::max(y0 + 1, (j + 1) * h / sh);
        for (int i = 0; i < sw; ++i) {
            const int x0 = i * w / sw, x1 = std::max(x0 + 1, (i + 1) * w / sw);
            std::uint64_t sum = 0;
            for (int y = y0; y < y1; ++y) {
                for (int x = x0; x < x1; ++x) sum += top[static_cast<std::size_t>(y) * w + x];
            }
            const auto v =
                static_cast<std::uint8_t>(sum / (static_cast<std::uint64_t>(x1 - x0) * (y1 - y0)));
            std::uint8_t* px = image.data() + (static_cast<std::size_t>(j + oy) * tw + i + ox) * 3;
            px[0] = px[1] = px[2] = v;
        }
    }
    return detail::EncodePng(
        tw, th, 3,
        [&](int y, std::uint8_t* row) {
            std::copy_n(image.data() + static_cast<std::size_t>(y) * tw * 3, tw * 3, row);
        },
        6);
}

std::string Ini(const std::map<std::string, std::string>& values) {
    std::string out;
    for (const auto& [key, value] : values) out += key + " = " + value + "\n";
    return out;
}

std::string Number(double v) { return fmt::format("{}", v); }

// The SL1 archive's two ini files (shared/REFERENCES.md, SL1).
void Sl1Ini(const Slicer& slicer, const WriteOptions& o, const std::string& job,
            const SliceSummary& s, std::string& config, std::string& prusaslicer) {
    const PrinterProfile& p = slicer.printer();
    const std::time_t now = std::time(nullptr);
    std::tm t{};
    gmtime_r(&now, &t);
    char stamp[64];
    std::strftime(stamp, sizeof stamp, "%Y-%m-%d at %H:%M:%S UTC", &t);
    const double print_s = p.first_exposure_s + (s.layers - 1) * p.exposure_s;
    config = Ini({{"action", "print"},
                  {"expTime", Number(p.exposure_s)},
                  {"expTimeFirst", Number(p.first_exposure_s)},
                  {"fileCreationTimestamp", stamp},
                  {"jobDir", job},
                  {"layerHeight", Number(p.layer_um / 1000)},
                  {"materialName", o.material},
                  {"numFade", "0"},
                  {"numFast", std::to_string(s.layers)},
                  {"numSlow", "0"},
                  {"printProfile", fmt::format("{} µm layers", p.layer_um)},
                  {"printTime", fmt::format("{:.0f}", print_s)},
                  {"printerModel", p.printer_model},
                  {"printerProfile", p.name},
                  {"printerVariant", "default"},
                  {"prusaSlicerVersion", "microscatter dlp-slice 0.1.0"},
                  {"usedMaterial", fmt::format("{:.6f}", s.printed_volume_um3 * 1e-12)}});
    prusaslicer = Ini({{"display_height", Number(p.build_height_um() / 1000)},
                       {"display_mirror_x", p.mirror_x ? "1" : "0"},
                       {"display_mirror_y", p.mirror_y ? "1" : "0"},
                       {"display_orientation", "landscape"},
                       {"display_pixels_x", std::to_string(p.resolution_x)},
                       {"display_pixels_y", std::to_string(p.resolution_y)},
                       {"display_width", Number(p.build_width_um() / 1000)},
                       {"exposure_time", Number(p.exposure_s)},
                       {"gamma_correction", "1"},
                       {"initial_exposure_time", Number(p.first_exposure_s)},
                       {"layer_height", Number(p.layer_um / 1000)},
                       {"printer_model", p.printer_model},
                       {"printer_technology", "SLA"}});
}

// Writes layer files into a folder that replaces `target` when complete.
class StackWriter {
  public:
    explicit StackWriter(const std::string& target)
        : target_(fs::absolute(StackPath(target))),
          temp_(target_.string() + fmt::format(".tmp-{}", getpid())) {
        std::error_code ec;
        fs::remove_all(temp_, ec);
        if (!fs::create_directory(temp_, ec)) {
            throw IoError(
                fmt::format("cannot create the folder '{}': {}", temp_.string(), ec.message()));
        }
    }
    ~StackWriter() {
        std::error_code ec;
        if (!committed_) fs::remove_all(temp_, ec);
    }
    void Add(const std::string& name, const std::string& data) {
        const fs::path file = temp_ / name;
        std::ofstream out(file, std::ios::binary);
        out.write(data.data(), static_cast<std::streamsize>(data.size()));
        out.close();
        if (!out) throw IoError(fmt::format("cannot write '{}'", file.string()));
    }
    void Commit() {
        std::error_code ec;
        const fs::path old = target_.string() + fmt::format(".old-{}", getpid());
        const bool existed = fs::exists(target_, ec);
        if (existed) {
            fs::rename(target_, old, ec);
            if (ec)
                throw IoError(
                    fmt::format("cannot replace '{}': {}", target_.string(), ec.message()));
        }
        fs::rename(temp_, target_, ec);
        if (ec) {
            std::error_code ignored;
            if (existed) fs::rename(old, target_, ignored);
            throw IoError(fmt::format("cannot move the layers into '{}': {}", target_.string(),
                                      ec.message()));
        }
        committed_ = true;
        if (existed) fs::remove_all(old, ec);
    }

  private:
    fs::path target_, temp_;
    bool committed_ = false;
};

}  // namespace

SliceSummary WriteSlices(const Slicer& slicer, const std::string& path, const WriteOptions& o,
                         double mesh_volume_um3) {
    const auto start = std::chrono::steady_clock::now();
    const PrinterProfile& printer = slicer.printer();
    CheckGrayOptions(o.gray);
    CheckPattern(o.pattern, printer.layer_um);
    const OutputFormat format = OutputFormatFromPath(path);
    CheckOutput(path);
    const int layers = slicer.layer_count();
    if (format == OutputFormat::kSl1 && layers + 3 > 65535) {
        throw InvalidArgument(
            fmt::format("{} layers do not fit in one SL1 archive (65532 at most)", layers));
    }
    std::vector<double> printed_fraction(256);
    for (int b = 0; b < 256; ++b) {
        printed_fraction[b] =
            PrintedFraction(o.gray, static_cast<std::uint8_t>(b), printer.layer_um);
    }
    SliceSummary s;
    s.layers = layers;
    s.width = printer.resolution_x;
    s.height = printer.resolution_y;
    s.pixel_pitch_um = printer.pixel_pitch_um;
    s.layer_um = printer.layer_um;
    s.mesh_volume_um3 = mesh_volume_um3;
    s.output = path;
    const std::string job =
        format == OutputFormat::kSl1 ? fs::path(path).stem().string() : std::string();

    std::unique_ptr<AtomicOutput> atomic;
    std::unique_ptr<detail::ZipWriter> zip;
    std::unique_ptr<StackWriter> stack;
    if (format == OutputFormat::kSl1) {
        atomic = std::make_unique<AtomicOutput>(path);
        zip = std::make_unique<detail::ZipWriter>(atomic->temp_path());
    } else {
        stack = std::make_unique<StackWriter>(path);
    }
    const int top_w = (s.width + kTopBin - 1) / kTopBin, top_h = (s.height + kTopBin - 1) / kTopBin;
    std::vector<std::uint8_t> top(static_cast<std::size_t>(top_w) * top_h, 0);
    double coverage_sum = 0;
    int next = 0;
    // Exceptions do not cross the pipeline: TBB would drop the layers in
    // flight without destroying them. The first one is kept, the source
    // stops, the layers still in flight pass through unused, and it is
    // rethrown once the pipeline has drained.
    std::exception_ptr failure;
    std::mutex failure_mutex;
    std::atomic<bool> failed{false};
    auto keep = [&](std::exception_ptr e) {
        const std::lock_guard<std::mutex> lock(failure_mutex);
        if (!failure) failure = e;
        failed = true;
    };
    const auto tokens = static_cast<std::size_t>(2 * tbb::this_task_arena::max_concurrency() + 1);
    tbb::parallel_pipeline(
        tokens,
        tbb::make_filter<void, int>(tbb::filter_mode::serial_in_order,
                                    [&](tbb::flow_control& fc) {
                                        if (next >= layers || failed) {
                                            fc.stop();
                                            return 0;
                                        }
                                        return next++;
                                    }) &
            tbb::make_filter<int, std::shared_ptr<EncodedLayer>>(
                tbb::filter_mode::parallel,
                [&](int k) -> std::shared_ptr<EncodedLayer> {
                    if (failed) return nullptr;
                    try {
                        return std::make_shared<EncodedLayer>(ProduceLayer(slicer, k, o));
                    } catch (...) {
                        keep(std::current_exception());
                        return nullptr;
                    }
                }) &
            tbb::make_filter<std::shared_ptr<EncodedLayer>, void>(
                tbb::filter_mode::serial_in_order, [&](const std::shared_ptr<EncodedLayer>& e) {
                    if (!e || failed) return;
                    try {
                        const std::string name = fmt::format("{}{:05d}.png", job, e->index);
                        if (zip) {
                            zip->Add(name, e->png, false);
                        } else {
                            stack->Add(name, e->png);
                        }
                        for (int j = 0; j < e->bh; ++j) {
                            for (int i = 0; i < e->bw; ++i) {
                                std::uint8_t& t =
                                    top[static_cast<std::size_t>(e->by0 + j) * top_w + e->bx0 + i];
                                t = std::max(t, e->blocks[static_cast<std::size_t>(j) * e->bw + i]);
                            }
                        }
                        coverage_sum += e->coverage_sum;
                        for (int b = 0; b < 256; ++b) s.histogram[b] += e->histogram[b];
                        if (o.progress) o.progress(e->index + 1, layers);
                    } catch (...) {
                        keep(std::current_exception());
                    }
                }));
    if (failure) std::rethrow_exception(failure);
    const double voxel = printer.pixel_pitch_um * printer.pixel_pitch_um * printer.layer_um;
    s.sliced_volume_um3 = coverage_sum * voxel;
    double printed_sum = 0;
    for (int b = 1; b < 256; ++b) {
        printed_sum += static_cast<double>(s.histogram[b]) * printed_fraction[b];
        s.lit_pixels += s.histogram[b];
        if (b < 255) s.partial_pixels += s.histogram[b];
    }
    s.printed_volume_um3 = printed_sum * voxel;
    if (zip) {
        std::string config, prusaslicer;
        Sl1Ini(slicer, o, job, s, config, prusaslicer);
        zip->Add("config.ini", config, true);
        zip->Add("prusaslicer.ini", prusaslicer, true);
        zip->Add("thumbnail/thumbnail400x400.png", Thumbnail(top, top_w, top_h, 400, 400), false);
        zip->Add("thumbnail/thumbnail800x480.png", Thumbnail(top, top_w, top_h, 800, 480), false);
        zip->Finish();
        atomic->Commit();
    } else {
        stack->Commit();
    }
    s.slice_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return s;
}

// ---------------------------------------------------------------------------

namespace {

std::map<std::string, std::string> ParseIni(const std::string& text, const std::string& what) {
    std::map<std::string, std::string> values;
    std::size_t line_no = 0, at = 0;
    while (at < text.size()) {
        std::size_t end = text.find('\n', at);
        if (end == std::string::npos) end = text.size();
        const std::string_view line = detail::Trim(std::string_view(text).substr(at, end - at));
        ++line_no;
        at = end + 1;
        if (line.empty() || line.front() == '#' || line.front() == ';') continue;
        const std::size_t eq = line.find('=');
        if (eq == std::string_view::npos) {
            throw DataError(fmt::format("{}:{}: expected 'key = value'", what, line_no));
        }
        values[std::string(detail::Trim(line.substr(0, eq)))] =
            std::string(detail::Trim(line.substr(eq + 1)));
    }
    return values;
}

}  // namespace

Sl1Archive ReadSl1(const std::string& path, bool keep_layers) {
    const detail::ZipReader zip(path);
    Sl1Archive a;
    for (const char* name : {"config.ini", "prusaslicer.ini"}) {
        if (!zip.contains(name))
            throw DataError(fmt::format("'{}' has no {}: not an SL1 archive", path, name));
    }
    a.config = ParseIni(zip.Read("config.ini"), path + ":config.ini");
    a.prusaslicer = ParseIni(zip.Read("prusaslicer.ini"), path + ":prusaslicer.ini");
    auto field = [&](const std::map<std::string, std::string>& ini, const char* file,
                     const char* key) {
        const auto it = ini.find(key);
        if (it == ini.end()) throw DataError(fmt::format("'{}': {} has no {}", path, file, key));
        const auto v = detail::ParseDouble(it->second);
        if (!v) {
            throw DataError(
                fmt::format("'{}': {} {} = '{}' is not a number", path, file, key, it->second));
        }
        return *v;
    };
    const std::string job = a.config.count("jobDir") ? a.config.at("jobDir") : std::string();
    for (const std::string& name : zip.names()) {
        if (name.rfind("thumbnail/", 0) == 0) {
            a.thumbnails.push_back(name);
        } else if (LowerExtension(name) == ".png") {
            a.layer_names.push_back(name);
        }
    }
    std::sort(a.layer_names.begin(), a.layer_names.end());
    const double fast = field(a.config, "config.ini", "numFast");
    const double slow = field(a.config, "config.ini", "numSlow");
    if (fast + slow != static_cast<double>(a.layer_names.size())) {
        throw DataError(fmt::format("'{}': numFast + numSlow = {} but the archive holds {} layers",
                                    path, fast + slow, a.layer_names.size()));
    }
    for (std::size_t k = 0; k < a.layer_names.size(); ++k) {
        const std::string want = fmt::format("{}{:05d}.png", job, k);
        if (a.layer_names[k] != want) {
            throw DataError(fmt::format("'{}': layer {} is '{}', expected '{}'", path, k,
                                        a.layer_names[k], want));
        }
    }
    const double pixels_x = field(a.prusaslicer, "prusaslicer.ini", "display_pixels_x");
    const double pixels_y = field(a.prusaslicer, "prusaslicer.ini", "display_pixels_y");
    const double width_mm = field(a.prusaslicer, "prusaslicer.ini", "display_width");
    const double layer_mm = field(a.config, "config.ini", "layerHeight");
    a.width = static_cast<int>(pixels_x);
    a.height = static_cast<int>(pixels_y);
    const double pitch_um = width_mm * 1000 / pixels_x;
    const double voxel = pitch_um * pitch_um * layer_mm * 1000;
    double sum = 0;
    for (const std::string& name : a.layer_names) {
        const detail::DecodedPng png = detail::DecodePng(zip.Read(name), path + ":" + name);
        if (png.width != a.width || png.height != a.height) {
            throw DataError(fmt::format("'{}': layer {} is {}×{}, the display {}×{}", path, name,
                                        png.width, png.height, a.width, a.height));
        }
        std::vector<std::uint8_t> gray(static_cast<std::size_t>(png.width) * png.height);
        for (std::size_t p = 0; p < gray.size(); ++p) gray[p] = png.pixels[p * png.channels];
        std::uint64_t layer_sum = 0;
        for (std::uint8_t g : gray) layer_sum += g;
        sum += static_cast<double>(layer_sum) / 255.0;
        if (keep_layers) a.layers.push_back(std::move(gray));
    }
    a.intensity_volume_um3 = sum * voxel;
    return a;
}

}  // namespace microscatter::dlp
