// Printer profiles (printer.h).
#include "microscatter/dlp/printer.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "microscatter/core/error.h"
#include "text.h"

namespace microscatter::dlp {

using detail::ParseDouble;
using detail::Trim;

namespace {

PrinterProfile Dlp9000(double pitch_um, const char* name) {
    PrinterProfile p;
    p.name = name;
    p.resolution_x = 2560;
    p.resolution_y = 1600;
    p.pixel_pitch_um = pitch_um;
    p.layer_um = 18.0;  // C4 §4.2: the layer thickness used for every sample
    return p;
}

}  // namespace

std::vector<std::string> PrinterNames() { return {"dlp9000-1x", "dlp9000-2x"}; }

PrinterProfile NamedPrinter(std::string_view name) {
    // C4 §4.1: "pixel pitch of 7.54 µm ... or alternatively a lens with a factor
    // of 2.0× and pixel pitch of 15.08 µm".
    if (name == "dlp9000-1x") return Dlp9000(7.54, "dlp9000-1x");
    if (name == "dlp9000-2x") return Dlp9000(15.08, "dlp9000-2x");
    std::string names;
    for (const auto& n : PrinterNames()) names += (names.empty() ? "" : ", ") + n;
    throw InvalidArgument(fmt::format(
        "unknown printer '{}': the named profiles are {} (or give a profile file)", name, names));
}

void CheckPrinterProfile(const PrinterProfile& p, std::string_view where) {
    auto resolution = [&](int v, const char* field) {
        if (v < 1 || v > 65535) {
            throw InvalidArgument(
                fmt::format("{}: {} = {} is outside [1, 65535] pixels", where, field, v));
        }
    };
    resolution(p.resolution_x, "resolution_x");
    resolution(p.resolution_y, "resolution_y");
    auto positive = [&](double v, const char* field) {
        if (!(std::isfinite(v) && v > 0)) {
            throw InvalidArgument(
                fmt::format("{}: {} = {} µm must be finite and > 0", where, field, v));
        }
    };
    positive(p.pixel_pitch_um, "pixel_pitch_um");
    positive(p.layer_um, "layer_um");
    auto non_negative = [&](double v, const char* field) {
        if (!(std::isfinite(v) && v >= 0)) {
            throw InvalidArgument(
                fmt::format("{}: {} = {} s must be finite and >= 0", where, field, v));
        }
    };
    non_negative(p.exposure_s, "exposure_s");
    non_negative(p.first_exposure_s, "first_exposure_s");
}

PrinterProfile ReadPrinterProfile(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw IoError(fmt::format("cannot open printer profile '{}'", path));
    PrinterProfile p;
    p.name = path;
    std::string line;
    int line_no = 0;
    bool any_field = false;
    while (std::getline(in, line)) {
        ++line_no;
        const std::size_t hash = line.find('#');
        if (hash != std::string::npos) line.resize(hash);
        const std::string_view text = Trim(line);
        if (text.empty()) continue;
        const std::size_t eq = text.find('=');
        if (eq == std::string_view::npos) {
            throw DataError(
                fmt::format("{}:{}: expected 'key = value', got '{}'", path, line_no, text));
        }
        const std::string key(Trim(text.substr(0, eq)));
        const std::string value(Trim(text.substr(eq + 1)));
        auto where = [&] { return fmt::format("{}:{}: {}", path, line_no, key); };
        auto number = [&]() {
            const auto v = ParseDouble(value);
            if (!v) throw DataError(fmt::format("{} = '{}' is not a number", where(), value));
            return *v;
        };
        auto integer = [&]() {
            const double v = number();
            if (v != std::floor(v) || std::abs(v) > 1e9) {
                throw DataError(fmt::format("{} = '{}' is not an integer", where(), value));
            }
            return static_cast<int>(v);
        };
        auto boolean = [&]() {
            if (value == "1" || value == "true" || value == "yes") return true;
            if (value == "0" || value == "false" || value == "no") return false;
            throw DataError(fmt::format("{} = '{}': expected true or false", where(), value));
        };
        if (key == "base") {
            if (any_field) {
                throw DataError(fmt::format("{}: 'base' must come before the other keys", where()));
            }
            const std::string keep_name = p.name;
            p = NamedPrinter(value);
            p.name = keep_name;
        } else if (key == "name") {
            p.name = value;
        } else if (key == "resolution_x") {
            p.resolution_x = integer();
        } else if (key == "resolution_y") {
            p.resolution_y = integer();
        } else if (key == "pixel_pitch_um") {
            p.pixel_pitch_um = number();
        } else if (key == "layer_um") {
            p.layer_um = number();
        } else if (key == "mirror_x") {
            p.mirror_x = boolean();
        } else if (key == "mirror_y") {
            p.mirror_y = boolean();
        } else if (key == "exposure_s") {
            p.exposure_s = number();
        } else if (key == "first_exposure_s") {
            p.first_exposure_s = number();
        } else if (key == "printer_model") {
            p.printer_model = value;
        } else {
            throw DataError(fmt::format(
                "{}: unknown key (allowed: base, name, resolution_x, resolution_y, "
                "pixel_pitch_um, layer_um, mirror_x, mirror_y, exposure_s, first_exposure_s, "
                "printer_model)",
                where()));
        }
        any_field = true;
    }
    if (in.bad()) throw IoError(fmt::format("cannot read printer profile '{}'", path));
    CheckPrinterProfile(p, path);
    return p;
}

}  // namespace microscatter::dlp
