// TabulatedBsdf: a BsdfTable as a renderer's BSDF (docs/formats/bsdf.md,
// "Reading a table"). Directions point away from the surface; the bins are
// the orthographic projection of C5 Eq 11 (directions.h).
#include "microscatter/bsdf/tabulated.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <list>
#include <mutex>
#include <unordered_map>
#include <utility>

#include "microscatter/bsdf/file.h"
#include "microscatter/bsdf/folder.h"
#include "microscatter/core/error.h"

namespace microscatter::bsdf {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;
// Angles that differ by less than this are the same (the incident lists are
// typed by hand or computed as (k + ½)·90/n).
constexpr double kAngleToleranceDeg = 1e-9;

double Wrap360(double deg) {
    double wrapped = std::fmod(deg, 360.0);
    if (wrapped < 0.0) wrapped += 360.0;
    if (wrapped >= 360.0) wrapped -= 360.0;  // -tiny + 360 rounds to 360
    return wrapped;
}

// θ from the normal of the side the direction is on, and the azimuth from +x
// toward +y: the inverse of IncidentDirection::ToDirection.
double ThetaDeg(const Direction& d) {
    return std::acos(std::min(1.0, std::abs(d.z) / std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z))) *
           kDegPerRad;
}
double PhiDeg(const Direction& d) { return Wrap360(std::atan2(d.y, d.x) * kDegPerRad); }

Direction IncidentVector(const IncidentDirection& d) {
    const double theta = d.theta_deg / kDegPerRad;
    const double phi = d.phi_deg / kDegPerRad;
    const double z = std::cos(theta);
    return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
            d.from_below ? -z : z};
}

Direction RotateZ(const Direction& d, double angle_rad) {
    if (angle_rad == 0.0) return d;
    const double c = std::cos(angle_rad);
    const double s = std::sin(angle_rad);
    return {c * d.x - s * d.y, s * d.x + c * d.y, d.z};
}

// Index of the value in a sorted list within the tolerance, or -1.
int FindSorted(const std::vector<double>& sorted, double value) {
    for (std::size_t i = 0; i < sorted.size(); ++i) {
        if (std::abs(sorted[i] - value) <= kAngleToleranceDeg) return static_cast<int>(i);
    }
    return -1;
}

void InsertDistinct(std::vector<double>& sorted, double value) {
    if (FindSorted(sorted, value) >= 0) return;
    sorted.insert(std::upper_bound(sorted.begin(), sorted.end(), value), value);
}

// Linear weights of x between sorted knots, clamped at the ends: {lo, hi, t}
// with the value lo·(1 - t) + hi·t.
struct Bracket {
    std::size_t lo = 0;
    std::size_t hi = 0;
    double t = 0.0;
};
Bracket BracketClamped(const std::vector<double>& knots, double x) {
    if (knots.size() == 1 || x <= knots.front()) return {0, 0, 0.0};
    if (x >= knots.back()) return {knots.size() - 1, knots.size() - 1, 0.0};
    const std::size_t hi =
        static_cast<std::size_t>(std::upper_bound(knots.begin(), knots.end(), x) - knots.begin());
    const std::size_t lo = hi - 1;
    return {lo, hi, (x - knots[lo]) / (knots[hi] - knots[lo])};
}

// Periodic over [0, 360): the knots (increasing, in [0, 360), at least two)
// around φ, wrapping from the last to the first.
Bracket BracketPeriodic(const std::vector<double>& knots, double phi_deg) {
    const std::size_t n = knots.size();
    std::size_t lo = n - 1;
    for (std::size_t i = 0; i < n; ++i) {
        if (knots[i] <= phi_deg) lo = i;
    }
    const std::size_t hi = (lo + 1) % n;
    const double span = Wrap360(knots[hi] - knots[lo]);
    const double t = span > 0.0 ? Wrap360(phi_deg - knots[lo]) / span : 0.0;
    return {lo, hi, std::min(1.0, t)};
}

// The tent (hat) on [-1, 1]: the 1D basis function of linear interpolation
// between knots one unit apart, ∫ = 1.
double Tent(double t) { return std::max(0.0, 1.0 - std::abs(t)); }

// Inverse CDF of the tent: u in [0, 1) to t in [-1, 1).
double SampleTent(double u) {
    return u < 0.5 ? std::sqrt(2.0 * u) - 1.0 : 1.0 - std::sqrt(2.0 * (1.0 - u));
}

