// The RGL tensor file (docs/formats/rgl.md). The layout and the evaluation
// follow the two loaders, read from their sources and implemented here from
// that reading: pbrt-v4 src/pbrt/bxdfs.cpp (Tensor, MeasuredBxDFData::Create,
// MeasuredBxDF::f), src/pbrt/util/sampling.h (PiecewiseLinear2D), and
// Mitsuba 3 src/bsdfs/measured.cpp, src/core/tensor.cpp and
// include/mitsuba/core/distr_2d.h (Marginal2D, Continuous = true).
#include "microscatter/bsdf/rgl.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <utility>

#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "microscatter/spectral/spectrum.h"

namespace microscatter::bsdf {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;
constexpr char kMagic[12] = {'t', 'e', 'n', 's', 'o', 'r', '_', 'f', 'i', 'l', 'e', '\0'};
constexpr std::size_t kHeaderBytes = 12 + 2 + 4;
// Angles closer than this are the same node (as TabulatedBsdf groups them).
constexpr double kAngleToleranceDeg = 1e-9;
// The NDF written is (1 − f)·D_backscatter + f/π: the floor keeps D > 0, so
// that every outgoing direction has warp nodes near it (a lobe the
// backscatter misses — a diffraction order, multiple scattering — is still
// sampled, coarsely) and the stored f·cos θo·4σ/D stays finite. f = 0.1: on
// a GGX table (α 0.3) at n = 32 the 99th percentile of the relative error
// over the hemisphere is 3.6 % at f = 0.05, 2.4 % at 0.1, 1.3 % at 0.2, with
// the median flat (0.19, 0.17, 0.14 %); a larger floor takes nodes from
// narrow lobes, whose peaks it then resolves less well.
constexpr double kNdfFloorFraction = 0.1;
constexpr int kNdfIterations = 100;
constexpr double kNdfTolerance = 1e-7;

// The loaders' maps between angles and the unit square (MeasuredBxDF's
// theta2u / phi2u and their inverses): u = sqrt(2θ/π) spends more nodes
// near the normal, φ ∈ [−π, π] → [0, 1].
double ThetaToU(double theta) { return std::sqrt(theta * (2.0 / kPi)); }
double PhiToU(double phi) { return phi * (0.5 / kPi) + 0.5; }
double UToTheta(double u) { return u * u * (kPi / 2.0); }
double UToPhi(double u) { return (2.0 * u - 1.0) * kPi; }

double SphericalTheta(const Direction& d) { return std::acos(std::clamp(d.z, -1.0, 1.0)); }
double SphericalPhi(const Direction& d) { return std::atan2(d.y, d.x); }
Direction FromSpherical(double theta, double phi) {
    return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}
double Dot(const Direction& a, const Direction& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// pbrt's FindInterval: the largest i in [0, size − 2] with pred(i) true
// (pred monotone, true then false), 0 if none.
template <typename Predicate>
std::size_t FindInterval(std::size_t size, const Predicate& pred) {
    std::size_t first = 1;
    std::size_t count = size >= 2 ? size - 2 : 0;
    while (count > 0) {
        const std::size_t half = count >> 1, middle = first + half;
        if (pred(middle)) {
            first = middle + 1;
            count -= half + 1;
        } else {
            count = half;
        }
    }
    const std::size_t i = first - 1;
    return std::min(i, size >= 2 ? size - 2 : 0);
}

// A 2D density on [0, 1]², bilinear between nx × ny nodes, optionally
// depending on parameters (linear between their nodes, clamped at the ends):
// the continuous marginal-conditional warp both loaders use (pbrt-v4
// PiecewiseLinear2D, Mitsuba 3 Marginal2D<Continuous = true>). Data are laid
// out [param 0]...[param D−1][y][x]. With sampling, each slice is normalised
// to integrate to 1 and Sample/Invert map [0, 1]² onto itself; without, the
// raw values are interpolated.
class Warp2D {
  public:
    struct Point {
        double x = 0.0, y = 0.0, pdf = 0.0;
    };

    Warp2D() = default;
    Warp2D(const std::vector<float>& data, std::size_t nx, std::size_t ny,
           std::vector<std::vector<double>> params, bool sampling)
        : nx_(nx), ny_(ny), params_(std::move(params)), sampling_(sampling) {
        std::size_t slices = 1;
        strides_.assign(params_.size(), 0);
        for (std::size_t d = params_.size(); d-- > 0;) {
            strides_[d] = params_[d].size() > 1 ? slices : 0;
            slices *= params_[d].size();
        }
        const std::size_t n = nx_ * ny_;
        data_.resize(slices * n);
        if (!sampling_) {
            std::copy(data.begin(), data.begin() + static_cast<std::ptrdiff_t>(slices * n),
                      data_.begin());
            return;
        }
        marginal_.resize(slices * ny_);
        conditional_.resize(slices * n);
        for (std::size_t s = 0; s < slices; ++s) {
            const float* v = data.data() + s * n;
            double* cond = conditional_.data() + s * n;
            double* marg = marginal_.data() + s * ny_;
            // Trapezoid sums in node units: row integrals up to each column,
            // then the column of row totals.
            for (std::size_t y = 0; y < ny_; ++y) {
                double sum = 0.0;
                cond[y * nx_] = 0.0;
                for (std::size_t x = 0; x + 1 < nx_; ++x) {
                    sum += 0.5 * (double(v[y * nx_ + x]) + double(v[y * nx_ + x + 1]));
                    cond[y * nx_ + x + 1] = sum;
                }
            }
            marg[0] = 0.0;
            double sum = 0.0;
            for (std::size_t y = 0; y + 1 < ny_; ++y) {
                sum += 0.5 * (cond[y * nx_ + nx_ - 1] + cond[(y + 1) * nx_ + nx_ - 1]);
                marg[y + 1] = sum;
            }
            const double norm = 1.0 / sum;
            for (std::size_t i = 0; i < n; ++i) {
                cond[i] *= norm;
                data_[s * n + i] = double(v[i]) * norm;
            }
            for (std::size_t y = 0; y < ny_; ++y) marg[y] *= norm;
        }
    }

    double Evaluate(double x, double y, const double* param) const {
        const Weights w = ParamWeights(param);
        x *= double(nx_ - 1);
        y *= double(ny_ - 1);
        const std::size_t ix = CellIndex(x, nx_), iy = CellIndex(y, ny_);
        const double fx = x - double(ix), fy = y - double(iy);
        const std::size_t i = iy * nx_ + ix;
        const double v00 = Lookup(data_, nx_ * ny_, i, w);
        const double v10 = Lookup(data_, nx_ * ny_, i + 1, w);
        const double v01 = Lookup(data_, nx_ * ny_, i + nx_, w);
        const double v11 = Lookup(data_, nx_ * ny_, i + nx_ + 1, w);
        const double value =
            (1 - fy) * ((1 - fx) * v00 + fx * v10) + fy * ((1 - fx) * v01 + fx * v11);
        return sampling_ ? value * double(nx_ - 1) * double(ny_ - 1) : value;
    }

    // The inverse of Sample: the point of the sample space that maps to (x, y).
    Point Invert(double x, double y, const double* param) const {
        const Weights w = ParamWeights(param);
        const std::size_t n = nx_ * ny_;
        x *= double(nx_ - 1);
        y *= double(ny_ - 1);
        const std::size_t ix = CellIndex(x, nx_), iy = CellIndex(y, ny_);
        double fx = x - double(ix), fy = y - double(iy);
        const std::size_t i = iy * nx_ + ix;
        const double v00 = Lookup(data_, n, i, w), v10 = Lookup(data_, n, i + 1, w);
        const double v01 = Lookup(data_, n, i + nx_, w), v11 = Lookup(data_, n, i + nx_ + 1, w);
        const double c0 = (1 - fy) * v00 + fy * v01, c1 = (1 - fy) * v10 + fy * v11;
        const double pdf = ((1 - fx) * c0 + fx * c1) * double(nx_ - 1) * double(ny_ - 1);
        // x: the integral of the row density up to fx within the cell, plus
        // the conditional CDF up to the cell, over the row's total.
        double sx = fx * (c0 + 0.5 * fx * (c1 - c0));
        sx += (1 - fy) * Lookup(conditional_, n, i, w) + fy * Lookup(conditional_, n, i + nx_, w);
        const std::size_t row = iy * nx_;
        const double r0 = Lookup(conditional_, n, row + nx_ - 1, w);
        const double r1 = Lookup(conditional_, n, row + 2 * nx_ - 1, w);
        sx /= (1 - fy) * r0 + fy * r1;
        double sy = fy * (r0 + 0.5 * fy * (r1 - r0));
        sy += Lookup(marginal_, ny_, iy, w);
        return {sx, sy, pdf};
    }

    // Sample space → [0, 1]² with density Evaluate (the marginal over rows,
    // then the conditional over columns, each inverting a linear density).
    Point Sample(double sx, double sy, const double* param) const {
        const Weights w = ParamWeights(param);
        const std::size_t n = nx_ * ny_;
        // As the loaders: keep away from the domain's edges.
        constexpr double kOneMinusEpsilon = 1.0 - std::numeric_limits<float>::epsilon() / 2;
        sx = std::clamp(sx, 1.0 - kOneMinusEpsilon, kOneMinusEpsilon);
        sy = std::clamp(sy, 1.0 - kOneMinusEpsilon, kOneMinusEpsilon);
        const std::size_t iy =
            FindInterval(ny_, [&](std::size_t k) { return Lookup(marginal_, ny_, k, w) < sy; });
        sy -= Lookup(marginal_, ny_, iy, w);
        const std::size_t row = iy * nx_;
        const double r0 = Lookup(conditional_, n, row + nx_ - 1, w);
        const double r1 = Lookup(conditional_, n, row + 2 * nx_ - 1, w);
        const double fy = SolveLinearDensity(sy, r0, r1);
        sx *= (1 - fy) * r0 + fy * r1;
        auto conditional = [&](std::size_t k) {
            return (1 - fy) * Lookup(conditional_, n, row + k, w) +
                   fy * Lookup(conditional_, n, row + nx_ + k, w);
        };
        const std::size_t ix =
            FindInterval(nx_, [&](std::size_t k) { return conditional(k) < sx; });
        sx -= conditional(ix);
        const std::size_t i = row + ix;
        const double v00 = Lookup(data_, n, i, w), v10 = Lookup(data_, n, i + 1, w);
        const double v01 = Lookup(data_, n, i + nx_, w), v11 = Lookup(data_, n, i + nx_ + 1, w);
        const double c0 = (1 - fy) * v00 + fy * v01, c1 = (1 - fy) * v10 + fy * v11;
        const double fx = SolveLinearDensity(sx, c0, c1);
        return {(double(ix) + fx) / double(nx_ - 1), (double(iy) + fy) / double(ny_ - 1),
                ((1 - fx) * c0 + fx * c1) * double(nx_ - 1) * double(ny_ - 1)};
    }

  private:
    static constexpr std::size_t kMaxParams = 3;
    struct Weights {
        std::size_t slice = 0;  // first slice of the 2^D around the parameters
        std::array<std::array<double, 2>, kMaxParams> w{};
    };

    static std::size_t CellIndex(double scaled, std::size_t nodes) {
        const double clamped = std::max(0.0, scaled);
        return std::min(static_cast<std::size_t>(clamped), nodes - 2);
    }

    // t in [0, 1] with ∫₀ᵗ (a(1 − τ) + bτ) dτ = s.
    static double SolveLinearDensity(double s, double a, double b) {
        if (std::abs(a - b) < 1e-4 * (a + b)) return (a + b) > 0.0 ? 2.0 * s / (a + b) : 0.0;
        return (a - std::sqrt(std::max(0.0, a * a - 2.0 * s * (a - b)))) / (a - b);
    }

    Weights ParamWeights(const double* param) const {
        Weights w;
        for (std::size_t d = 0; d < params_.size(); ++d) {
            const std::vector<double>& v = params_[d];
            if (v.size() == 1) {
                w.w[d] = {1.0, 0.0};
                continue;
            }
            const std::size_t k =
                FindInterval(v.size(), [&](std::size_t i) { return v[i] <= param[d]; });
            const double t = std::clamp((param[d] - v[k]) / (v[k + 1] - v[k]), 0.0, 1.0);
            w.w[d] = {1.0 - t, t};
            w.slice += strides_[d] * k;
        }
        return w;
    }

    // The multilinear blend, over the parameters, of entry `index` of the
    // 2^D slices around them (each slice `size` entries long).
    double Lookup(const std::vector<double>& table, std::size_t size, std::size_t index,
                  const Weights& w) const {
        const std::size_t dims = params_.size();
        double sum = 0.0;
        for (std::size_t corner = 0; corner < (std::size_t(1) << dims); ++corner) {
            double weight = 1.0;
            std::size_t slice = w.slice;
            for (std::size_t d = 0; d < dims; ++d) {
                const std::size_t bit = (corner >> d) & 1u;
                weight *= w.w[d][bit];
                slice += bit * strides_[d];
            }
            if (weight != 0.0) sum += weight * table[slice * size + index];
        }
        return sum;
    }

    std::size_t nx_ = 2, ny_ = 2;
    std::vector<std::vector<double>> params_;
    std::vector<std::size_t> strides_;
    bool sampling_ = false;
    std::vector<double> data_, marginal_, conditional_;
};

// The unit-square coordinates of the half vector of (wi, wo) as the loaders
// compute them, with wi the conditioning direction: for an isotropic file the
// azimuth of wm is taken relative to wi's.
struct HalfVector {
    bool valid = false;
    Direction wm;
    double u0 = 0.0, u1 = 0.0;
};
HalfVector HalfVectorCoordinates(const Direction& wi, const Direction& wo, bool isotropic) {
    HalfVector h;
    Direction m{wi.x + wo.x, wi.y + wo.y, wi.z + wo.z};
    const double length2 = Dot(m, m);
    if (length2 == 0.0) return h;
    const double inv = 1.0 / std::sqrt(length2);
    m = {m.x * inv, m.y * inv, m.z * inv};
    const double phi_m = SphericalPhi(m);
    h.valid = true;
    h.wm = m;
    h.u0 = ThetaToU(SphericalTheta(m));
    h.u1 = PhiToU(isotropic ? phi_m - SphericalPhi(wi) : phi_m);
    h.u1 -= std::floor(h.u1);
    return h;
}

// ---------------------------------------------------------------------------
// Which incident directions from above the table holds.

struct UpperLayout {
    enum Kind { kNone, kIsotropic, kGrid, kScattered } kind = kNone;
    std::vector<double> theta_deg;  // distinct, increasing
    std::vector<double> phi_deg;    // kGrid: distinct, in [0, 360)
    std::size_t count = 0;
};

double Wrap360(double deg) {
    double w = std::fmod(deg, 360.0);
    if (w < 0.0) w += 360.0;
    return w >= 360.0 ? 0.0 : w;
}

void InsertDistinct(std::vector<double>& sorted, double value) {
    for (double v : sorted) {
        if (std::abs(v - value) <= kAngleToleranceDeg) return;
    }
    sorted.insert(std::upper_bound(sorted.begin(), sorted.end(), value), value);
}

UpperLayout ClassifyUpper(const BsdfTable& table) {
    UpperLayout layout;
    for (const IncidentDirection& d : table.incident) {
        if (d.from_below) continue;
        ++layout.count;
        InsertDistinct(layout.theta_deg, d.theta_deg);
        if (d.theta_deg > kAngleToleranceDeg) InsertDistinct(layout.phi_deg, Wrap360(d.phi_deg));
    }
    if (layout.count == 0) return layout;
    std::vector<double>& phis = layout.phi_deg;
    if (phis.size() >= 2 && Wrap360(phis.front() - phis.back()) <= kAngleToleranceDeg) {
        phis.pop_back();
    }
    auto find = [](const std::vector<double>& v, double x) {
        for (std::size_t i = 0; i < v.size(); ++i) {
            if (std::abs(v[i] - x) <= kAngleToleranceDeg) return i;
        }
        return v.size();
    };
    if (phis.size() <= 1) {
        // One direction per θ at the one azimuth.
        layout.kind = layout.theta_deg.size() == layout.count ? UpperLayout::kIsotropic
                                                              : UpperLayout::kScattered;
        return layout;
    }
    // Every (θ, φ) once; normal incidence counts for its whole row.
    std::vector<int> cells(layout.theta_deg.size() * phis.size(), 0);
    bool normal_row = false;
    bool ok = true;
    for (const IncidentDirection& d : table.incident) {
        if (d.from_below) continue;
        const std::size_t t = find(layout.theta_deg, d.theta_deg);
        if (d.theta_deg <= kAngleToleranceDeg) {
            normal_row = true;
            continue;
        }
        const std::size_t p = find(phis, Wrap360(d.phi_deg));
        if (p == phis.size() || ++cells[t * phis.size() + p] > 1) ok = false;
    }
    for (std::size_t t = 0; t < layout.theta_deg.size(); ++t) {
        const bool normal = layout.theta_deg[t] <= kAngleToleranceDeg;
        for (std::size_t p = 0; p < phis.size(); ++p) {
            if (cells[t * phis.size() + p] == 0 && !(normal && normal_row)) ok = false;
        }
    }
    layout.kind = ok ? UpperLayout::kGrid : UpperLayout::kScattered;
    return layout;
}

// The incident nodes of the file, in radians.
struct IncidentNodes {
    bool isotropic = true;
    std::vector<float> theta_rad;
    std::vector<float> phi_rad;
};

IncidentNodes ChooseIncidentNodes(const UpperLayout& layout, const RglOptions& options) {
    IncidentNodes nodes;
    const std::vector<double>& th = layout.theta_deg;
    if (options.theta_i_count == 0) {
        for (double t : th) nodes.theta_rad.push_back(float(t / kDegPerRad));
    } else {
        const int n = options.theta_i_count;
        for (int k = 0; k < n; ++k) {
            const double t =
                n == 1 ? th.front() : th.front() + (th.back() - th.front()) * k / (n - 1);
            nodes.theta_rad.push_back(float(t / kDegPerRad));
        }
    }
    nodes.isotropic = layout.kind == UpperLayout::kIsotropic;
    if (nodes.isotropic) {
        nodes.phi_rad = {0.0f};
        return nodes;
    }
    std::vector<double> phi_rad;
    if (options.phi_i_count == 0) {
        // The table's azimuths on [−180°, 180°], closed at both ends.
        std::vector<double> phis;
        for (double p : layout.phi_deg) InsertDistinct(phis, p > 180.0 ? p - 360.0 : p);
        InsertDistinct(phis, -180.0);
        InsertDistinct(phis, 180.0);
        for (double p : phis) phi_rad.push_back(p / kDegPerRad);
    } else {
        const int n = options.phi_i_count;
        for (int k = 0; k < n; ++k) phi_rad.push_back(-kPi + 2.0 * kPi * k / (n - 1));
    }
    // Each slice is computed for the direction at its float32 azimuth, which
    // is what atan2 of that direction gives back, so a renderer at a node
    // gets that slice alone. float32(π) lies outside atan2's [−π, π]: the end
    // nodes are the float32 values just inside (2·10⁻⁷ short of the seam,
    // where the loaders clamp to them).
    const float end = std::nextafter(float(kPi), 0.0f);
    for (double p : phi_rad) nodes.phi_rad.push_back(std::clamp(float(p), -end, end));
    return nodes;
}

// Weights of the table's wavelengths for luminance (CIE Y under the
// illuminant), summing to 1; equal weights where Y sees none of them.
std::vector<double> LuminanceWeights(const std::vector<double>& wavelengths_nm,
                                     spectral::Illuminant illuminant) {
    const std::size_t n = wavelengths_nm.size();
    std::vector<double> w(n, 1.0 / double(n));
    if (n == 1) return w;
    const double lo = std::min(spectral::kVisibleMinNm, wavelengths_nm.front());
    const double hi = std::max(spectral::kVisibleMaxNm, wavelengths_nm.back());
    const spectral::SpectralColourMatrix m = spectral::SpectralToXyzMatrix(
        spectral::SpectralSampling::FromWavelengths(wavelengths_nm, lo, hi), illuminant);
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) sum += m(1, i);
    if (!(sum > 0.0)) return w;
    for (std::size_t i = 0; i < n; ++i) w[i] = m(1, i) / sum;
    return w;
}

// ---------------------------------------------------------------------------
// The NDF and the projected area, from the table's backscatter.

struct Microfacets {
    std::vector<float> ndf;    // n × n, [φ][θ] nodes of the unit square
    std::vector<float> sigma;  // n × n
};

// Dupuy & Jakob 2018 §5 (after Ashikhmin & Premože 2007): in retroreflection
// a microfacet BRDF is f(ω, ω) = F·D(ω)/(4 σ(ω) cos θ) with σ(ω) = ∫ D(m)⟨m·ω⟩dm
// the projected area, so D ∝ f(ω, ω)·cos θ·σ[D]: the fixed point of a power
// iteration, normalised by ∫ D cos θ dω = 1 (which divides out F). Here on the
// n × n nodes of the unit square with trapezoid weights and the Jacobian
// dω = 2π²·u0·sin θ du0 du1, then mixed with the floor (kNdfFloorFraction).
Microfacets RecoverMicrofacets(const TabulatedBsdf& bsdf, int resolution, bool isotropic,
                               const std::vector<double>& weights) {
    const std::size_t n = static_cast<std::size_t>(resolution);
    const std::vector<double>& lambda = bsdf.table().wavelengths_nm;
    std::vector<Direction> dir(n * n);
    std::vector<double> area(n * n), cos_theta(n * n);
    for (std::size_t j = 0; j < n; ++j) {
        for (std::size_t i = 0; i < n; ++i) {
            const double u0 = double(i) / double(n - 1), u1 = double(j) / double(n - 1);
            const double theta = UToTheta(u0);
            const std::size_t k = j * n + i;
            dir[k] = FromSpherical(theta, UToPhi(u1));
            const double w0 = (i == 0 || i == n - 1) ? 0.5 : 1.0;
            const double w1 = (j == 0 || j == n - 1) ? 0.5 : 1.0;
            area[k] = w0 * w1 / double((n - 1) * (n - 1)) * 2.0 * kPi * kPi * u0 * std::sin(theta);
            cos_theta[k] = std::max(0.0, dir[k].z);
        }
    }
    // Backscatter, luminance-weighted over wavelength; an isotropic table's
    // depends on θ only (TabulatedBsdf rotates), so one row serves all.
    std::vector<double> back(n * n, 0.0);
    for (std::size_t j = 0; j < n; ++j) {
        for (std::size_t i = 0; i < n; ++i) {
            const std::size_t k = j * n + i;
            if (isotropic && j > 0) {
                back[k] = back[i];
                continue;
            }
            const Direction d =
                isotropic ? FromSpherical(UToTheta(double(i) / double(n - 1)), 0.0) : dir[k];
            if (d.z <= 0.0) continue;
            double b = 0.0;
            for (std::size_t l = 0; l < lambda.size(); ++l) {
                b += weights[l] * std::max(0.0, bsdf.Eval(d, d, lambda[l]));
            }
            back[k] = b;
        }
    }
    // σ[D] at every node (an isotropic D gives σ(θ): one row, copied).
    auto projected_area = [&](const std::vector<double>& d) {
        std::vector<double> sigma(n * n, 0.0);
        for (std::size_t k = 0; k < n * n; ++k) {
            if (isotropic && k >= n) {
                sigma[k] = sigma[k % n];
                continue;
            }
            const Direction w =
                isotropic ? FromSpherical(UToTheta(double(k) / double(n - 1)), 0.0) : dir[k];
            double s = 0.0;
            for (std::size_t m = 0; m < n * n; ++m) {
                const double c = Dot(dir[m], w);
                if (c > 0.0) s += area[m] * d[m] * c;
            }
            sigma[k] = s;
        }
        return sigma;
    };
    auto normalise = [&](std::vector<double>& d) {
        double total = 0.0;
        for (std::size_t k = 0; k < n * n; ++k) total += area[k] * d[k] * cos_theta[k];
        if (total > 0.0) {
            for (double& v : d) v /= total;
        }
        return total > 0.0;
    };
    std::vector<double> d(n * n, 1.0 / kPi);
    normalise(d);
    const std::vector<double> uniform = d;
    bool any_backscatter = false;
    for (double b : back) any_backscatter = any_backscatter || b > 0.0;
    if (any_backscatter) {
        for (int it = 0; it < kNdfIterations; ++it) {
            const std::vector<double> sigma = projected_area(d);
            std::vector<double> next(n * n);
            for (std::size_t k = 0; k < n * n; ++k) next[k] = back[k] * cos_theta[k] * sigma[k];
            if (!normalise(next)) break;
            double change = 0.0, peak = 0.0;
            for (std::size_t k = 0; k < n * n; ++k) {
                change = std::max(change, std::abs(next[k] - d[k]));
                peak = std::max(peak, next[k]);
            }
            d.swap(next);
            if (change <= kNdfTolerance * peak) break;
        }
    }
    for (std::size_t k = 0; k < n * n; ++k) {
        d[k] = (1.0 - kNdfFloorFraction) * d[k] + kNdfFloorFraction * uniform[k];
    }
    const std::vector<double> sigma = projected_area(d);
    Microfacets out;
    out.ndf.assign(d.begin(), d.end());
    out.sigma.assign(sigma.begin(), sigma.end());
    return out;
}

// ---------------------------------------------------------------------------
// Serialisation.

struct OutField {
    std::string name;
    TensorDtype dtype;
    std::vector<std::uint64_t> shape;
    std::string bytes;
};

void PutLe(std::string& out, std::uint64_t value, int bytes) {
    for (int b = 0; b < bytes; ++b) out.push_back(char((value >> (8 * b)) & 0xffu));
}

std::string FloatBytes(const std::vector<float>& values) {
    std::string out;
    out.reserve(values.size() * 4);
    for (float v : values) {
        std::uint32_t bits;
        std::memcpy(&bits, &v, 4);
        PutLe(out, bits, 4);
    }
    return out;
}

OutField FloatField(std::string name, std::vector<std::uint64_t> shape,
                    const std::vector<float>& values) {
    return {std::move(name), TensorDtype::kFloat32, std::move(shape), FloatBytes(values)};
}

// Header, field table, then each field's data at an 8-byte aligned offset
// (Mitsuba 3 maps the file and reads the floats in place).
std::string Serialise(const std::vector<OutField>& fields) {
    std::string table;
    std::size_t table_bytes = kHeaderBytes;
    for (const OutField& f : fields)
        table_bytes += 2 + f.name.size() + 2 + 1 + 8 + 8 * f.shape.size();
    std::uint64_t offset = table_bytes;
    std::string data;
    std::string out(kMagic, kMagic + 12);
    out.push_back(1);  // version 1.0
    out.push_back(0);
    PutLe(out, fields.size(), 4);
    for (const OutField& f : fields) {
        offset = (offset + 7) / 8 * 8;
        PutLe(out, f.name.size(), 2);
        out += f.name;
        PutLe(out, f.shape.size(), 2);
        PutLe(out, static_cast<std::uint8_t>(f.dtype), 1);
        PutLe(out, offset, 8);
        for (std::uint64_t s : f.shape) PutLe(out, s, 8);
        offset += f.bytes.size();
    }
    for (const OutField& f : fields) {
        out.resize((out.size() + 7) / 8 * 8, '\0');
        out += f.bytes;
    }
    return out;
}

std::string DefaultDescription(const BsdfTable& table) {
    const BsdfMetadata& m = table.metadata;
    std::string text = fmt::format(
        "{}: front reflection of {}", m.generator.empty() ? "microscatter" : m.generator,
        m.geometry_source.empty() ? "a tabulated BSDF" : m.geometry_source);
    if (!m.material.empty()) text += fmt::format(", material {}", m.material);
    text += fmt::format(", mode {}", ModeName(m.mode));
    return text;
}

}  // namespace

