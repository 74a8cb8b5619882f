// The RGL ".bsdf" tensor file (docs/formats/rgl.md): the adaptive
// parameterisation of Dupuy & Jakob 2018 that Mitsuba 3's `measured` BSDF and
// pbrt-v4's `measured` material load. A writer that resamples the front
// reflection of a TabulatedBsdf at the nodes of the file's VNDF warp, and a
// reader that repeats the loaders' checks and evaluates the file the way
// pbrt-v4's MeasuredBxDF::f does.
//
// Directions follow the project frame (z the macro normal, pointing away from
// the surface). The file conditions everything on one direction, which this
// header calls wi: the table's incident direction. pbrt-v4 and Mitsuba 3 put
// their camera-side direction there (pbrt's wo, Mitsuba's si.wi), so a
// renderer reads f(wi → wo) of the table as f(camera, light); the two agree by
// reciprocity, which a simulated table holds up to its noise.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "microscatter/bsdf/table.h"
#include "microscatter/bsdf/tabulated.h"
#include "microscatter/spectral/colour.h"

namespace microscatter::bsdf {

struct RglOptions {
    // n: every 2D grid of the file is n × n nodes (ndf, sigma, the VNDF warp,
    // and the luminance and spectra in the warp's sample space). The error
    // between nodes falls as 1/n² (on a GGX table, α 0.3, the median relative
    // error over the hemisphere is 0.9 %, 0.17 %, 0.05 % at n = 16, 32, 64);
    // 32 keeps a spectral isotropic file of 9 incident angles and 8
    // wavelengths at 0.4 MB, an anisotropic one of 9 × 13 azimuths at 5 MB.
    // 4 <= n <= 512.
    int warp_resolution = 32;
    // Incident polar angles: 0 takes the table's own θ values (the loaders
    // then interpolate between the same angles as TabulatedBsdf), N >= 1
    // spreads N uniformly over the table's [θ_min, θ_max].
    int theta_i_count = 0;
    // Incident azimuths: 0 takes the table's own. An isotropic table (one
    // azimuth) gets the single value φ = 0, which both loaders read as
    // isotropic (they rotate by the camera azimuth); N must then be 0 or 1. A
    // θ × φ grid gets its azimuths mapped to [-180°, 180°] plus both ends
    // (the loaders require the full circle and do not wrap), or N >= 3
    // uniform azimuths over [-180°, 180°] (N <= 2 would read as isotropic);
    // the ends are the float32 values just inside ±π, which atan2 reaches.
    int phi_i_count = 0;
    // Weights of the wavelengths in the `luminance` field (the loaders'
    // importance sampling only; it never changes a value) and in the NDF's
    // backscatter average.
    spectral::Illuminant illuminant = spectral::Illuminant::kD65;
    // The file's `description` field; empty: the table's geometry source,
    // material and mode.
    std::string description;

    // InvalidArgument naming the option and its range.
    void Validate() const;
};

// Refuses, before any work, a table the file cannot hold: no slice for light
// from above, incident directions from above that are neither a θ list at
// one azimuth nor a full θ × φ grid (a Klems basis, say), or options that do
// not fit the table. The message names what to run instead. Works on a
// summary (ReadBsdfSummary) as well as on a full table.
void CheckRglExportable(const BsdfTable& summary, const RglOptions& options);

// Writes the front reflection (light from above, outgoing into the upper
// hemisphere) of `bsdf` as an RGL tensor file, atomically (temporary file,
// then rename). Transmission, the direct/indirect split and the standard
// errors are not part of the format. Refusals as CheckRglExportable, thrown
// before anything is written; IoError naming the path if it cannot be.
void WriteRglFile(const std::string& path, const TabulatedBsdf& bsdf, const RglOptions& options);

// True when the file starts with the tensor file's magic "tensor_file\0"
// (bsdfgen's own .bsdf files are OpenEXR and start otherwise). False for a
// file that cannot be opened or is shorter than the magic.
bool LooksLikeRglFile(const std::string& path);

// The tensor file's element types, with the codes the format stores.
enum class TensorDtype : std::uint8_t {
    kUInt8 = 1,
    kInt8,
    kUInt16,
    kInt16,
    kUInt32,
    kInt32,
    kUInt64,
    kInt64,
    kFloat16,
    kFloat32,
    kFloat64,
};
std::string_view TensorDtypeName(TensorDtype dtype);  // "uint8", ..., "float32"
std::size_t TensorDtypeSize(TensorDtype dtype);       // bytes per element

// An RGL tensor file as the loaders see it.
class RglFile {
  public:
    struct Field {
        std::string name;
        TensorDtype dtype = TensorDtype::kFloat32;
        std::vector<std::uint64_t> shape;
        std::uint64_t offset = 0;        // of the data, from the start of the file
        std::vector<std::uint8_t> data;  // little-endian, C order
        std::size_t element_count() const;
        // The data as float32 values; DataError unless dtype is float32.
        std::vector<float> AsFloats() const;
    };