// splitmix64 (Steele, Lea & Flood 2014): fresh uniforms for a rejected draw,
// derived from the caller's so that Sample stays a function of u.
std::uint64_t SplitMix64(std::uint64_t& state) {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}
double ToUnit(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

// ∫_{-1}^{t} Tent.
double TentCdf(double t) {
    if (t <= -1.0) return 0.0;
    if (t <= 0.0) return 0.5 * (t + 1.0) * (t + 1.0);
    if (t < 1.0) return 1.0 - 0.5 * (1.0 - t) * (1.0 - t);
    return 1.0;
}

constexpr int kMaxSampleTries = 64;
// Midpoint columns for a tent's mass inside the disk (rim bins only); each
// column's part is exact, so the error is O(1/n²) but near x = ±1.
constexpr int kTentColumns = 256;

// The share of the tent Tent((x - cx)/dx)·Tent((y - cy)/dy)/(dx·dy) inside
// the unit disk.
double TentShareInDisk(double cx, double cy, double dx, double dy) {
    double inside = 0.0, all = 0.0;
    for (int a = 0; a < kTentColumns; ++a) {
        const double tx = -1.0 + 2.0 * (a + 0.5) / kTentColumns;
        const double x = cx + tx * dx;
        const double weight = Tent(tx);
        all += weight;
        if (std::abs(x) >= 1.0) continue;
        const double s = std::sqrt(1.0 - x * x);
        inside += weight * (TentCdf((s - cy) / dy) - TentCdf((-s - cy) / dy));
    }
    return inside / all;
}

}  // namespace

// A lazily opened folder's slices: read on first use, least recently used
// dropped beyond the byte limit.
class TabulatedBsdf::SliceCache {
  public:
    SliceCache(std::string path, std::size_t limit_bytes, std::size_t n_wavelengths)
        : path_(std::move(path)), limit_(limit_bytes), n_wavelengths_(n_wavelengths) {}

    std::shared_ptr<const SliceData> Get(const TabulatedBsdf& owner, std::size_t slice) {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            const auto it = entries_.find(slice);
            if (it != entries_.end()) {
                lru_.splice(lru_.begin(), lru_, it->second.position);
                return it->second.data;
            }
        }
        // Read outside the lock: other threads go on meanwhile (two threads
        // wanting the same slice may both read it; one copy is kept).
        const std::size_t k = slice / n_wavelengths_, w = slice % n_wavelengths_;
        std::shared_ptr<const SliceData> data =
            owner.MakeSliceData(ReadBsdfSlice(BsdfFolderSliceFile(path_, k), 0, w));
        const std::size_t bytes = Bytes(*data);
        std::lock_guard<std::mutex> lock(mutex_);
        const auto it = entries_.find(slice);
        if (it != entries_.end()) return it->second.data;
        ++loaded_;
        lru_.push_front(slice);
        entries_[slice] = Entry{data, lru_.begin(), bytes};
        bytes_ += bytes;
        while (bytes_ > limit_ && lru_.size() > 1) {
            const auto last = entries_.find(lru_.back());
            bytes_ -= last->second.bytes;
            entries_.erase(last);
            lru_.pop_back();
        }
        return data;
    }
    std::size_t loaded() const {
        std::lock_guard<std::mutex> lock(mutex_);
        return loaded_;
    }

  private:
    static std::size_t Bytes(const SliceData& d) {
        const Slice& s = d.slice;
        return sizeof(SliceData) +
               (s.direct.size() + s.indirect.size() + s.standard_error.size() + s.coherent.size()) *
                   sizeof(float) +
               d.cdf.size() * sizeof(double);
    }
    struct Entry {
        std::shared_ptr<const SliceData> data;
        std::list<std::size_t>::iterator position;
        std::size_t bytes = 0;
    };
    std::string path_;
    std::size_t limit_;
    std::size_t n_wavelengths_;
    mutable std::mutex mutex_;
    std::list<std::size_t> lru_;  // most recent first
    std::unordered_map<std::size_t, Entry> entries_;
    std::size_t bytes_ = 0;
    std::size_t loaded_ = 0;
};

TabulatedBsdf::TabulatedBsdf(BsdfTable table, bool apply_normalisation)
    : table_(std::move(table)), apply_normalisation_(apply_normalisation) {
    try {
        table_.Validate();
    } catch (const DataError& e) {
        throw InvalidArgument(fmt::format("TabulatedBsdf: {}", e.what()));
    }
    Prepare();
    // The bins move to slices_; the table keeps every slice's terms.
    slices_.reserve(table_.slices.size());
    for (Slice& slice : table_.slices) {
        Slice bins;
        bins.direct.swap(slice.direct);
        bins.indirect.swap(slice.indirect);
        bins.standard_error.swap(slice.standard_error);
        bins.coherent.swap(slice.coherent);
        slices_.push_back(MakeSliceData(std::move(bins)));
    }
}

