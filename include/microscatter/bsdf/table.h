// A tabulated BSDF: the one internal representation the generator fills and
// every reader and exporter works from. Slices are indexed by incident
// direction and wavelength; each slice holds both hemispheres of outgoing
// bins (OutgoingGrid), split into the direct term (paths with one interaction:
// the term the wave-optics first bounce replaces, C5 Eqs 8 and 19) and the
// indirect term (two or more interactions), with a per-bin standard error.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "microscatter/bsdf/directions.h"

namespace microscatter::bsdf {

// Where the incident flux through the footprint went, as fractions of it (so
// they add to 1 for every material; thesis Eq 3.29's DSSF is
// reflected + transmitted, with the cosine of the projected solid angle that
// the printed equation omits).
struct EnergyTerms {
    // Reflected: back into the hemisphere the light came from (the upper one
    // for light from above); transmitted: into the other.
    double reflected_direct = 0.0;    // one interaction
    double reflected_indirect = 0.0;  // two or more
    double transmitted_direct = 0.0;  // one interaction
    double transmitted_indirect = 0.0;
    double absorbed = 0.0;       // conductor / mirror: 1 - F_r taken at hits
    double lost_sideways = 0.0;  // open boundary: left through a side
    double lost_depth = 0.0;     // more interactions (or periodic wraps) than allowed
    double missed = 0.0;         // crossed the slab without meeting the surface
    double not_traced = 0.0;     // mode GS: flux that met the surface again

    double reflected() const { return reflected_direct + reflected_indirect; }
    double transmitted() const { return transmitted_direct + transmitted_indirect; }
    double dssf() const { return reflected() + transmitted(); }
    double lost() const { return lost_sideways + lost_depth + missed; }
    double total() const { return dssf() + absorbed + lost() + not_traced; }
};

// The terms by name (as files and tools spell them), in their order above:
// for code that lists, writes or checks every term.
struct EnergyTermField {
    const char* name;
    double EnergyTerms::*member;
};
inline constexpr EnergyTermField kEnergyTermFields[] = {
    {"reflected_direct", &EnergyTerms::reflected_direct},
    {"reflected_indirect", &EnergyTerms::reflected_indirect},
    {"transmitted_direct", &EnergyTerms::transmitted_direct},
    {"transmitted_indirect", &EnergyTerms::transmitted_indirect},
    {"absorbed", &EnergyTerms::absorbed},
    {"lost_sideways", &EnergyTerms::lost_sideways},
    {"lost_depth", &EnergyTerms::lost_depth},
    {"missed", &EnergyTerms::missed},
    {"not_traced", &EnergyTerms::not_traced},
};

// How a slice's values are scaled when read (the raw values are always stored).
enum class Normalisation {
    kNone,  // raw: fractions of the incident flux per projected solid angle
    kDssf,  // divided by the DSSF, so reflected + transmitted = 1 (the thesis, §3.3.2)
};
std::string_view NormalisationName(Normalisation normalisation);  // "none", "dssf"
Normalisation ParseNormalisation(std::string_view name);

// The wave-optics modes' account of their first bounce (C5 §4 and Eq 20),
// as fractions of the incident flux; all zero in GS and GM.
struct WaveTerms {
    // The coherent part (the specular far field of the mean surface, see
    // Slice::coherent) in each hemisphere.
    double coherent_reflected = 0.0;
    double coherent_transmitted = 0.0;
    // Light of the first bounce toward directions where the surface masks
    // it: by wave optics (visibility toward ωo inverted) and by geometric
    // optics (mirror and refracted rays that meet the surface again, which
    // the multiple-scattering term carries on).
    double masked_wave = 0.0;
    double masked_geometric = 0.0;
    // C5 Eq 20's f_lost integrated over the slice: the masked diffracted
    // light the model omits (negative: the model double counts that much).
    double lost() const { return masked_wave - masked_geometric; }
    // The first bounce's energy by geometric optics (the path tracer's direct
    // terms before the wave result replaced them; 0 in WS, which traces none).
    double geometric_direct = 0.0;
    // Monte Carlo integrator: the energy of its noise floor as a fraction of
    // the incident flux (removed only in expectation); 0 when exact.
    double noise = 0.0;
    // The wave stage's cost for the slice's incident direction (all its
    // wavelengths together): phase evaluations (or samples), visibility rays
    // and seconds.
    double evaluations = 0.0;
    double rays = 0.0;
    double seconds = 0.0;
};

struct Slice {
    IncidentDirection incident;
    double wavelength_nm = 550.0;
    // 2·W·H values each (OutgoingGrid order), BSDF in 1/sr, raw.
    std::vector<float> direct;
    std::vector<float> indirect;
    std::vector<float> standard_error;  // of direct + indirect, per bin
    // Modes WS and WM (else empty): the part of `direct` that is coherent
    // (C5 §4), the specular far field of the mean surface; the incoherent
    // (diffracted) part is direct − coherent, whose sum over the specular
    // peak is exact, not bin by bin (the fields' cross term).
    std::vector<float> coherent;
    WaveTerms wave;
    EnergyTerms energy;
    EnergyTerms energy_standard_error;
    std::uint64_t samples = 0;
    std::uint64_t rays = 0;
    double seconds = 0.0;
    // Relative standard error reached: of the slice's DSSF, and the largest
    // over its peak bins (bins within a factor 2 of the maximum).
    double relative_error_dssf = 0.0;
    double relative_error_peak = 0.0;
    // Factor applied by readers for the table's normalisation (1 for kNone).
    double normalisation_factor = 1.0;