// ---------------------------------------------------------------------------

void RglOptions::Validate() const {
    if (warp_resolution < 4 || warp_resolution > 512) {
        throw InvalidArgument(
            fmt::format("RGL export: warp_resolution {} is outside [4, 512]", warp_resolution));
    }
    if (theta_i_count < 0 || theta_i_count > 1024) {
        throw InvalidArgument(fmt::format(
            "RGL export: theta_i_count {} is outside [0, 1024] (0: the table's own angles)",
            theta_i_count));
    }
    if (phi_i_count < 0 || phi_i_count > 4096) {
        throw InvalidArgument(fmt::format(
            "RGL export: phi_i_count {} is outside [0, 4096] (0: the table's own azimuths)",
            phi_i_count));
    }
}

void CheckRglExportable(const BsdfTable& summary, const RglOptions& options) {
    options.Validate();
    const UpperLayout layout = ClassifyUpper(summary);
    switch (layout.kind) {
        case UpperLayout::kNone:
            throw InvalidArgument(
                "RGL export: the table has no slice for light from above, and the file holds "
                "the front reflection only; compute one with 'bsdfgen run --side above' (or "
                "--side both)");
        case UpperLayout::kScattered:
            throw InvalidArgument(fmt::format(
                "RGL export: the table's {} incident directions from above are neither a list of "
                "θ at one azimuth nor a full θ × φ grid (a Klems basis, say), and the file "
                "interpolates on such a grid; compute the table with 'bsdfgen run --theta-i "
                "0,10,20,30,40,50,60,70,80' for an isotropic surface or '--incident-grid "
                "NTHETAxNPHI' for an anisotropic one",
                layout.count));
        case UpperLayout::kIsotropic:
            if (options.phi_i_count > 1) {
                throw InvalidArgument(fmt::format(
                    "RGL export: phi_i_count {} needs a table with several azimuths, but the "
                    "table's incident directions share one (an isotropic table); use 0 or 1, or "
                    "compute the table with 'bsdfgen run --incident-grid NTHETAxNPHI'",
                    options.phi_i_count));
            }
            break;
        case UpperLayout::kGrid:
            if (options.phi_i_count == 1 || options.phi_i_count == 2) {
                throw InvalidArgument(fmt::format(
                    "RGL export: phi_i_count {} would make the loaders read the file as isotropic "
                    "(they do for 2 azimuths or fewer), but the table is a θ × φ grid; use 0 (the "
                    "table's azimuths) or at least 3",
                    options.phi_i_count));
            }
            break;
    }
    if (options.theta_i_count > 1 && layout.theta_deg.size() < 2) {
        throw InvalidArgument(fmt::format(
            "RGL export: theta_i_count {} spreads angles over the table's θ range, but the table "
            "has one θ ({}°); use 0 or 1, or compute more with 'bsdfgen run --theta-i ...'",
            options.theta_i_count, layout.theta_deg.front()));
    }
    if (summary.wavelengths_nm.empty()) {
        throw InvalidArgument("RGL export: the table has no wavelength");
    }
}

