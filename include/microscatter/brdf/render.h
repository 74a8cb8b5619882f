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

// C4 Fig. 13: four smileys, one per quadrant of the quad, each printed with
// one anisotropic pattern in two orthogonal orientations: the face (a disc
// less two eyes and a mouth, InSmileyFace) at the quadrant's orientation, the
// rest of the quadrant at that + 90°. The quadrants (−x, +y) and (+x, −y)
// (one diagonal) use `diagonal` (C4: the sinusoid, λu = 150, λv = 50 µm),
// the other two `antidiagonal` (the ridges, θr = 10°); the +y quadrants'
// faces have the sample rotation phi_s_deg, the −y quadrants' faces
// phi_s_deg + 90° (C4's swapped λu, λv and orthogonal ridges). C4 shows only
// photos: the layout of the faces is an assumption. checker_squares is not
// used; camera, light, size and supersampling as RenderChecker.
RadianceImage RenderSmileys(const Brdf& diagonal, const Brdf& antidiagonal,
                            const CheckerRenderOptions& options);

// The smiley's face in a tile's coordinates (tx, ty) ∈ [0, 1]² (ty upwards
// in the picture; RenderSmileys puts the face's up at −y, the picture's top
// in the default view, camera_phi_deg = 90): inside the disc of radius 0.42 about the centre,
// outside the eyes (radius 0.07 at (0.36, 0.62) and (0.64, 0.62)) and the mouth (the arc 0.2 < r <
// 0.27 below ty = 0.42).
bool InSmileyFace(double tx, double ty);

}  // namespace microscatter::brdf