    // direct + indirect of one bin (raw).
    double Value(std::size_t bin) const { return double(direct[bin]) + double(indirect[bin]); }
};

// Everything a result says about how it was made.
struct BsdfMetadata {
    std::string generator;  // "microscatter bsdfgen 0.1.0"
    std::string created;    // ISO 8601 UTC
    std::string command_line;
    std::string geometry_source;  // file name or generator with parameters
    std::string geometry_hash;    // hex FNV-1a 64 of positions and triangles
    std::uint64_t triangle_count = 0;
    double tile_width_um = 0.0;
    double tile_height_um = 0.0;
    double height_um = 0.0;  // z extent
    std::string material;    // spec
    std::string material_description;
    Mode mode = Mode::kGM;
    Boundary boundary = Boundary::kPeriodic;
    std::string backend;  // "embree" / "opencl" and device
    std::uint64_t seed = 1;
    int max_depth = 100;
    Normalisation normalisation = Normalisation::kNone;
    // True when the result does not depend on wavelength (one slice stands
    // for all): a wavelength-independent material in geometric optics.
    bool achromatic = false;
    std::string notes;  // the tool's choices and warnings, one per line
};

class BsdfTable {
  public:
    BsdfMetadata metadata;
    OutgoingGrid grid;
    std::vector<double> wavelengths_nm;  // strictly increasing
    std::vector<IncidentDirection> incident;
    // incident.size() × wavelengths_nm.size(), incident-major.
    std::vector<Slice> slices;

    std::size_t SliceIndex(std::size_t incident_index, std::size_t wavelength_index) const {
        return incident_index * wavelengths_nm.size() + wavelength_index;
    }
    const Slice& At(std::size_t incident_index, std::size_t wavelength_index) const {
        return slices.at(SliceIndex(incident_index, wavelength_index));
    }
    Slice& At(std::size_t incident_index, std::size_t wavelength_index) {
        return slices.at(SliceIndex(incident_index, wavelength_index));
    }
    // DataError naming the first inconsistency (sizes, order, NaN) unless the
    // table is well formed.
    void Validate() const;
};

// One setting a run's result depends on, named as the tool's option
// ("--samples", "100000"): what resumed runs and merged shards must share.
struct RunSetting {
    std::string name;
    std::string value;
};

// What a run computed, as 16 hex digits (FNV-1a 64): the grid, wavelengths,
// incident directions, geometry hash, material, mode and seed, and every
// slice's bins, energy and wave terms and sample counts; not what varies from
// one run of the same computation to the next (timings, date, command line,
// backend device, notes). Two tables with the same digest hold the same
// result bit for bit: how distributed, sharded and resumed runs are checked
// against a one-process run.
std::string ResultDigest(const BsdfTable& table);

}  // namespace microscatter::bsdf