void WriteRglFile(const std::string& path, const TabulatedBsdf& bsdf, const RglOptions& options) {
    const BsdfTable& table = bsdf.table();
    CheckRglExportable(table, options);
    CheckOutputPath(path);
    const UpperLayout layout = ClassifyUpper(table);
    const IncidentNodes nodes = ChooseIncidentNodes(layout, options);
    const std::size_t n = static_cast<std::size_t>(options.warp_resolution);
    const std::vector<double>& lambda = table.wavelengths_nm;
    const std::vector<double> weights = LuminanceWeights(lambda, options.illuminant);
    const std::size_t n_phi = nodes.phi_rad.size(), n_theta = nodes.theta_rad.size();
    const std::size_t n_lambda = lambda.size();

    // 1. The microfacet terms, and the loaders' interpolants of them (built
    //    from the float32 values the file holds, so that what is divided out
    //    here is exactly what the loaders multiply back).
    const Microfacets micro =
        RecoverMicrofacets(bsdf, options.warp_resolution, nodes.isotropic, weights);
    const Warp2D ndf(micro.ndf, n, n, {}, false);
    const Warp2D sigma(micro.sigma, n, n, {}, false);

    // 2. The VNDF warp per incident node: D(m)⟨wi·m⟩ times the Jacobian of
    //    the unit square, 2π²·u0·sin θm (any constant factor: each slice is
    //    normalised by the loaders).
    std::vector<std::vector<double>> params = {
        std::vector<double>(nodes.phi_rad.begin(), nodes.phi_rad.end()),
        std::vector<double>(nodes.theta_rad.begin(), nodes.theta_rad.end())};
    auto incident = [&](std::size_t p, std::size_t t) {
        return FromSpherical(nodes.theta_rad[t], nodes.phi_rad[p]);
    };
    std::vector<float> vndf_values(n_phi * n_theta * n * n);
    for (std::size_t p = 0; p < n_phi; ++p) {
        for (std::size_t t = 0; t < n_theta; ++t) {
            const Direction wi = incident(p, t);
            const double phi_i = SphericalPhi(wi);
            float* out = vndf_values.data() + (p * n_theta + t) * n * n;
            for (std::size_t j = 0; j < n; ++j) {
                for (std::size_t i = 0; i < n; ++i) {
                    const double u0 = double(i) / double(n - 1), u1 = double(j) / double(n - 1);
                    const double theta_m = UToTheta(u0);
                    const double phi_m = UToPhi(u1) + (nodes.isotropic ? phi_i : 0.0);
                    const Direction m = FromSpherical(theta_m, phi_m);
                    const double d = ndf.Evaluate(u0, u1, nullptr);
                    out[j * n + i] = float(d * std::max(0.0, Dot(wi, m)) * u0 * std::sin(theta_m));
                }
            }
        }
    }
    const Warp2D vndf(vndf_values, n, n, params, true);

    // 3. The spectra at the image of the sample-space grid under the warp:
    //    stored = f·cos θo·4σ(wi)/D(wm), so that the loaders' f = stored·D/(4σ
    //    cos θo) is the table's value at every node; luminance = their Y.
    std::vector<float> spectra(n_phi * n_theta * n_lambda * n * n, 0.0f);
    std::vector<float> luminance(n_phi * n_theta * n * n, 0.0f);
    for (std::size_t p = 0; p < n_phi; ++p) {
        for (std::size_t t = 0; t < n_theta; ++t) {
            const Direction wi = incident(p, t);
            const double param[2] = {double(nodes.phi_rad[p]), double(nodes.theta_rad[t])};
            const double sigma_i =
                sigma.Evaluate(ThetaToU(SphericalTheta(wi)), PhiToU(SphericalPhi(wi)), nullptr);
            float* lum = luminance.data() + (p * n_theta + t) * n * n;
            double lum_total = 0.0;
            for (std::size_t j = 0; j < n; ++j) {
                for (std::size_t i = 0; i < n; ++i) {
                    const Warp2D::Point u =
                        vndf.Sample(double(i) / double(n - 1), double(j) / double(n - 1), param);
                    const double phi_m = UToPhi(u.y) + (nodes.isotropic ? SphericalPhi(wi) : 0.0);
                    const Direction m = FromSpherical(UToTheta(u.x), phi_m);
                    const double c = Dot(wi, m);
                    const Direction wo{2 * c * m.x - wi.x, 2 * c * m.y - wi.y, 2 * c * m.z - wi.z};
                    if (wo.z <= 0.0) continue;
                    const HalfVector h = HalfVectorCoordinates(wi, wo, nodes.isotropic);
                    if (!h.valid) continue;
                    const double scale = wo.z * 4.0 * sigma_i / ndf.Evaluate(h.u0, h.u1, nullptr);
                    double y = 0.0;
                    for (std::size_t l = 0; l < n_lambda; ++l) {
                        const double v = std::max(0.0, bsdf.Eval(wi, wo, lambda[l])) * scale;
                        spectra[(((p * n_theta + t) * n_lambda + l) * n + j) * n + i] = float(v);
                        y += weights[l] * v;
                    }
                    lum[j * n + i] = float(y);
                    lum_total += y;
                }
            }
            // A slice that reflects nothing still needs a density the loaders
            // can normalise: uniform (its values are all 0 anyway).
            if (!(lum_total > 0.0)) std::fill(lum, lum + n * n, 1.0f);
        }
    }

    // 4. The file.
    const std::string description =
        options.description.empty() ? DefaultDescription(table) : options.description;
    std::vector<float> lambda_f(lambda.begin(), lambda.end());
    std::vector<OutField> fields;
    fields.push_back({"description", TensorDtype::kUInt8, {description.size()}, description});
    fields.push_back({"jacobian", TensorDtype::kUInt8, {1}, std::string(1, '\1')});
    fields.push_back(FloatField("theta_i", {n_theta}, nodes.theta_rad));
    fields.push_back(FloatField("phi_i", {n_phi}, nodes.phi_rad));
    fields.push_back(FloatField("wavelengths", {n_lambda}, lambda_f));
    fields.push_back(FloatField("ndf", {n, n}, micro.ndf));
    fields.push_back(FloatField("sigma", {n, n}, micro.sigma));
    fields.push_back(FloatField("vndf", {n_phi, n_theta, n, n}, vndf_values));
    fields.push_back(FloatField("luminance", {n_phi, n_theta, n, n}, luminance));
    fields.push_back(FloatField("spectra", {n_phi, n_theta, n_lambda, n, n}, spectra));
    WriteFileAtomically(path, Serialise(fields));
}

