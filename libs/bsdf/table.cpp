// BsdfTable's consistency checks and the normalisation names.
#include "microscatter/bsdf/table.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "microscatter/core/error.h"
#include "microscatter/core/strings.h"
#include "table_internal.h"

namespace microscatter::bsdf {

namespace {

// The energy fractions are estimates of fractions of the incident flux: finite
// and non-negative (their sum is checked by the generator's tests, not here:
// a table read from a file keeps whatever it held).
void CheckEnergy(const EnergyTerms& e, const std::string& where) {
    for (const EnergyTermField& term : kEnergyTermFields) {
        const double value = e.*term.member;
        if (!std::isfinite(value) || value < 0.0) {
            throw DataError(
                fmt::format("{}.{} is {}; must be finite and >= 0", where, term.name, value));
        }
    }
}

void CheckBins(const std::vector<float>& bins, std::size_t expected, const std::string& where) {
    if (bins.size() != expected) {
        throw DataError(
            fmt::format("{} holds {} values; the grid needs {}", where, bins.size(), expected));
    }
    for (std::size_t k = 0; k < bins.size(); ++k) {
        if (!std::isfinite(bins[k]) || bins[k] < 0.0f) {
            throw DataError(fmt::format("{}[{}] is {}; must be finite and >= 0 (bin {} of {})",
                                        where, k, bins[k], k, expected));
        }
    }
}

bool SameIncident(const IncidentDirection& a, const IncidentDirection& b) {
    return a.theta_deg == b.theta_deg && a.phi_deg == b.phi_deg && a.from_below == b.from_below;
}

}  // namespace

std::string_view NormalisationName(Normalisation normalisation) {
    switch (normalisation) {
        case Normalisation::kNone:
            return "none";
        case Normalisation::kDssf:
            return "dssf";
    }
    return "none";
}

Normalisation ParseNormalisation(std::string_view name) {
    const std::string lower = ToLower(name);
    if (lower == "none") return Normalisation::kNone;
    if (lower == "dssf") return Normalisation::kDssf;
    throw InvalidArgument(
        fmt::format("unknown normalisation '{}'; allowed: none, dssf", std::string(name)));
}

namespace detail {

void ValidateSlice(const Slice& s, const OutgoingGrid& grid, const std::string& where,
                   bool with_bins) {
    const std::size_t bins = with_bins ? grid.bin_count() : 0;
    CheckBins(s.direct, bins, where + ".direct");
    CheckBins(s.indirect, bins, where + ".indirect");
    CheckBins(s.standard_error, bins, where + ".standard_error");
    // The wave modes' coherent part: none, or one value per bin.
    if (!s.coherent.empty()) CheckBins(s.coherent, bins, where + ".coherent");
    for (const double v : {s.wave.coherent_reflected, s.wave.coherent_transmitted,
                           s.wave.masked_wave, s.wave.masked_geometric}) {
        if (!std::isfinite(v) || v < 0.0) {
            throw DataError(
                fmt::format("{}.wave has a term {}; must be finite and >= 0", where, v));
        }
    }
    if (!std::isfinite(s.wavelength_nm) || s.wavelength_nm <= 0.0) {
        throw DataError(
            fmt::format("{}.wavelength_nm is {}; must be finite and > 0", where, s.wavelength_nm));
    }
    CheckEnergy(s.energy, where + ".energy");
    CheckEnergy(s.energy_standard_error, where + ".energy_standard_error");
    const struct {
        const char* name;
        double value;
    } scalars[] = {{"seconds", s.seconds},
                   {"relative_error_dssf", s.relative_error_dssf},
                   {"relative_error_peak", s.relative_error_peak},
                   {"normalisation_factor", s.normalisation_factor}};
    for (const auto& scalar : scalars) {
        if (!std::isfinite(scalar.value) || scalar.value < 0.0) {
            throw DataError(fmt::format("{}.{} is {}; must be finite and >= 0", where, scalar.name,
                                        scalar.value));
        }
    }
}

void ValidateTable(const BsdfTable& table, bool with_bins) {
    const OutgoingGrid& grid = table.grid;
    const std::vector<double>& wavelengths_nm = table.wavelengths_nm;
    const std::vector<IncidentDirection>& incident = table.incident;
    // The same limits as OutgoingGrid::Validate, restated so that a table read
    // from a file gives a DataError rather than an InvalidArgument.
    if (grid.width < 1 || grid.width > 8192 || grid.height < 1 || grid.height > 8192) {
        throw DataError(fmt::format("grid is {} x {} bins; width and height must be in [1, 8192]",
                                    grid.width, grid.height));
    }
    if (wavelengths_nm.empty()) throw DataError("the table has no wavelengths");
    for (std::size_t w = 0; w < wavelengths_nm.size(); ++w) {
        const double nm = wavelengths_nm[w];
        if (!std::isfinite(nm) || nm <= 0.0) {
            throw DataError(fmt::format("wavelengths_nm[{}] is {}; must be finite and > 0", w, nm));
        }
        if (w > 0 && !(nm > wavelengths_nm[w - 1])) {
            throw DataError(fmt::format(
                "wavelengths_nm[{}] = {} does not follow wavelengths_nm[{}] = {}; they must be "
                "strictly increasing",
                w, nm, w - 1, wavelengths_nm[w - 1]));
        }
    }
    if (incident.empty()) throw DataError("the table has no incident directions");
    for (std::size_t k = 0; k < incident.size(); ++k) {
        const IncidentDirection& d = incident[k];
        if (!std::isfinite(d.theta_deg) || d.theta_deg < 0.0 || d.theta_deg >= 90.0 ||
            !std::isfinite(d.phi_deg)) {
            throw DataError(fmt::format(
                "incident[{}] is (theta {}, phi {}) deg; theta must be in [0, 90) and phi finite",
                k, d.theta_deg, d.phi_deg));
        }
    }
    const std::size_t expected_slices = incident.size() * wavelengths_nm.size();
    if (table.slices.size() != expected_slices) {
        throw DataError(fmt::format(
            "the table holds {} slices; {} incident directions x {} wavelengths need {}",
            table.slices.size(), incident.size(), wavelengths_nm.size(), expected_slices));
    }
    for (std::size_t k = 0; k < table.incident.size(); ++k) {
        for (std::size_t w = 0; w < table.wavelengths_nm.size(); ++w) {
            const Slice& s = table.At(k, w);
            const std::string where = fmt::format("slice (incident {}, wavelength {})", k, w);
            if (!SameIncident(s.incident, table.incident[k])) {
                throw DataError(fmt::format(
                    "{} has incident direction (theta {}, phi {}, from_below {}); the table "
                    "lists (theta {}, phi {}, from_below {})",
                    where, s.incident.theta_deg, s.incident.phi_deg, s.incident.from_below,
                    table.incident[k].theta_deg, table.incident[k].phi_deg,
                    table.incident[k].from_below));
            }
            if (s.wavelength_nm != table.wavelengths_nm[w]) {
                throw DataError(fmt::format("{} is at {} nm; the table lists {} nm", where,
                                            s.wavelength_nm, table.wavelengths_nm[w]));
            }
            ValidateSlice(s, table.grid, where, with_bins);
        }
    }
}

}  // namespace detail

void BsdfTable::Validate() const { detail::ValidateTable(*this, true); }

namespace {

// FNV-1a 64 over bytes as fed.
class Fnv1a {
  public:
    void Bytes(const void* data, std::size_t size) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (std::size_t k = 0; k < size; ++k) {
            hash_ ^= p[k];
            hash_ *= 1099511628211ull;
        }
    }
    template <typename T>
    void Value(const T& value) {
        Bytes(&value, sizeof value);
    }
    template <typename T>
    void Values(const std::vector<T>& values) {
        Value(values.size());
        Bytes(values.data(), values.size() * sizeof(T));
    }
    void Text(const std::string& text) {
        Value(text.size());
        Bytes(text.data(), text.size());
    }
    std::uint64_t hash() const { return hash_; }