    // Reads and checks the file as the loaders do: magic, version 1.0, the
    // field table (names, dtypes, shapes, offsets inside the file), then the
    // fields a measured BSDF needs with their ndim, dtype and shapes, the
    // jacobian flag, increasing θ_i, φ_i and wavelengths, and the full φ
    // range of an anisotropic file. IoError if it cannot be opened, DataError
    // naming the file and what is wrong otherwise.
    static RglFile Read(const std::string& path);

    const std::string& path() const { return path_; }
    int version_major() const { return version_major_; }
    int version_minor() const { return version_minor_; }
    // In the order of the field table.
    const std::vector<Field>& fields() const { return fields_; }
    bool has_field(const std::string& name) const;
    // DataError naming the file and field if absent.
    const Field& field(const std::string& name) const;

    std::string description() const;
    bool isotropic() const;  // φ_i holds at most 2 values (the loaders' rule)
    const std::vector<float>& theta_i_rad() const;
    const std::vector<float>& phi_i_rad() const;
    const std::vector<float>& wavelengths_nm() const;

    // f(wi → wo, λ) in 1/sr, as pbrt-v4's MeasuredBxDF::f computes it with
    // (its wo, its wi) = (wi, wo): the half vector's VNDF-warp inverse, the
    // spectra bilinear in the warp's sample space and linear in φ_i, θ_i and
    // λ (clamped at the ends), times ndf / (4·sigma·cos θo). A pair in the
    // lower hemisphere is mirrored into the upper one (pbrt's rule; Mitsuba 3
    // returns 0 there); 0 for a pair on opposite sides. Unit vectors.
    double Eval(const Direction& wi, const Direction& wo, double wavelength_nm) const;

    // The outgoing direction of point s ∈ [0, 1]² of the VNDF warp's sample
    // space for wi (the loaders' vndf.Sample, then the mirror reflection of
    // wi): the grid of stored spectra is the image of s = (i, j)/(n − 1).
    // Empty below the horizon.
    std::optional<Direction> WarpPointToOutgoing(const Direction& wi, double s0, double s1) const;
    // Its inverse (the loaders' vndf.Invert of the half vector): where in the
    // sample space the spectra are interpolated for (wi, wo). Upper hemisphere.
    std::array<double, 2> OutgoingToWarpPoint(const Direction& wi, const Direction& wo) const;

    // ∫ Eval(wi, wo, λ)·cos θo dωo over the upper hemisphere, through Eval:
    // a midpoint rule of samples² points in the VNDF warp's sample space,
    // each weighted by the warp's density (so the quadrature follows the lobe).
    double HemisphericalReflectance(const Direction& wi, double wavelength_nm,
                                    int samples = 64) const;

    // What a loader would see: the fields with dtypes, shapes and offsets, θ_i,
    // φ_i, the wavelengths, isotropy, and the hemispherical reflectance per
    // incident direction of the file and wavelength (through Eval).
    std::string Summary() const;

  private:
    struct Model;
    std::string path_;
    int version_major_ = 0;
    int version_minor_ = 0;
    std::vector<Field> fields_;
    std::shared_ptr<const Model> model_;
};

}  // namespace microscatter::bsdf
