// A picture of a quad whose squares alternate between two orthogonal sample
// rotations, a checkerboard of orthogonally oriented ridges (C3 Fig. 2, C4
// Fig. 14), lit by a directional light and seen by a pinhole camera.
//
// Scene (world frame of slice.h, lengths in units of the quad's side): the
// quad [-½, ½]² in the plane z = 0, rotated by quad_rotation_deg about z; its
// squares (checker_squares per side) have the sample rotation phi_s_deg and
// phi_s_deg + 90° alternately (plus the quad's rotation). The camera looks at
// the quad's centre from the direction (θc, φc) at camera_distance, with a
// vertical field of view that fits the quad; the light is directional from
// (θl, φl), irradiance 1 perpendicular to the beam. A pixel is the radiance
// f(ωl, ωo) cos θl,n of the quad point it sees (supersample² rays a pixel,
// averaged), 0 off the quad.
#pragma once

#include <vector>

#include "microscatter/brdf/brdf.h"

namespace microscatter::brdf {

struct CheckerRenderOptions {
    int width = 512;          // pixels, [1, 8192]
    int height = 512;         // pixels, [1, 8192]
    int checker_squares = 4;  // squares per side, [1, 1024]
    double phi_s_deg = 0.0;   // rotation of the even squares' samples
    double quad_rotation_deg = 0.0;
    double camera_theta_deg = 0.0;  // [0, 90)
    double camera_phi_deg = 90.0;
    double camera_distance = 3.0;   // > 1
    double light_theta_deg = 10.0;  // [0, 90)
    double light_phi_deg = 90.0;
    int supersample = 2;  // [1, 16]
    double wavelength_nm = 550.0;
};

// InvalidArgument naming the field for anything outside the ranges above.
void ValidateCheckerRender(const CheckerRenderOptions& options);

// Linear radiance, width × height, row 0 at the top of the picture.
struct RadianceImage {
    int width = 0;
    int height = 0;
    std::vector<float> radiance;
};

RadianceImage RenderChecker(const Brdf& brdf, const CheckerRenderOptions& options);

}  // namespace microscatter::brdf