  private:
    std::uint64_t hash_ = 14695981039346656037ull;
};

void FeedEnergy(Fnv1a& h, const EnergyTerms& e) {
    for (const EnergyTermField& term : kEnergyTermFields) h.Value(e.*term.member);
}

}  // namespace

std::string ResultDigest(const BsdfTable& table) {
    Fnv1a h;
    const BsdfMetadata& m = table.metadata;
    h.Text(m.geometry_hash);
    h.Text(m.material);
    h.Value(int(m.mode));
    h.Value(int(m.boundary));
    h.Value(m.seed);
    h.Value(m.max_depth);
    h.Value(int(m.normalisation));
    h.Value(table.grid.width);
    h.Value(table.grid.height);
    h.Values(table.wavelengths_nm);
    h.Value(table.incident.size());
    for (const IncidentDirection& d : table.incident) {
        h.Value(d.theta_deg);
        h.Value(d.phi_deg);
        h.Value(d.from_below);
    }
    h.Value(table.slices.size());
    for (const Slice& s : table.slices) {
        h.Values(s.direct);
        h.Values(s.indirect);
        h.Values(s.standard_error);
        h.Values(s.coherent);
        FeedEnergy(h, s.energy);
        FeedEnergy(h, s.energy_standard_error);
        for (const double v :
             {s.wave.coherent_reflected, s.wave.coherent_transmitted, s.wave.masked_wave,
              s.wave.masked_geometric, s.wave.geometric_direct, s.wave.noise, s.relative_error_dssf,
              s.relative_error_peak, s.normalisation_factor}) {
            h.Value(v);
        }
        h.Value(s.samples);
    }
    return fmt::format("{:016x}", h.hash());
}

}  // namespace microscatter::bsdf