TabulatedBsdf::TabulatedBsdf(BsdfTable summary, bool apply_normalisation,
                             std::shared_ptr<SliceCache> cache)
    : table_(std::move(summary)),
      apply_normalisation_(apply_normalisation),
      cache_(std::move(cache)) {
    Prepare();
}

TabulatedBsdf TabulatedBsdf::Open(const std::string& path, std::size_t cache_bytes,
                                  bool apply_normalisation) {
    if (!IsBsdfFolder(path)) return TabulatedBsdf(ReadBsdfFile(path), apply_normalisation);
    BsdfTable summary = ReadBsdfSummary(path);
    auto cache = std::make_shared<SliceCache>(path, cache_bytes, summary.wavelengths_nm.size());
    return TabulatedBsdf(std::move(summary), apply_normalisation, std::move(cache));
}

std::size_t TabulatedBsdf::slices_loaded() const { return cache_ ? cache_->loaded() : 0; }

std::shared_ptr<const TabulatedBsdf::SliceData> TabulatedBsdf::Data(std::size_t slice) const {
    return cache_ ? cache_->Get(*this, slice) : slices_[slice];
}

std::shared_ptr<const TabulatedBsdf::SliceData> TabulatedBsdf::MakeSliceData(Slice slice) const {
    auto data = std::make_shared<SliceData>();
    data->slice = std::move(slice);
    std::vector<double>& cdf = data->cdf;
    const std::size_t per_hemisphere = table_.grid.bins_per_hemisphere();
    cdf.resize(table_.grid.bin_count() + 1);
    cdf[0] = 0.0;
    double accepted = 0.0;
    for (std::size_t b = 0; b < table_.grid.bin_count(); ++b) {
        const double e = BinEnergy(*data, b);
        cdf[b + 1] = cdf[b] + e;
        accepted += e * tent_in_disk_[b % per_hemisphere];
    }
    if (cdf.back() > 0.0) data->acceptance = accepted / cdf.back();
    return data;
}