bool LooksLikeRglFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    char magic[12];
    if (!in.read(magic, 12)) return false;
    return std::memcmp(magic, kMagic, 12) == 0;
}

std::string_view TensorDtypeName(TensorDtype dtype) {
    switch (dtype) {
        case TensorDtype::kUInt8:
            return "uint8";
        case TensorDtype::kInt8:
            return "int8";
        case TensorDtype::kUInt16:
            return "uint16";
        case TensorDtype::kInt16:
            return "int16";
        case TensorDtype::kUInt32:
            return "uint32";
        case TensorDtype::kInt32:
            return "int32";
        case TensorDtype::kUInt64:
            return "uint64";
        case TensorDtype::kInt64:
            return "int64";
        case TensorDtype::kFloat16:
            return "float16";
        case TensorDtype::kFloat32:
            return "float32";
        case TensorDtype::kFloat64:
            return "float64";
    }
    return "invalid";
}

std::size_t TensorDtypeSize(TensorDtype dtype) {
    switch (dtype) {
        case TensorDtype::kUInt8:
        case TensorDtype::kInt8:
            return 1;
        case TensorDtype::kUInt16:
        case TensorDtype::kInt16:
        case TensorDtype::kFloat16:
            return 2;
        case TensorDtype::kUInt32:
        case TensorDtype::kInt32:
        case TensorDtype::kFloat32:
            return 4;
        case TensorDtype::kUInt64:
        case TensorDtype::kInt64:
        case TensorDtype::kFloat64:
            return 8;
    }
    return 0;
}

