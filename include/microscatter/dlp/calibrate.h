// Calibration of a resin's cure curve (thesis C4 §4.1–4.2): the images to
// print, and the fit of Eq 1 to measured voxel heights.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "microscatter/dlp/cure.h"
#include "microscatter/dlp/printer.h"

namespace microscatter::dlp {

enum class CalibrationKind {
    // C4 Fig. 9 left: a repeated linear gradient of all 256 gray values, black
    // to white along x, each value a band of `band_px` columns (for fitting Eq 1).
    kGradient,
    // C4 Fig. 9 right: the same bands holding f⁻¹ of a linear height ramp
    // (Eq 2 with the given curve): prints a linear slope when the curve fits.
    kLogGradient,
    // C4 Fig. 8: 36 repetitions (6 × 6) of a 1920 × 1920 µm cell of four
    // black-and-white checkerboards (squares of 2, 4, 8 and 16 pixels, one
    // per quadrant), repetition r lit at intensity (r + 1)/36 (the series of
    // LED amplitudes C4 prints; expose one sample per exposure time for the
    // other series).
    kChecker,
};

CalibrationKind ParseCalibrationKind(std::string_view text);  // gradient, log-gradient, checker

// The printer-sized layer image (row 0 at the top). InvalidArgument when the
// checker's 6 × 1920 µm does not fit the build area, or band_px < 1.
std::vector<std::uint8_t> CalibrationImage(CalibrationKind kind, const PrinterProfile& printer,
                                           const CureCurve& curve, int band_px = 4);

struct CureSample {
    double intensity;  // in [0, 1]
    double height_um;  // measured voxel height
};

// Reads "intensity,height_um" lines (a header line and '#' comments
// allowed); intensities above 1 are read as 8-bit gray values (/255).
// DataError naming the file and line for anything else.
std::vector<CureSample> ReadCureSamples(const std::string& path);

struct CureFit {
    CureCurve curve;
    double alpha_se_um = 0, beta_se_um = 0, gamma_se = 0;  // standard errors
    double rms_residual_um = 0;
    int samples_used = 0;  // those with height > 0 (Eq 1's cured branch)
    int iterations = 0;
};

// Least squares of Eq 1, h = α + β·ln(I − γ), over the samples with h > 0
// (Levenberg–Marquardt from the linear fit at γ = −0.01, keeping γ below the
// smallest intensity); standard errors from the residual variance and the
// inverse of JᵀJ. InvalidArgument for fewer than 4 usable samples or fewer
// than 3 distinct intensities.
CureFit FitCureCurve(const std::vector<CureSample>& samples);

}  // namespace microscatter::dlp