void TabulatedBsdf::Prepare() {
    const int width = table_.grid.width;
    const int height = table_.grid.height;

    // The share of each pixel's tent basis function (support: the 2 × 2
    // bins around its centre) inside the unit disk.
    tent_in_disk_.assign(table_.grid.bins_per_hemisphere(), 0.0);
    const double dx = 2.0 / width;
    const double dy = 2.0 / height;
    for (int j = 0; j < height; ++j) {
        for (int i = 0; i < width; ++i) {
            const double cx = -1.0 + dx * (i + 0.5);
            const double cy = 1.0 - dy * (j + 0.5);
            const double near_x = std::max(0.0, std::abs(cx) - dx);
            const double near_y = std::max(0.0, std::abs(cy) - dy);
            const double far_x = std::abs(cx) + dx;
            const double far_y = std::abs(cy) + dy;
            double share = 0.0;
            if (far_x * far_x + far_y * far_y <= 1.0) {
                share = 1.0;
            } else if (near_x * near_x + near_y * near_y < 1.0) {
                share = TentShareInDisk(cx, cy, dx, dy);
            }
            tent_in_disk_[static_cast<std::size_t>(j) * width + i] = share;
        }
    }

    // Incident layouts per side.
    for (int side = 0; side < 2; ++side) {
        Side& sd = sides_[side];
        for (std::size_t k = 0; k < table_.incident.size(); ++k) {
            if (table_.incident[k].from_below == (side == 1)) sd.members.push_back(k);
        }
        if (sd.members.empty()) continue;
        std::vector<double> phis;
        std::vector<double> thetas;
        for (std::size_t k : sd.members) {
            const IncidentDirection& d = table_.incident[k];
            InsertDistinct(thetas, d.theta_deg);
            if (d.theta_deg > kAngleToleranceDeg) InsertDistinct(phis, Wrap360(d.phi_deg));
        }
        // A wrap of 360 onto 0 can leave two copies of 0 apart by the tolerance.
        if (phis.size() >= 2 && Wrap360(phis.front() - phis.back()) <= kAngleToleranceDeg) {
            phis.pop_back();
        }
        if (phis.size() <= 1) {
            // One azimuth (normal incidence has any): one direction per θ, or
            // the table is not a θ list and falls back to the nearest.
            sd.theta_deg = thetas;
            sd.phi0_deg = phis.empty() ? 0.0 : phis.front();
            sd.index.assign(thetas.size(), table_.incident.size());
            bool ok = true;
            for (std::size_t k : sd.members) {
                const std::size_t t =
                    static_cast<std::size_t>(FindSorted(thetas, table_.incident[k].theta_deg));
                if (sd.index[t] != table_.incident.size()) ok = false;
                sd.index[t] = k;
            }
            sd.layout = ok ? IncidentLayout::kSinglePhi : IncidentLayout::kScattered;
            continue;
        }
        // A θ × φ grid: every (θ, φ) once. Normal incidence is one direction
        // whatever its φ, so a θ = 0 direction fills the cells of its row
        // that no θ = 0 direction of that φ fills.
        sd.theta_deg = thetas;
        sd.phi_deg = phis;
        const std::size_t none = table_.incident.size();
        const std::size_t np = phis.size();
        sd.index.assign(thetas.size() * np, none);
        bool ok = true;
        std::size_t first_normal = none;
        for (std::size_t k : sd.members) {
            const IncidentDirection& d = table_.incident[k];
            const std::size_t t = static_cast<std::size_t>(FindSorted(thetas, d.theta_deg));
            const int p = FindSorted(phis, Wrap360(d.phi_deg));
            const bool normal = d.theta_deg <= kAngleToleranceDeg;
            if (normal && first_normal == none) first_normal = k;
            if (p < 0) {
                if (!normal) ok = false;
                continue;
            }
            std::size_t& cell = sd.index[t * np + static_cast<std::size_t>(p)];
            if (cell != none) ok = false;
            cell = k;
        }
        if (first_normal != none) {
            for (std::size_t p = 0; p < np; ++p) {
                if (sd.index[p] == none) sd.index[p] = first_normal;
            }
        }
        for (std::size_t cell : sd.index) {
            if (cell == none) ok = false;
        }
        sd.layout = ok ? IncidentLayout::kGrid : IncidentLayout::kScattered;
    }
}

double TabulatedBsdf::BinEnergy(const SliceData& data, std::size_t bin) const {
    // Energy ∝ value · (projected solid angle 4/(WH), the same for every bin);
    // a bin whose tent misses the disk contributes to no direction.
    if (tent_in_disk_[bin % table_.grid.bins_per_hemisphere()] <= 0.0) return 0.0;
    return std::max(0.0, data.slice.Value(bin));
}

TabulatedBsdf::IncidentWeights TabulatedBsdf::InterpolateIncident(const Direction& wi) const {
    IncidentWeights w;
    const Side& sd = sides_[wi.z < 0.0 ? 1 : 0];
    const double theta = ThetaDeg(wi);
    const double phi = PhiDeg(wi);
    switch (sd.layout) {
        case IncidentLayout::kNone:
            return w;
        case IncidentLayout::kSinglePhi: {
            // Isotropic surface assumed: rotate wi onto the tabulated azimuth.
            const Bracket b = BracketClamped(sd.theta_deg, theta);
            w.terms[w.count++] = {sd.index[b.lo], 1.0 - b.t};
            if (b.hi != b.lo) w.terms[w.count++] = {sd.index[b.hi], b.t};
            w.rotate_rad = (sd.phi0_deg - phi) / kDegPerRad;
            return w;
        }
        case IncidentLayout::kGrid: {
            const Bracket bt = BracketClamped(sd.theta_deg, theta);
            const Bracket bp = BracketPeriodic(sd.phi_deg, phi);
            const std::size_t np = sd.phi_deg.size();
            const std::size_t ts[2] = {bt.lo, bt.hi};
            const double wt[2] = {1.0 - bt.t, bt.t};
            const std::size_t ps[2] = {bp.lo, bp.hi};
            const double wp[2] = {1.0 - bp.t, bp.t};
            for (int a = 0; a < (bt.hi != bt.lo ? 2 : 1); ++a) {
                for (int c = 0; c < 2; ++c) {
                    w.terms[w.count++] = {sd.index[ts[a] * np + ps[c]], wt[a] * wp[c]};
                }
            }
            return w;
        }
        case IncidentLayout::kScattered:
            return NearestIncident(wi);
    }
    return w;
}