std::size_t RglFile::Field::element_count() const {
    std::size_t count = 1;
    for (std::uint64_t s : shape) count *= static_cast<std::size_t>(s);
    return count;
}

std::vector<float> RglFile::Field::AsFloats() const {
    if (dtype != TensorDtype::kFloat32) {
        throw DataError(fmt::format("RGL field '{}': dtype {}, expected float32", name,
                                    TensorDtypeName(dtype)));
    }
    std::vector<float> out(element_count());
    for (std::size_t i = 0; i < out.size(); ++i) {
        std::uint32_t bits = 0;
        for (int b = 0; b < 4; ++b) bits |= std::uint32_t(data[4 * i + b]) << (8 * b);
        std::memcpy(&out[i], &bits, 4);
    }
    return out;
}

struct RglFile::Model {
    bool isotropic = true;
    std::vector<float> theta_i, phi_i, wavelengths;
    std::string description;
    Warp2D ndf, sigma, vndf, luminance, spectra;
};

namespace {

std::string ShapeText(const std::vector<std::uint64_t>& shape) {
    std::string s = "[";
    for (std::size_t i = 0; i < shape.size(); ++i)
        s += fmt::format("{}{}", i ? ", " : "", shape[i]);
    return s + "]";
}

// The file's bytes with bounds-checked little-endian reads.
class Cursor {
  public:
    Cursor(const std::string& path, const std::string& bytes) : path_(path), bytes_(bytes) {}
    std::uint64_t Get(int size, const std::string& what) {
        if (pos_ + std::size_t(size) > bytes_.size()) {
            throw DataError(
                fmt::format("{}: RGL tensor file truncated: {} ends past the file's {} "
                            "bytes",
                            path_, what, bytes_.size()));
        }
        std::uint64_t v = 0;
        for (int b = 0; b < size; ++b)
            v |= std::uint64_t(std::uint8_t(bytes_[pos_ + b])) << (8 * b);
        pos_ += std::size_t(size);
        return v;
    }
    std::string Bytes(std::size_t size, const std::string& what) {
        if (pos_ + size > bytes_.size()) {
            throw DataError(
                fmt::format("{}: RGL tensor file truncated: {} ends past the file's {} "
                            "bytes",
                            path_, what, bytes_.size()));
        }
        std::string s = bytes_.substr(pos_, size);
        pos_ += size;
        return s;
    }

