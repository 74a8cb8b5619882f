// Printer profiles: what the slicer needs to know about a DLP printer's
// projector and build platform. Lengths in µm.
//
// The build plane is the projector's image: resolution_x × resolution_y pixels
// of pixel_pitch_um, so the build area is resolution_x·pitch by
// resolution_y·pitch. Layer images are written with row 0 at the top, looking
// down on the build platform from +z (x to the right, y up), then mirrored as
// the profile says.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace microscatter::dlp {

struct PrinterProfile {
    std::string name = "custom";
    int resolution_x = 2560;  // pixels along x (image width)
    int resolution_y = 1600;  // pixels along y (image height)
    double pixel_pitch_um = 7.54;
    double layer_um = 18.0;
    bool mirror_x = false;  // flip the images left-right (a projector seen through a mirror)
    bool mirror_y = false;  // flip them top-bottom
    // Written to the SL1 archive's config.ini (the printer's own use).
    double exposure_s = 8.0;
    double first_exposure_s = 35.0;
    std::string printer_model = "SL1";

    double build_width_um() const { return resolution_x * pixel_pitch_um; }
    double build_height_um() const { return resolution_y * pixel_pitch_um; }
};

// The named profiles:
//   dlp9000-1x  C4's printer: a Visitech projector with a DLP9000 chipset,
//               2560×1600 at 7.54 µm with the 1.0× lens, 18 µm layers (C4 §4.1)
//   dlp9000-2x  the same with the 2.0× lens: 15.08 µm pixels
// InvalidArgument listing the names for an unknown one.
PrinterProfile NamedPrinter(std::string_view name);
std::vector<std::string> PrinterNames();

// A profile file: `key = value` lines ('#' comments), keys as the fields
// above (name, resolution_x, resolution_y, pixel_pitch_um, layer_um, mirror_x,
// mirror_y, exposure_s, first_exposure_s, printer_model), optionally
// `base = <named profile>` first to start from one. DataError naming the file,
// line and key for an unknown key or a bad value; the result is checked
// (CheckPrinterProfile).
PrinterProfile ReadPrinterProfile(const std::string& path);

// InvalidArgument naming the field, its value and the allowed range unless:
// resolutions in [1, 65535], pitch and layer finite and > 0, exposures ≥ 0.
void CheckPrinterProfile(const PrinterProfile& profile, std::string_view where = "printer profile");

}  // namespace microscatter::dlp