TabulatedBsdf::IncidentWeights TabulatedBsdf::NearestIncident(const Direction& wi) const {
    IncidentWeights w;
    const Side& sd = sides_[wi.z < 0.0 ? 1 : 0];
    if (sd.layout == IncidentLayout::kNone) return w;
    if (sd.layout == IncidentLayout::kSinglePhi) {
        const double theta = ThetaDeg(wi);
        std::size_t best = 0;
        for (std::size_t t = 1; t < sd.theta_deg.size(); ++t) {
            if (std::abs(sd.theta_deg[t] - theta) < std::abs(sd.theta_deg[best] - theta)) best = t;
        }
        w.terms[w.count++] = {sd.index[best], 1.0};
        w.rotate_rad = (sd.phi0_deg - PhiDeg(wi)) / kDegPerRad;
        return w;
    }
    const double norm = std::sqrt(wi.x * wi.x + wi.y * wi.y + wi.z * wi.z);
    std::size_t best = sd.members.front();
    double best_cos = -2.0;
    for (std::size_t k : sd.members) {
        const Direction d = IncidentVector(table_.incident[k]);
        const double c = (d.x * wi.x + d.y * wi.y + d.z * wi.z) / norm;
        if (c > best_cos) {
            best_cos = c;
            best = k;
        }
    }
    w.terms[w.count++] = {best, 1.0};
    return w;
}

// Bilinear over the bin centres of wo's hemisphere (z = 0 counts as upper, as
// in OutgoingGrid::Bin), with zero beyond the outermost centres: the sum of
// value × tent basis function of each bin, which is what Sample draws from.
double TabulatedBsdf::InterpolateSlice(const SliceData& data, const Direction& wo,
                                       bool energies) const {
    const Slice& slice = data.slice;
    const int width = table_.grid.width;
    const int height = table_.grid.height;
    const std::size_t offset = wo.z < 0.0 ? table_.grid.bins_per_hemisphere() : 0;
    const double u = (wo.x + 1.0) * 0.5 * width - 0.5;
    const double v = (1.0 - wo.y) * 0.5 * height - 0.5;
    const double fu = std::floor(u);
    const double fv = std::floor(v);
    const double tu = u - fu;
    const double tv = v - fv;
    const int i0 = static_cast<int>(fu);
    const int j0 = static_cast<int>(fv);
    auto at = [&](int i, int j) -> double {
        if (i < 0 || j < 0 || i >= width || j >= height) return 0.0;
        const std::size_t bin = offset + static_cast<std::size_t>(j) * width + i;
        return energies ? BinEnergy(data, bin) : slice.Value(bin);
    };
    return (1.0 - tv) * ((1.0 - tu) * at(i0, j0) + tu * at(i0 + 1, j0)) +
           tv * ((1.0 - tu) * at(i0, j0 + 1) + tu * at(i0 + 1, j0 + 1));
}

std::size_t TabulatedBsdf::NearestSlice(const Direction& wi, double wavelength_nm,
                                        double* rotate_rad) const {
    const IncidentWeights incident = NearestIncident(wi);
    if (incident.count == 0) return table_.slices.size();
    std::size_t band = 0;
    if (!table_.metadata.achromatic) {
        const Bracket b = BracketClamped(table_.wavelengths_nm, wavelength_nm);
        band = b.t > 0.5 ? b.hi : b.lo;
    }
    *rotate_rad = incident.rotate_rad;
    return table_.SliceIndex(incident.terms[0].index, band);
}

double TabulatedBsdf::Eval(const Direction& wi, const Direction& wo, double wavelength_nm) const {
    const IncidentWeights incident = InterpolateIncident(wi);
    if (incident.count == 0) return 0.0;
    const Direction wo_table = RotateZ(wo, incident.rotate_rad);
    // Wavelength: linear, clamped to the tabulated range; one slice stands for
    // all in an achromatic table.
    Bracket band{0, 0, 0.0};
    if (!table_.metadata.achromatic) band = BracketClamped(table_.wavelengths_nm, wavelength_nm);
    double f = 0.0;
    for (int k = 0; k < incident.count; ++k) {
        const Weighted& term = incident.terms[k];
        if (term.weight == 0.0) continue;
        for (int end = 0; end < (band.t > 0.0 ? 2 : 1); ++end) {
            const std::size_t slice = table_.SliceIndex(term.index, end == 0 ? band.lo : band.hi);
            const double scale =
                apply_normalisation_ ? table_.slices[slice].normalisation_factor : 1.0;
            f += term.weight * (end == 0 ? 1.0 - band.t : band.t) * scale *
                 InterpolateSlice(*Data(slice), wo_table, false);
        }
    }
    return f;
}