  private:
    const std::string& path_;
    const std::string& bytes_;
    std::size_t pos_ = 0;
};

void CheckIncreasing(const std::string& path, const std::string& name,
                     const std::vector<float>& v) {
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (!std::isfinite(v[i])) {
            throw DataError(fmt::format("{}: field '{}': value {} is not finite", path, name, i));
        }
        if (i > 0 && !(v[i] > v[i - 1])) {
            throw DataError(fmt::format(
                "{}: field '{}': values must increase (the loaders interpolate between them), "
                "but [{}] = {} follows {}",
                path, name, i, v[i], v[i - 1]));
        }
    }
}

}  // namespace

RglFile RglFile::Read(const std::string& path) {
    const std::string bytes = ReadFileToString(path);
    RglFile file;
    file.path_ = path;
    if (bytes.size() < kHeaderBytes) {
        throw DataError(fmt::format(
            "{}: not an RGL tensor file: {} bytes, fewer than the 18 of the header (truncated?)",
            path, bytes.size()));
    }
    if (std::memcmp(bytes.data(), kMagic, 12) != 0) {
        throw DataError(fmt::format(
            "{}: not an RGL tensor file: it does not start with \"tensor_file\\0\"{}", path,
            bytes.compare(0, 4, "\x76\x2f\x31\x01") == 0
                ? " (it is an OpenEXR file: a bsdfgen BSDF file, read it with 'bsdfgen info')"
                : ""));
    }
    Cursor cursor(path, bytes);
    cursor.Bytes(12, "the magic");
    file.version_major_ = int(cursor.Get(1, "the version"));
    file.version_minor_ = int(cursor.Get(1, "the version"));
    if (file.version_major_ != 1 || file.version_minor_ != 0) {
        throw DataError(fmt::format("{}: RGL tensor file version {}.{}, the loaders read 1.0 only",
                                    path, file.version_major_, file.version_minor_));
    }
    const std::uint64_t n_fields = cursor.Get(4, "the field count");
    std::set<std::string> names;
    for (std::uint64_t k = 0; k < n_fields; ++k) {
        const std::string what =
            fmt::format("entry {} of the field table ({} fields)", k, n_fields);
        Field f;
        const std::size_t name_length = std::size_t(cursor.Get(2, what));
        f.name = cursor.Bytes(name_length, what);
        const std::size_t ndim = std::size_t(cursor.Get(2, what));
        const std::uint64_t dtype = cursor.Get(1, what);
        f.offset = cursor.Get(8, what);
        if (dtype < 1 || dtype > 11) {
            throw DataError(
                fmt::format("{}: field '{}': unknown dtype code {} (1-11 are uint8 ... "
                            "float64)",
                            path, f.name, dtype));
        }
        f.dtype = static_cast<TensorDtype>(dtype);
        std::uint64_t total = TensorDtypeSize(f.dtype);
        for (std::size_t d = 0; d < ndim; ++d) {
            const std::uint64_t s = cursor.Get(8, what);
            f.shape.push_back(s);
            if (s != 0 && total > bytes.size() / s) {
                throw DataError(
                    fmt::format("{}: field '{}': shape {} holds more bytes than the "
                                "file's {}",
                                path, f.name, ShapeText(f.shape), bytes.size()));
            }
            total *= s;
        }
        if (f.offset > bytes.size() || total > bytes.size() - f.offset) {
            throw DataError(fmt::format(
                "{}: field '{}': data at offset {} of {} bytes ({} {}) end past the file's {} "
                "bytes (truncated?)",
                path, f.name, f.offset, total, TensorDtypeName(f.dtype), ShapeText(f.shape),
                bytes.size()));
        }
        if (!names.insert(f.name).second) {
            throw DataError(
                fmt::format("{}: field '{}' appears twice in the field table", path, f.name));
        }
        f.data.assign(bytes.begin() + std::ptrdiff_t(f.offset),
                      bytes.begin() + std::ptrdiff_t(f.offset + total));
        file.fields_.push_back(std::move(f));
    }

    // The measured BSDF's structure (the checks of both loaders).
    std::vector<std::string> missing;
    for (const char* name : {"description", "jacobian", "theta_i", "phi_i", "ndf", "sigma", "vndf",
                             "luminance", "spectra", "wavelengths"}) {
        if (!file.has_field(name)) missing.push_back(name);
    }
    if (!missing.empty()) {
        std::string list;
        for (const std::string& m : missing) list += (list.empty() ? "'" : ", '") + m + "'";
        throw DataError(fmt::format(
            "{}: RGL tensor file without the field(s) {} that a measured BSDF needs{}", path, list,
            file.has_field("rgb") ? " (an RGB file: Mitsuba 3's RGB variants load it; pbrt-v4 "
                                    "and this reader need 'spectra' and 'wavelengths')"
                                  : ""));
    }
    auto require = [&](const std::string& name, TensorDtype dtype, std::size_t ndim,
                       const std::string& expected) {
        const Field& f = file.field(name);
        if (f.dtype != dtype || f.shape.size() != ndim) {
            throw DataError(fmt::format("{}: field '{}': {} {}, expected {} {}", path, name,
                                        TensorDtypeName(f.dtype), ShapeText(f.shape),
                                        TensorDtypeName(dtype), expected));
        }
        return f.shape;
    };
    require("description", TensorDtype::kUInt8, 1, "of 1 dimension");
    const auto jac = require("jacobian", TensorDtype::kUInt8, 1, "[1]");
    const auto th = require("theta_i", TensorDtype::kFloat32, 1, "of 1 dimension");
    const auto ph = require("phi_i", TensorDtype::kFloat32, 1, "of 1 dimension");
    const auto wl = require("wavelengths", TensorDtype::kFloat32, 1, "of 1 dimension");
    const auto nd = require("ndf", TensorDtype::kFloat32, 2, "of 2 dimensions");
    const auto sg = require("sigma", TensorDtype::kFloat32, 2, "of 2 dimensions");
    const std::string conditional =
        fmt::format("[phi_i, theta_i, n, n] = [{}, {}, n, n]", ph[0], th[0]);
    const auto vn = require("vndf", TensorDtype::kFloat32, 4, conditional);
    const auto lu = require("luminance", TensorDtype::kFloat32, 4, conditional);
    const std::string spectral = fmt::format(
        "[phi_i, theta_i, wavelengths, n, n] = [{}, {}, {}, n, n]", ph[0], th[0], wl[0]);
    const auto sp = require("spectra", TensorDtype::kFloat32, 5, spectral);
    auto shape_error = [&](const std::string& name, const std::vector<std::uint64_t>& shape,
                           const std::string& expected) {
        return DataError(fmt::format("{}: field '{}': shape {}, expected {}", path, name,
                                     ShapeText(shape), expected));
    };
    if (jac[0] != 1) throw shape_error("jacobian", jac, "[1]");
    if (vn[0] != ph[0] || vn[1] != th[0]) throw shape_error("vndf", vn, conditional);
    if (lu[0] != ph[0] || lu[1] != th[0] || lu[2] != lu[3]) {
        throw shape_error("luminance", lu, conditional + " (square)");
    }
    if (sp[0] != ph[0] || sp[1] != th[0] || sp[2] != wl[0] || sp[3] != sp[4]) {
        throw shape_error("spectra", sp, spectral + " (square)");
    }
    if (lu[2] != sp[3] || lu[3] != sp[4]) {
        throw shape_error(
            "luminance", lu,
            fmt::format("the n × n of 'spectra', [{}, {}, {}, {}]", ph[0], th[0], sp[3], sp[4]));
    }
    auto at_least_2x2 = [&](const std::string& name, const std::vector<std::uint64_t>& shape) {
        if (shape[shape.size() - 1] < 2 || shape[shape.size() - 2] < 2) {
            throw shape_error(name, shape, "at least 2 × 2 nodes in its last two dimensions");
        }
    };
    at_least_2x2("ndf", nd);
    at_least_2x2("sigma", sg);
    at_least_2x2("vndf", vn);
    at_least_2x2("spectra", sp);
    if (th[0] < 1 || ph[0] < 1 || wl[0] < 1) {
        throw DataError(
            fmt::format("{}: fields 'theta_i', 'phi_i', 'wavelengths' must hold at "
                        "least one value each ({}, {}, {})",
                        path, th[0], ph[0], wl[0]));
    }
    if (file.field("jacobian").data[0] != 1) {
        throw DataError(fmt::format(
            "{}: field 'jacobian' is 0: the spectra are not divided by D/(4σ); Mitsuba 3 would "
            "read them as they are and pbrt-v4 would still multiply by D/(4σ), so the two "
            "disagree; this reader evaluates jacobian = 1 files only",
            path));
    }

    auto model = std::make_shared<Model>();
    model->theta_i = file.field("theta_i").AsFloats();
    model->phi_i = file.field("phi_i").AsFloats();
    model->wavelengths = file.field("wavelengths").AsFloats();
    CheckIncreasing(path, "theta_i", model->theta_i);
    CheckIncreasing(path, "phi_i", model->phi_i);
    CheckIncreasing(path, "wavelengths", model->wavelengths);
    model->isotropic = model->phi_i.size() <= 2;
    if (!model->isotropic) {
        const double span = double(model->phi_i.back()) - double(model->phi_i.front());
        const long reduction = std::lrint(2.0 * kPi / span);
        if (reduction != 1) {
            throw DataError(fmt::format(
                "{}: field 'phi_i' spans {:.6g}° (a symmetry reduction of {}); pbrt-v4 reads "
                "only files whose azimuths cover the full circle",
                path, span * kDegPerRad, reduction));
        }
    }
    const Field& description = file.field("description");
    model->description.assign(description.data.begin(), description.data.end());
    auto positive_slices = [&](const std::string& name, const std::vector<float>& v,
                               std::size_t slice) {
        for (std::size_t s = 0; s * slice < v.size(); ++s) {
            double total = 0.0;
            for (std::size_t i = 0; i < slice; ++i) {
                const float x = v[s * slice + i];
                if (!std::isfinite(x) || x < 0.0f) {
                    throw DataError(
                        fmt::format("{}: field '{}': value {} is {} (must be finite "
                                    "and >= 0)",
                                    path, name, s * slice + i, x));
                }
                total += x;
            }
            if (!(total > 0.0)) {
                throw DataError(
                    fmt::format("{}: field '{}': slice {} is all zero, a density the "
                                "loaders cannot normalise",
                                path, name, s));
            }
        }
    };
    const std::vector<float> ndf = file.field("ndf").AsFloats();
    const std::vector<float> sigma = file.field("sigma").AsFloats();
    const std::vector<float> vndf = file.field("vndf").AsFloats();
    const std::vector<float> luminance = file.field("luminance").AsFloats();
    const std::vector<float> spectra = file.field("spectra").AsFloats();
    positive_slices("vndf", vndf, std::size_t(vn[2] * vn[3]));
    positive_slices("luminance", luminance, std::size_t(lu[2] * lu[3]));
    for (std::size_t i = 0; i < sigma.size(); ++i) {
        if (!(sigma[i] > 0.0f) || !std::isfinite(sigma[i])) {
            throw DataError(
                fmt::format("{}: field 'sigma': value {} is {} (a projected area, "
                            "must be finite and > 0)",
                            path, i, sigma[i]));
        }
    }
    for (const auto* v : {&ndf, &spectra}) {
        for (float x : *v) {
            if (!std::isfinite(x)) {
                throw DataError(fmt::format("{}: field '{}' holds a value that is not finite", path,
                                            v == &ndf ? "ndf" : "spectra"));
            }
        }
    }
    auto as_double = [](const std::vector<float>& v) {
        return std::vector<double>(v.begin(), v.end());
    };
    model->ndf = Warp2D(ndf, std::size_t(nd[1]), std::size_t(nd[0]), {}, false);
    model->sigma = Warp2D(sigma, std::size_t(sg[1]), std::size_t(sg[0]), {}, false);
    model->vndf = Warp2D(vndf, std::size_t(vn[3]), std::size_t(vn[2]),
                         {as_double(model->phi_i), as_double(model->theta_i)}, true);
    model->luminance = Warp2D(luminance, std::size_t(lu[3]), std::size_t(lu[2]),
                              {as_double(model->phi_i), as_double(model->theta_i)}, true);
    model->spectra = Warp2D(
        spectra, std::size_t(sp[4]), std::size_t(sp[3]),
        {as_double(model->phi_i), as_double(model->theta_i), as_double(model->wavelengths)}, false);
    file.model_ = std::move(model);
    return file;
}

