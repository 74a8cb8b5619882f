// The contrast study of C3 (§4–5, Figs 7–8; Regi et al.'s experiment): a
// ridged sample photographed before and after rotation about its normal, the
// light fixed at θl from the camera.
//
// Geometry (C3 gives no coordinates; these are the assumptions, in the world
// frame of slice.h). The light sits θl from the camera axis, towards +y; the
// rig (camera and light together, as on Regi et al.'s microscope) tilts by θc.
//  - TiltPlane::kAcross (default): the rig tilts about the y axis, across the
//    light's offset: ωc = (sin θc, 0, cos θc), ωl = cos θl ωc + sin θl ŷ.
//  - TiltPlane::kAlong: it tilts within the camera–light plane (y–z):
//    ωc = (0, sin θc, cos θc), ωl = (0, sin(θc + θl), cos(θc + θl)).
// Only kAcross reproduces C3's finding that contrast peaks at θc = 0 and falls
// with tilt: along the light's plane, a tilt of ±(θr − θl/2) brings the mirror
// direction of the pitch facets (φs = 0 or 180) back into the camera, so the
// contrast peaks away from 0 (docs/tools/brdf.md). The sample's rotation φs is
// that of model.h: at φs = 0 the ridges run along x and the pitch normal tilts
// towards +y, the light's side, so θr = θl/2 sends the mirror reflection of the
// light straight into an untilted camera (C3's explanation of its θr = 5°
// optimum).
//
// Radiant exposure, up to the unknown scale k (irradiance × exposure time):
//   H(θr, θc, φs) = f(ωl, ωc) cos θl,n   with cos θl,n = ωl·n,
// f the ridged BRDF of Eq 6 in the rotated frame. C3 evaluates "the difference
// between the measurements at positions 0° and 90° and between 90° and 180°";
// since H is known only up to k, contrasts here are those differences divided
// by the largest exposure of the whole study (so the brightest configuration
// is 1, and every contrast lies in [0, 1]):
//   C(θr, θc, a–b) = |H(θr, θc, a) − H(θr, θc, b)| / max H.
// The mean contrast per value of one parameter averages C over all values of
// the other two, as Fig. 8 does (the φs panel has one entry per pair).
#pragma once

#include <string>
#include <vector>

#include "microscatter/brdf/brdf.h"
#include "microscatter/brdf/ridged.h"

namespace microscatter::brdf {

enum class TiltPlane { kAcross, kAlong };

// α = 0.05 (both), η = 1.5, ρd = 0.5.
RidgedParams DefaultContrastSurface();

struct ContrastStudyOptions {
    double theta_l_deg = 10.0;  // light–camera angle
    TiltPlane tilt_plane = TiltPlane::kAcross;
    std::vector<double> camera_tilts_deg = {-20, -10, 0, 10, 20};  // θc
    std::vector<double> rotations_deg = {0, 90, 180};              // φs; pairs of neighbours
    std::vector<double> ridge_angles_deg = {5, 10, 15, 20};        // θr
    // The sample's roughness, index and ρd; its theta_r_deg is replaced by
    // each of ridge_angles_deg. α = 0.05: C3 does not state its roughness; C3's
    // three findings hold for α ≤ 0.08 here and the first fails above
    // (docs/tools/brdf.md).
    RidgedParams surface = DefaultContrastSurface();
    double wavelength_nm = 550.0;
};

// InvalidArgument naming the field: θl outside [0, 90), fewer than 2
// rotations, an empty list, a camera or light below the horizon
// (|θc| ≥ 90, or for kAlong |θc + θl| ≥ 90), and the surface's parameters as RidgedBrdf checks
// them.
void ValidateContrastStudy(const ContrastStudyOptions& options);

struct ContrastStudyResult {
    ContrastStudyOptions options;
    // exposure[r][c][s]: H for ridge angle r, camera tilt c, rotation s,
    // divided by max_exposure (so the largest is 1).
    std::vector<std::vector<std::vector<double>>> exposure;
    double max_exposure = 0.0;  // the largest H, in the units of f·cos (1/sr)
    // contrast[r][c][p]: C for pair p = (rotations[p], rotations[p + 1]).
    std::vector<std::vector<std::vector<double>>> contrast;
    std::vector<double> mean_by_tilt;     // per θc: mean over θr and pairs
    std::vector<double> mean_by_ridge;    // per θr: mean over θc and pairs
    std::vector<double> mean_by_pair;     // per pair: mean over θr and θc
    std::vector<std::string> pair_names;  // "0-90", "90-180"

    // C3's findings (§5), checked on the means: the largest tilt mean at
    // θc = 0, the largest ridge mean at θr = 5°, the first pair's mean above
    // the second's. False when the study lacks the value in question.
    bool highest_at_zero_tilt = false;
    bool highest_at_smallest_ridge = false;
    bool first_pair_stronger = false;
};

ContrastStudyResult RunContrastStudy(const ContrastStudyOptions& options);

// C4 §5 (Figs 13–14): a smiley printed with one anisotropic pattern in two
// orthogonal orientations (face and background) under a light circling the
// sample. For each light azimuth φl the exposures of the two orientations,
//   H0 = f(ωl, ωc) cos θl,n at φs = 0 and H90 at φs = 90° (model.h),
// and their contrast |H0 − H90| / max H, max H the pattern's brightest
// exposure of the study (as C3's study normalises; scale-free, so patterns of
// different brightness compare, and both orientations dark is no contrast,
// which Michelson's |H0 − H90| / (H0 + H90) would make 1). C4 gives
// neither the light's polar angle nor the camera's: the camera looks straight
// down and the light stands at light_theta_deg, assumptions stated in
// docs/tools/brdf.md.
struct OrientationContrastOptions {
    double camera_theta_deg = 0.0;  // [0, 90)
    double camera_phi_deg = 0.0;
    double light_theta_deg = 30.0;  // [0, 90)
    std::vector<double> light_azimuths_deg = {0, 45, 90, 135, 180, 225, 270, 315};
    double wavelength_nm = 550.0;
};

// InvalidArgument naming the field for anything outside the ranges above or
// an empty azimuth list.
void ValidateOrientationContrast(const OrientationContrastOptions& options);

struct OrientationContrastResult {
    OrientationContrastOptions options;
    std::string model;                // Brdf::Describe()
    std::vector<double> exposure_0;   // H at φs = 0 per azimuth, 1/sr
    std::vector<double> exposure_90;  // H at φs = 90°
    std::vector<double> contrast;     // |H0 − H90| / max_exposure per azimuth
    double max_exposure = 0.0;        // the largest H, 1/sr
    double mean_contrast = 0.0;       // over the azimuths
    double peak_contrast = 0.0;       // the largest over the azimuths
};

OrientationContrastResult RunOrientationContrast(const Brdf& brdf,
                                                 const OrientationContrastOptions& options);

}  // namespace microscatter::brdf