// Sampling the bilinear reconstruction exactly: Σ_b e_b·T_b(x, y) with T_b
// the tent of bin b (∫ T_b = its projected solid angle A) is a mixture, so a
// bin drawn ∝ e_b and an offset drawn from T_b/A give the density
// bilinear(e)(x, y) / (A·Σe) in projected coordinates. Draws outside the unit
// disk are rejected, dividing the density by the acceptance probability
// Σ_b e_b·(share of T_b in the disk)/Σe; dω = dx dy / |cos θo|.
std::optional<TabulatedBsdf::SampleResult> TabulatedBsdf::Sample(
    const Direction& wi, double wavelength_nm, const std::array<double, 3>& u) const {
    double rotate_rad = 0.0;
    const std::size_t slice = NearestSlice(wi, wavelength_nm, &rotate_rad);
    if (slice >= table_.slices.size()) return std::nullopt;
    const std::shared_ptr<const SliceData> data = Data(slice);
    const std::vector<double>& cdf = data->cdf;
    const double total = cdf.back();
    const double acceptance = data->acceptance;
    if (!(total > 0.0) || !(acceptance > 0.0)) return std::nullopt;

    const int width = table_.grid.width;
    const int height = table_.grid.height;
    const std::size_t per_hemisphere = table_.grid.bins_per_hemisphere();
    std::array<double, 3> v = {std::clamp(u[0], 0.0, 1.0), std::clamp(u[1], 0.0, 1.0),
                               std::clamp(u[2], 0.0, 1.0)};
    std::uint64_t state = 0;
    for (int attempt = 0; attempt < kMaxSampleTries; ++attempt) {
        if (attempt == 1) {
            std::uint64_t bits[3];
            std::memcpy(bits, u.data(), sizeof bits);
            state = bits[0] ^ (bits[1] * 0x9E3779B97F4A7C15ULL) ^ (bits[2] << 1);
        }
        if (attempt > 0) {
            for (double& x : v) x = ToUnit(SplitMix64(state));
        }
        std::size_t bin = static_cast<std::size_t>(
            std::upper_bound(cdf.begin() + 1, cdf.end(), v[0] * total) - (cdf.begin() + 1));
        bin = std::min(bin, table_.grid.bin_count() - 1);
        while (BinEnergy(*data, bin) <= 0.0 && bin > 0) --bin;  // v[0]·total rounded up
        const bool lower = bin >= per_hemisphere;
        const std::size_t pixel = bin % per_hemisphere;
        const int i = static_cast<int>(pixel % static_cast<std::size_t>(width));
        const int j = static_cast<int>(pixel / static_cast<std::size_t>(width));
        const double x = -1.0 + 2.0 * (i + 0.5 + SampleTent(v[1])) / width;
        const double y = 1.0 - 2.0 * (j + 0.5 + SampleTent(v[2])) / height;
        const double r2 = x * x + y * y;
        if (!(r2 < 1.0)) continue;
        const double z = std::sqrt(1.0 - r2);
        const Direction wo_table{x, y, lower ? -z : z};
        const double pdf = InterpolateSlice(*data, wo_table, true) /
                           (total * table_.grid.projected_solid_angle() * acceptance) * z;
        if (!(pdf > 0.0)) continue;  // on a tent's edge: measure zero
        SampleResult result;
        result.wo = RotateZ(wo_table, -rotate_rad);
        result.pdf = pdf;
        result.weight = Eval(wi, result.wo, wavelength_nm) * z / pdf;
        return result;
    }
    return std::nullopt;
}

double TabulatedBsdf::Pdf(const Direction& wi, const Direction& wo, double wavelength_nm) const {
    double rotate_rad = 0.0;
    const std::size_t slice = NearestSlice(wi, wavelength_nm, &rotate_rad);
    if (slice >= table_.slices.size()) return 0.0;
    const std::shared_ptr<const SliceData> data = Data(slice);
    const double total = data->cdf.back();
    if (!(total > 0.0) || !(data->acceptance > 0.0)) return 0.0;
    const Direction d = RotateZ(wo, rotate_rad);
    const double norm = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    const Direction unit{d.x / norm, d.y / norm, d.z / norm};
    return InterpolateSlice(*data, unit, true) /
           (total * table_.grid.projected_solid_angle() * data->acceptance) * std::abs(unit.z);
}

}  // namespace microscatter::bsdf