bool RglFile::has_field(const std::string& name) const {
    for (const Field& f : fields_) {
        if (f.name == name) return true;
    }
    return false;
}

const RglFile::Field& RglFile::field(const std::string& name) const {
    for (const Field& f : fields_) {
        if (f.name == name) return f;
    }
    throw DataError(fmt::format("{}: RGL tensor file has no field '{}'", path_, name));
}

std::string RglFile::description() const { return model_->description; }
bool RglFile::isotropic() const { return model_->isotropic; }
const std::vector<float>& RglFile::theta_i_rad() const { return model_->theta_i; }
const std::vector<float>& RglFile::phi_i_rad() const { return model_->phi_i; }
const std::vector<float>& RglFile::wavelengths_nm() const { return model_->wavelengths; }

// pbrt-v4 MeasuredBxDF::f (Dupuy & Jakob 2018 Eq 17 with the VNDF warp of §4):
// f = spectra(R⁻¹(u_m)) · D(u_m) / (4 σ(u_i) cos θo), wi the conditioning
// direction. Differs from pbrt only in computing in double from the float32
// data (pbrt computes in float).
double RglFile::Eval(const Direction& wi_in, const Direction& wo_in, double wavelength_nm) const {
    const Model& m = *model_;
    Direction wi = wi_in, wo = wo_in;
    if (!(wi.z * wo.z > 0.0)) return 0.0;
    if (wi.z < 0.0) {
        wi = {-wi.x, -wi.y, -wi.z};
        wo = {-wo.x, -wo.y, -wo.z};
    }
    const HalfVector h = HalfVectorCoordinates(wi, wo, m.isotropic);
    if (!h.valid) return 0.0;
    const double theta_i = SphericalTheta(wi), phi_i = SphericalPhi(wi);
    const double param[3] = {phi_i, theta_i, wavelength_nm};
    const Warp2D::Point s = m.vndf.Invert(h.u0, h.u1, param);
    const double value = std::max(0.0, m.spectra.Evaluate(s.x, s.y, param));
    return value * m.ndf.Evaluate(h.u0, h.u1, nullptr) /
           (4.0 * m.sigma.Evaluate(ThetaToU(theta_i), PhiToU(phi_i), nullptr) * wo.z);
}

std::optional<Direction> RglFile::WarpPointToOutgoing(const Direction& wi, double s0,
                                                      double s1) const {
    const Model& m = *model_;
    const double phi_i = SphericalPhi(wi);
    const double param[2] = {phi_i, SphericalTheta(wi)};
    const Warp2D::Point u = m.vndf.Sample(s0, s1, param);
    const Direction wm = FromSpherical(UToTheta(u.x), UToPhi(u.y) + (m.isotropic ? phi_i : 0.0));
    const double c = Dot(wi, wm);
    const Direction wo{2 * c * wm.x - wi.x, 2 * c * wm.y - wi.y, 2 * c * wm.z - wi.z};
    if (wo.z <= 0.0) return std::nullopt;
    return wo;
}

std::array<double, 2> RglFile::OutgoingToWarpPoint(const Direction& wi, const Direction& wo) const {
    const Model& m = *model_;
    const HalfVector h = HalfVectorCoordinates(wi, wo, m.isotropic);
    const double param[2] = {SphericalPhi(wi), SphericalTheta(wi)};
    const Warp2D::Point s = m.vndf.Invert(h.u0, h.u1, param);
    return {s.x, s.y};
}

// The loaders' sampling density of wo (pbrt-v4 MeasuredBxDF::PDF without the
// luminance factor): the warp's density over the unit square divided by the
// Jacobian 4 (wo·wm)·2π² u0 sin θm from it to the solid angle of wo.
double RglFile::HemisphericalReflectance(const Direction& wi, double wavelength_nm,
                                         int samples) const {
    const Model& m = *model_;
    if (wi.z <= 0.0 || samples < 1) return 0.0;
    const double phi_i = SphericalPhi(wi);
    const double param[2] = {phi_i, SphericalTheta(wi)};
    double sum = 0.0;
    for (int j = 0; j < samples; ++j) {
        for (int i = 0; i < samples; ++i) {
            const Warp2D::Point u = m.vndf.Sample((i + 0.5) / samples, (j + 0.5) / samples, param);
            const double theta_m = UToTheta(u.x);
            const Direction wm = FromSpherical(theta_m, UToPhi(u.y) + (m.isotropic ? phi_i : 0.0));
            const double c = Dot(wi, wm);
            const Direction wo{2 * c * wm.x - wi.x, 2 * c * wm.y - wi.y, 2 * c * wm.z - wi.z};
            if (wo.z <= 0.0 || u.pdf <= 0.0) continue;
            const double jacobian =
                4.0 * c * std::max(2.0 * kPi * kPi * u.x * std::sin(theta_m), 1e-6);
            const double pdf = u.pdf / jacobian;
            sum += Eval(wi, wo, wavelength_nm) * wo.z / pdf;
        }
    }
    return sum / (double(samples) * double(samples));
}

std::string RglFile::Summary() const {
    const Model& m = *model_;
    std::string out = fmt::format("RGL tensor file {} (version {}.{}, {} fields)\n", path_,
                                  version_major_, version_minor_, fields_.size());
    out += fmt::format("description: {}\n", m.description);
    out += "fields:\n";
    for (const Field& f : fields_) {
        out += fmt::format("  {:<12} {:<8} {:<24} offset {}\n", f.name, TensorDtypeName(f.dtype),
                           ShapeText(f.shape), f.offset);
    }
    auto degrees = [](const std::vector<float>& v) {
        std::string s;
        for (float x : v) s += fmt::format("{}{:.4g}", s.empty() ? "" : ", ", x * kDegPerRad);
        return s;
    };
    out += fmt::format("isotropic: {} (phi_i holds {} value{})\n", m.isotropic ? "yes" : "no",
                       m.phi_i.size(), m.phi_i.size() == 1 ? "" : "s");
    out += fmt::format("theta_i (deg): {}\n", degrees(m.theta_i));
    out += fmt::format("phi_i (deg): {}\n", degrees(m.phi_i));
    std::string wl;
    for (float x : m.wavelengths) wl += fmt::format("{}{:.6g}", wl.empty() ? "" : ", ", x);
    out += fmt::format("wavelengths (nm): {}\n", wl);
    const Field& sp = field("spectra");
    out += fmt::format("warp: {} x {} nodes of spectra and luminance per incident direction\n",
                       sp.shape[3], sp.shape[4]);
    out +=
        "hemispherical reflectance through Eval (theta_i, phi_i in deg; one column per "
        "wavelength):\n";
    for (float phi : m.phi_i) {
        for (float theta : m.theta_i) {
            const Direction wi = FromSpherical(theta, phi);
            out += fmt::format("  {:7.3f} {:8.3f} ", theta * kDegPerRad, phi * kDegPerRad);
            for (float lambda : m.wavelengths) {
                out += fmt::format(" {:.4f}", HemisphericalReflectance(wi, lambda));
            }
            out += "\n";
        }
    }
    return out;
}

}  // namespace microscatter::bsdf
