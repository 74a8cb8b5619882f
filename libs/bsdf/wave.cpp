// Wave optics for the first bounce: the facet (physical-optics) integral and
// the thesis' Monte Carlo estimator of the Kirchhoff integrals, see
// include/microscatter/bsdf/wave.h for the model and its normalisation.
#include <embree3/rtcore.h>
#include <fmt/format.h>
#include <pmmintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <xmmintrin.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstring>
#include <map>
#include <set>
#include <thread>
#include <unordered_map>

#include "embree_scene.h"
#include "microscatter/core/error.h"
#include "microscatter/core/strings.h"
#include "microscatter/spectral/fresnel.h"
#include "wave_internal.h"

// path.h's random numbers (MsUniform, MsSampleKey), so the Monte Carlo
// estimator draws from the same counter-based streams as the path tracer.
#include "kernels/path_host.h"

namespace microscatter::bsdf {

using cd = std::complex<double>;

std::string_view WaveIntegratorName(WaveIntegrator integrator) {
    switch (integrator) {
        case WaveIntegrator::kAuto:
            return "auto";
        case WaveIntegrator::kFacet:
            return "facet";
        case WaveIntegrator::kMonteCarlo:
            return "mc";
        case WaveIntegrator::kOrders:
            return "orders";
    }
    return "?";
}

WaveIntegrator ParseWaveIntegrator(std::string_view name) {
    const std::string lower = ToLower(name);
    for (WaveIntegrator k : {WaveIntegrator::kAuto, WaveIntegrator::kFacet,
                             WaveIntegrator::kMonteCarlo, WaveIntegrator::kOrders}) {
        if (lower == WaveIntegratorName(k)) return k;
    }
    throw InvalidArgument(
        fmt::format("unknown wave integrator '{}': allowed auto, facet, orders, mc", name));
}

double ParseCoherence(std::string_view text) {
    const std::string lower = ToLower(text);
    if (lower == "sun") return kSunCoherenceSigmaUm;
    if (lower == "none") return 0.0;
    std::string number = lower;
    if (number.size() > 2 && number.compare(number.size() - 2, 2, "um") == 0) {
        number.resize(number.size() - 2);
    }
    char* end = nullptr;
    const double value = std::strtod(number.c_str(), &end);
    if (number.empty() || end != number.c_str() + number.size() || !(value > 0.0) ||
        !std::isfinite(value)) {
        throw InvalidArgument(fmt::format(
            "--coherence '{}': expected sun, none or a window sigma such as 8.3um", text));
    }
    return value;
}

std::complex<double> TrianglePhaseIntegral(std::complex<double> alpha, std::complex<double> beta) {
    // The shared facet integral (kernels/phase.h) with the imaginary parts as
    // envelopes: e^{i(x + iy)} = e^{−y}·e^{ix}.
    const MsCx j = MsFacetPhaseIntegral(alpha.real(), beta.real(), alpha.imag(), beta.imag(),
                                        std::exp(-alpha.imag()), std::exp(-beta.imag()),
                                        MsCxPolar(alpha.real()), MsCxPolar(beta.real()));
    return {j.re, j.im};
}

namespace detail {
namespace {

inline MsCx ToMs(cd c) { return MsCxMake(c.real(), c.imag()); }
inline cd FromMs(MsCx c) { return {c.re, c.im}; }

using Clock = std::chrono::steady_clock;

// Facets lit at cos_i below this count as unlit: a wall parallel to the light
// (cos_i = 0 but for the rounding of its normal) would otherwise radiate the
// Neumann (p) part of Kirchhoff's amplitude, −(1 + r_p)·(m·ωo)/2, which does
// not vanish at grazing incidence.
constexpr double kGrazing = 1e-6;

// The most memory the visibility flags (a byte per bin and facet) of a
// slice may take.
constexpr double kMaxFlagBytes = 4e9;

struct V3 {
    double x = 0, y = 0, z = 0;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double Dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 Cross(V3 a, V3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
V3 ToV3(const microgeom::Vec3f& p) { return {double(p.x), double(p.y), double(p.z)}; }

// Direction with direction cosines (x, y) in a hemisphere; false outside the disk.
bool FromCosines(double x, double y, double zsign, V3& d) {
    const double r2 = x * x + y * y;
    if (r2 >= 1.0) return false;
    d = {x, y, zsign * std::sqrt(1.0 - r2)};
    return true;
}

// Amplitude coefficients at a facet's own angle of incidence (cos_i), light
// from the medium of index n1 onto n2, per polarisation: the complex
// reflection coefficients r_s and r_p (Hecht's convention: at normal
// incidence r_p = −r_s, and a perfect conductor has r_s = −1, r_p = +1, the
// Dirichlet and Neumann conditions of scalar theory), the power
// transmittances and cos_t of the refracted ray (0 past the critical angle).
struct FacetFresnel {
    cd r_s, r_p;
    double t_s = 0.0, t_p = 0.0;
    double cos_t = 1.0;
};

// Per wavelength: the media and a table of FacetFresnel over cos_i in [0, 1]
// (linear between entries; the Monte Carlo estimator's hits look it up).
struct Band {
    double lambda_um = 0.55;
    double k0 = 0.0;  // 2π/λ, rad/µm
    double n1 = 1.0;  // incident medium
    double n2 = 1.0;  // transmitted medium (real part; dielectric only)
    bool transmits = false;
    std::vector<FacetFresnel> table;
};
constexpr int kFresnelEntries = 1024;

FacetFresnel EvaluateFresnel(const Material& material, double cos_i, double n1, cd n2,
                             bool transmits) {
    FacetFresnel out;
    cos_i = std::clamp(cos_i, 0.0, 1.0);
    if (material.kind() == MaterialKind::kMirror) {
        const double r = std::sqrt(material.mirror_reflectance());
        out.r_s = -r;
        out.r_p = r;
        return out;
    }
    const spectral::FresnelAmplitudes amp = spectral::FresnelAmplitude(cos_i, n1, n2);
    out.r_s = amp.r_s;
    out.r_p = amp.r_p;
    if (transmits) {
        const spectral::FresnelPower power =
            spectral::FresnelReflectanceTransmittance(cos_i, n1, n2);
        const double sin2_t = (1.0 - cos_i * cos_i) * (n1 * n1) / std::norm(n2);
        out.cos_t = sin2_t >= 1.0 ? 0.0 : std::sqrt(1.0 - sin2_t);
        if (out.cos_t > 0.0) {
            out.t_s = std::max(0.0, power.transmittance_s);
            out.t_p = std::max(0.0, power.transmittance_p);
        }
    }
    return out;
}

FacetFresnel LookUp(const std::vector<FacetFresnel>& table, double cos_i) {
    const double x = std::clamp(cos_i, 0.0, 1.0) * (kFresnelEntries - 1);
    const int k = std::min(int(x), kFresnelEntries - 2);
    const double f = x - k;
    const FacetFresnel& a = table[std::size_t(k)];
    const FacetFresnel& b = table[std::size_t(k) + 1];
    return {a.r_s + (b.r_s - a.r_s) * f, a.r_p + (b.r_p - a.r_p) * f, a.t_s + (b.t_s - a.t_s) * f,
            a.t_p + (b.t_p - a.t_p) * f, a.cos_t + (b.cos_t - a.cos_t) * f};
}

// The amplitudes a of wave.h, s and p, for reflection (observer on the
// incident side) or transmission, for a facet of normal m (toward the light)
// with cos_i = m·ωi, as a(mo) = A + B·mo (mo = m·ωo), times `scale`.
MsWaveAmplitude AmplitudeCoefficients(bool reflection, const FacetFresnel& fr, double cos_i,
                                      double scale) {
    MsWaveAmplitude out{};
    if (reflection) {
        out.a_s = ToMs((1.0 - fr.r_s) * (0.5 * cos_i * scale));
        out.b_s = ToMs((1.0 + fr.r_s) * (-0.5 * scale));
        out.a_p = ToMs((1.0 - fr.r_p) * (0.5 * cos_i * scale));
        out.b_p = ToMs((1.0 + fr.r_p) * (-0.5 * scale));
        return out;
    }
    if (fr.cos_t <= 0.0) return out;
    const double obliquity = std::sqrt(cos_i / fr.cos_t) * 0.5 * scale;
    out.a_s = MsCxMake(std::sqrt(fr.t_s) * obliquity * fr.cos_t, 0.0);
    out.b_s = MsCxMake(-std::sqrt(fr.t_s) * obliquity, 0.0);
    out.a_p = MsCxMake(std::sqrt(fr.t_p) * obliquity * fr.cos_t, 0.0);
    out.b_p = MsCxMake(-std::sqrt(fr.t_p) * obliquity, 0.0);
    return out;
}
struct Amplitudes {
    cd s, p;
};
Amplitudes Amplitude(const MsWaveAmplitude& c, double mo) {
    return {FromMs(c.a_s) + FromMs(c.b_s) * mo, FromMs(c.a_p) + FromMs(c.b_p) * mo};
}

// The finest translation symmetry of a periodic tile: the largest counts
// (nx, ny), at most 64 each, such that shifting the mesh by (w/nx, 0) and
// by (0, h/ny), modulo the tile, maps every vertex onto a vertex and every
// triangle's centroid onto a centroid (within 1e-5 of the tile). A tile of
// nx·ny identical cells has tile integrals T_G = nx·ny·T_G(cell) on the
// cell's reciprocal lattice and 0 between (the copies' phases e^{iG·shift}
// cancel there), so the Poisson sum runs over the cell: (nx·ny)² fewer
// facet evaluations, exactly. The demo's HEMISPHERES tile is 4×4 cells.
struct CellCounts {
    int nx = 1, ny = 1;
};
CellCounts FindCells(const microgeom::Mesh& mesh, const float footprint[4]) {
    const double x0 = footprint[0], y0 = footprint[1];
    const double w = double(footprint[2]) - x0, h = double(footprint[3]) - y0;
    const double tol = 1e-5 * std::max(w, h);
    using Key = std::array<std::int64_t, 3>;
    struct KeyHash {
        std::size_t operator()(const Key& k) const {
            return std::size_t(k[0] * 73856093ll ^ k[1] * 19349663ll ^ k[2] * 83492791ll);
        }
    };
    // Points wrapped into the tile (its right and top edges onto the left and
    // bottom ones), keyed on a grid of 4·tol: a match lies in the point's
    // cell or a neighbour.
    auto wrap = [](double v, double origin, double period, double eps) {
        v = origin + std::fmod(v - origin, period);
        if (v < origin) v += period;
        if (v > origin + period - eps) v -= period;
        return v;
    };
    const double q = 4.0 * tol;
    auto key = [&](double x, double y, double z) {
        return Key{std::int64_t(std::floor(x / q)), std::int64_t(std::floor(y / q)),
                   std::int64_t(std::floor(z / q))};
    };
    struct PointSet {
        std::unordered_multimap<Key, V3, KeyHash> map;
    };
    auto build = [&](const std::vector<V3>& points) {
        PointSet set;
        set.map.reserve(points.size());
        for (const V3& p : points) {
            const V3 wp{wrap(p.x, x0, w, tol), wrap(p.y, y0, h, tol), p.z};
            set.map.emplace(key(wp.x, wp.y, wp.z), wp);
        }
        return set;
    };
    auto contains = [&](const PointSet& set, V3 p) {
        p.x = wrap(p.x, x0, w, tol);
        p.y = wrap(p.y, y0, h, tol);
        const Key k = key(p.x, p.y, p.z);
        for (int dx = -1; dx <= 1; ++dx) {
            for (int dy = -1; dy <= 1; ++dy) {
                for (int dz = -1; dz <= 1; ++dz) {
                    const auto range = set.map.equal_range(Key{k[0] + dx, k[1] + dy, k[2] + dz});
                    for (auto it = range.first; it != range.second; ++it) {
                        const V3 d = it->second - p;
                        // Across the wrap seam a match may sit a period away.
                        const double ex = std::abs(d.x) > 0.5 * w ? w - std::abs(d.x) : d.x;
                        const double ey = std::abs(d.y) > 0.5 * h ? h - std::abs(d.y) : d.y;
                        if (std::abs(ex) <= tol && std::abs(ey) <= tol && std::abs(d.z) <= tol) {
                            return true;
                        }
                    }
                }
            }
        }
        return false;
    };
    std::vector<V3> vertices, centroids;
    vertices.reserve(mesh.positions.size());
    for (const auto& p : mesh.positions) vertices.push_back(ToV3(p));
    centroids.reserve(mesh.triangles.size());
    for (const auto& t : mesh.triangles) {
        centroids.push_back((vertices[t[0]] + vertices[t[1]] + vertices[t[2]]) * (1.0 / 3.0));
    }
    const PointSet vertex_set = build(vertices), centroid_set = build(centroids);
    auto invariant = [&](V3 shift) {
        for (const V3& v : vertices) {
            if (!contains(vertex_set, v + shift)) return false;
        }
        for (const V3& c : centroids) {
            if (!contains(centroid_set, c + shift)) return false;
        }
        return true;
    };
    CellCounts cells;
    for (int n = 64; n >= 2 && cells.nx == 1; --n) {
        if (w / n > tol && invariant({w / n, 0.0, 0.0})) cells.nx = n;
    }
    for (int n = 64; n >= 2 && cells.ny == 1; --n) {
        if (h / n > tol && invariant({0.0, h / n, 0.0})) cells.ny = n;
    }
    return cells;
}

// The directions of a bin: n×n points on a regular lattice inside the pixel
// (direction cosines), and the bins the slice needs.
struct BinSet {
    std::vector<std::size_t> bins;
};

BinSet ActiveBins(const OutgoingGrid& grid, bool upper, bool lower) {
    BinSet set;
    const std::size_t per = grid.bins_per_hemisphere();
    for (std::size_t b = 0; b < grid.bin_count(); ++b) {
        const bool is_upper = b < per;
        if ((is_upper && !upper) || (!is_upper && !lower)) continue;
        // A bin counts when any part of it lies inside the unit disk.
        const std::size_t local = b % per;
        const int i = int(local % std::size_t(grid.width));
        const int j = int(local / std::size_t(grid.width));
        const double x0 = -1.0 + 2.0 * i / grid.width, x1 = -1.0 + 2.0 * (i + 1) / grid.width;
        const double y1 = 1.0 - 2.0 * j / grid.height, y0 = 1.0 - 2.0 * (j + 1) / grid.height;
        const double nx = std::clamp(0.0, x0, x1), ny = std::clamp(0.0, y0, y1);
        if (nx * nx + ny * ny < 1.0) set.bins.push_back(b);
    }
    return set;
}

// Lower-left corner and size of a bin in direction cosines, and its hemisphere sign.
struct BinBox {
    double x0, y0, dx, dy, zsign;
};
BinBox BoxOf(const OutgoingGrid& grid, std::size_t b) {
    const std::size_t per = grid.bins_per_hemisphere();
    const std::size_t local = b % per;
    const int i = int(local % std::size_t(grid.width));
    const int j = int(local / std::size_t(grid.width));
    return {-1.0 + 2.0 * i / grid.width, 1.0 - 2.0 * (j + 1) / grid.height, 2.0 / grid.width,
            2.0 / grid.height, b < per ? 1.0 : -1.0};
}

// The direction of direction cosines (x, y) in a hemisphere, moved inside
// the unit disk (to radius 0.9999) when outside it.
V3 ClampedDirection(double x, double y, double zsign) {
    V3 d;
    if (FromCosines(x, y, zsign, d)) return d;
    const double len = std::hypot(x, y);
    return {x / len * 0.9999, y / len * 0.9999, zsign * std::sqrt(1.0 - 0.9999 * 0.9999)};
}
// The bin (OutgoingGrid index) of direction cosines (x, y) in a hemisphere.
std::size_t BinOf(const OutgoingGrid& grid, double x, double y, double zsign) {
    const int i = std::clamp(int(std::floor((x + 1.0) * 0.5 * grid.width)), 0, grid.width - 1);
    const int j = std::clamp(int(std::floor((1.0 - y) * 0.5 * grid.height)), 0, grid.height - 1);
    return std::size_t(j) * std::size_t(grid.width) + std::size_t(i) +
           (zsign < 0.0 ? grid.bins_per_hemisphere() : 0);
}
// The visibility direction of a bin: its centre.
V3 BinCentre(const BinBox& box) {
    return ClampedDirection(box.x0 + 0.5 * box.dx, box.y0 + 0.5 * box.dy, box.zsign);
}

// Corner phases θ(v) and e^{iθ(v)} of a set of facets, computed once per
// vertex and evaluation (a direction and wavelength, or an order's node) and
// shared by the facets that meet there, so that the facet integral needs no
// sincos per facet: Next() starts an evaluation, Ensure(v, phase) fills
// vertex v's the first time it is asked for in it.
struct CornerPhases {
    std::vector<double> theta;
    std::vector<MsCx> phasor;
    std::vector<std::uint64_t> stamp;
    std::uint64_t current = 0;
    explicit CornerPhases(std::size_t vertices)
        : theta(vertices), phasor(vertices), stamp(vertices, 0) {}
    void Next() { ++current; }
    template <typename Phase>
    void Ensure(std::uint32_t v, Phase&& phase) {
        if (stamp[v] == current) return;
        stamp[v] = current;
        theta[v] = phase(v);
        phasor[v] = MsCxPolar(theta[v]);
    }
};

}  // namespace

struct WaveSolver::Impl {
    const TraceScene& scene;
    const Material& material;
    WaveOptions options;
    int threads;
    mutable EmbreeScene embree;
    mutable tbb::task_arena arena;
    std::unique_ptr<WaveKernel> kernel;     // null: the facet sums on the host
    double center_x = 0.0, center_y = 0.0;  // the window's centre (footprint centre)
    double tile_w = 0.0, tile_h = 0.0;
    // The tile's finest translation symmetry (FindCells; 1×1 when open) and
    // the triangles of one cell, which the lattice's facet sums integrate.
    CellCounts cells;
    double cell_w = 0.0, cell_h = 0.0;
    std::vector<std::size_t> cell_triangles;

    Impl(const TraceScene& s, const Material& m, const WaveOptions& o, int t,
         std::unique_ptr<WaveKernel> k)
        : scene(s), material(m), options(o), threads(t), embree(*s.mesh), kernel(std::move(k)) {
        arena.initialize(threads);
        center_x = 0.5 * (double(s.footprint[0]) + double(s.footprint[2]));
        center_y = 0.5 * (double(s.footprint[1]) + double(s.footprint[3]));
        tile_w = double(s.footprint[2]) - double(s.footprint[0]);
        tile_h = double(s.footprint[3]) - double(s.footprint[1]);
        if (s.periodic) cells = FindCells(*s.mesh, s.footprint);
        cell_w = tile_w / cells.nx;
        cell_h = tile_h / cells.ny;
        for (std::size_t tri_index = 0; tri_index < s.mesh->triangle_count(); ++tri_index) {
            const auto& tri = s.mesh->triangles[tri_index];
            const V3 c = (ToV3(s.mesh->positions[tri[0]]) + ToV3(s.mesh->positions[tri[1]]) +
                          ToV3(s.mesh->positions[tri[2]])) *
                         (1.0 / 3.0);
            if (c.x < s.footprint[0] + cell_w && c.y < s.footprint[1] + cell_h) {
                cell_triangles.push_back(tri_index);
            }
        }
        // A patch whose every face normal points up is a graph z = h(x, y)
        // (its boundary projects onto the footprint's); its Lipschitz
        // constant is the largest |∇h| = |n_xy|/n_z.
        heightfield = true;
        for (std::size_t tri = 0; tri < s.mesh->triangle_count() && heightfield; ++tri) {
            const V3 n = FaceNormal(tri);
            if (!(n.z > 1e-6)) {
                heightfield = false;
                break;
            }
            max_slope = std::max(max_slope, std::hypot(n.x, n.y) / n.z);
        }
    }

    bool heightfield = false;
    double max_slope = 0.0;

    double Sigma() const { return options.coherence_sigma_um; }

    double Window(double x, double y) const {
        const double s = Sigma();
        if (s <= 0.0) return 1.0;
        const double dx = x - center_x, dy = y - center_y;
        return std::exp(-(dx * dx + dy * dy) / (2.0 * s * s));
    }

    // ∫ w² over the illuminated plane: the tile's copies when periodic, the
    // footprint when open.
    double WindowPower() const {
        const double s = Sigma();
        if (s <= 0.0) return tile_w * tile_h;
        if (scene.periodic) return M_PI * s * s;
        // ∫_{x0}^{x1} e^{−(x−c)²/σ²} dx = (σ√π/2)(erf((x1−c)/σ) − erf((x0−c)/σ)).
        auto axis = [&](double half) { return s * std::sqrt(M_PI) * std::erf(half / s); };
        return axis(0.5 * tile_w) * axis(0.5 * tile_h);
    }

    // ∫ w over the plane the Monte Carlo samples are drawn from (its
    // normalising constant).
    double WindowMass() const {
        const double s = Sigma();
        return s <= 0.0 ? tile_w * tile_h : 2.0 * M_PI * s * s;
    }

    // W̃(q_t) = ∫ w(x) e^{i q_t·x} dA' over the plane (the Gaussian; without
    // a window the footprint's rectangle): the far field of a flat
    // interface of unit amplitude, which the coherent part scales.
    cd WindowTransform(double qx, double qy) const {
        const double s = Sigma();
        const double phase = qx * center_x + qy * center_y;
        if (s > 0.0) {
            return std::polar(2.0 * M_PI * s * s * std::exp(-0.5 * s * s * (qx * qx + qy * qy)),
                              phase);
        }
        auto sinc = [](double u) { return std::abs(u) < 1e-8 ? 1.0 : std::sin(u) / u; };
        return std::polar(tile_w * tile_h * sinc(0.5 * qx * tile_w) * sinc(0.5 * qy * tile_h),
                          phase);
    }

    // What the facet sum of an MS_WAVE_MEAN row is divided by to give the
    // mean χ: ∫ w² dA' on an open patch, the tile's area on a periodic one
    // (there the mean is the tile's).
    double MeanNorm() const { return Lattice() ? LatticeArea() : WindowPower(); }

    // The area of the lattice's cell (the Poisson sum's 1/A).
    double LatticeArea() const { return cell_w * cell_h; }

    // Distance along dir to where the ray leaves the slab box; face is
    // 2·axis + (1 if through the maximum side), as path.h's MsBoxExit.
    double BoxExit(V3 org, V3 dir, int& face) const {
        double best = 1e300;
        face = 4;
        const double o[3] = {org.x, org.y, org.z};
        const double d[3] = {dir.x, dir.y, dir.z};
        for (int a = 0; a < 3; ++a) {
            if (d[a] == 0.0) continue;
            const double bound = d[a] > 0.0 ? scene.box_max[a] : scene.box_min[a];
            const double t = (bound - o[a]) / d[a];
            if (t < best) {
                best = t;
                face = 2 * a + (d[a] > 0.0 ? 1 : 0);
            }
        }
        return best;
    }

    // Whether a ray leaves the slab (through its top or bottom) without
    // meeting the surface; wraps at the tile's sides when periodic, and an
    // open patch has nothing beyond its sides.
    bool Unoccluded(V3 org, V3 dir, std::uint64_t& rays) const {
        // From a point of a graph with |∇h| ≤ s, a ray rising (or falling)
        // more steeply than s never meets the graph again: no ray needed.
        if (heightfield && std::abs(dir.z) > max_slope * (1.0 + 1e-9) * std::hypot(dir.x, dir.y)) {
            return true;
        }
        for (int wraps = 0; wraps <= 64; ++wraps) {
            int face = 4;
            const double best = BoxExit(org, dir, face);
            if (best > 0.0) {
                RTCIntersectContext context;
                rtcInitIntersectContext(&context);
                RTCRay ray;
                ray.org_x = float(org.x);
                ray.org_y = float(org.y);
                ray.org_z = float(org.z);
                ray.dir_x = float(dir.x);
                ray.dir_y = float(dir.y);
                ray.dir_z = float(dir.z);
                ray.tnear = 0.0f;
                ray.tfar = float(best);
                ray.time = 0.0f;
                ray.mask = 0xFFFFFFFFu;
                ray.id = 0;
                ray.flags = 0;
                rtcOccluded1(embree.scene(), &context, &ray);
                ++rays;
                if (ray.tfar < 0.0f) return false;  // Embree marks a hit with -inf
            }
            if (face / 2 == 2 || !scene.periodic) return true;
            org = org + dir * std::max(best, 0.0);
            if (face == 0) org.x = scene.box_max[0];
            if (face == 1) org.x = scene.box_min[0];
            if (face == 2) org.y = scene.box_max[1];
            if (face == 3) org.y = scene.box_min[1];
        }
        return false;  // too many wraps: a grazing ray that stays in the slab
    }

    // First hit of a ray entering the slab at lateral (x, y) along dir, with
    // the hit's position unwrapped (continuous across tile copies).
    struct Hit {
        bool hit = false;
        V3 position;
        unsigned prim = 0;
    };
    Hit FirstHit(double x, double y, V3 dir, std::uint64_t& rays) const {
        Hit h;
        double shift_x = 0.0, shift_y = 0.0;
        if (scene.periodic) {
            const double fx = std::floor((x - scene.footprint[0]) / tile_w);
            const double fy = std::floor((y - scene.footprint[1]) / tile_h);
            shift_x = fx * tile_w;
            shift_y = fy * tile_h;
        } else if (x < scene.footprint[0] || x > scene.footprint[2] || y < scene.footprint[1] ||
                   y > scene.footprint[3]) {
            return h;
        }
        V3 org{x - shift_x, y - shift_y, dir.z < 0.0 ? scene.box_max[2] : scene.box_min[2]};
        for (int wraps = 0; wraps <= 64; ++wraps) {
            int face = 4;
            const double best = BoxExit(org, dir, face);
            RTCIntersectContext context;
            rtcInitIntersectContext(&context);
            RTCRayHit rh;
            rh.ray.org_x = float(org.x);
            rh.ray.org_y = float(org.y);
            rh.ray.org_z = float(org.z);
            rh.ray.dir_x = float(dir.x);
            rh.ray.dir_y = float(dir.y);
            rh.ray.dir_z = float(dir.z);
            rh.ray.tnear = 0.0f;
            rh.ray.tfar = float(std::max(best, 0.0));
            rh.ray.time = 0.0f;
            rh.ray.mask = 0xFFFFFFFFu;
            rh.ray.id = 0;
            rh.ray.flags = 0;
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(embree.scene(), &context, &rh);
            ++rays;
            if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
                h.hit = true;
                h.prim = rh.hit.primID;
                h.position = org + dir * double(rh.ray.tfar);
                h.position.x += shift_x;
                h.position.y += shift_y;
                return h;
            }
            if (face / 2 == 2 || !scene.periodic) return h;
            org = org + dir * std::max(best, 0.0);
            if (face == 0) org.x = scene.box_max[0], shift_x -= tile_w;
            if (face == 1) org.x = scene.box_min[0], shift_x += tile_w;
            if (face == 2) org.y = scene.box_max[1], shift_y -= tile_h;
            if (face == 3) org.y = scene.box_min[1], shift_y += tile_h;
        }
        return h;
    }

    // A point of a periodic tile's copy moved into the tile (unchanged when open).
    V3 InTile(V3 p) const {
        if (!scene.periodic) return p;
        p.x -= tile_w * std::floor((p.x - scene.footprint[0]) / tile_w);
        p.y -= tile_h * std::floor((p.y - scene.footprint[1]) / tile_h);
        return p;
    }

    // Unit face normal of a triangle (toward the incident medium outside).
    V3 FaceNormal(std::size_t t) const {
        const std::size_t stride = scene.smooth ? 12 : 3;
        const float* n = scene.face_normals.data() + stride * t;
        return {double(n[0]), double(n[1]), double(n[2])};
    }

    std::vector<Band> Bands(const std::vector<double>& wavelengths_nm, bool from_below) const {
        std::vector<Band> bands;
        for (double nm : wavelengths_nm) {
            Band b;
            b.lambda_um = nm * 1e-3;
            b.k0 = 2.0 * M_PI / b.lambda_um;
            const double outside = material.OutsideIndex(nm);
            const cd inside = material.InsideIndex(nm);
            b.transmits = material.kind() == MaterialKind::kDielectric;
            b.n1 = from_below ? inside.real() : outside;
            b.n2 = from_below ? outside : inside.real();
            const cd n2c = from_below ? cd(outside, 0.0) : inside;
            b.table.resize(kFresnelEntries);
            for (int k = 0; k < kFresnelEntries; ++k) {
                b.table[std::size_t(k)] = EvaluateFresnel(
                    material, double(k) / (kFresnelEntries - 1), b.n1, n2c, b.transmits);
            }
            bands.push_back(std::move(b));
        }
        return bands;
    }

    // The window on a facet of an open patch, linearised about its centroid,
    // w(x) ≈ w(c)·exp(−g·(x − c)), g = (c − centre)/σ², whose envelope
    // across the facet enters the phase integral as an imaginary part (ge1 =
    // g·e1, ge2 = g·e2); envelope = w(c)·exp(g·(c − a))·exp(−⟨|x − c|²⟩/(2σ²)),
    // the last factor the mean of the quadratic term the linearisation drops.
    struct Copy {
        double dx = 0.0, dy = 0.0, envelope = 1.0, ge1 = 0.0, ge2 = 0.0;
        double exp1 = 1.0, exp2 = 1.0;  // e^{−ge1}, e^{−ge2}
    };

    // A flat piece of the surface for the facet integral: a triangle, or a
    // part of one split so that the window is nearly linear across it.
    struct Facet {
        V3 a, e1, e2, m, centroid;  // corner, edges, face normal (outside), centroid
        V3 b, c;                    // the other corners (a + e1, a + e2 before rounding)
        double area2 = 0.0, cos_i = 0.0;
        std::uint32_t va = 0, vb = 0, vc = 0;  // corners in the slice's vertex list
        Copy window;
    };
    // Largest lateral edge a facet may have: half the window's σ. The
    // dropped quadratic term's mean is kept; what varies about it across a
    // facet is below 0.01, and leaves an energy excess of about 3e-4 (1.3e-3
    // at a full σ, measured on a flat mirror against the Gaussian beam's
    // closed form: tests/bsdf/wave_test.cpp).
    double MaxEdge() const { return Sigma() > 0.0 && !Lattice() ? 0.5 * Sigma() : 0.0; }

    // Calls fn(facet) for every facet of the mesh (a, e1, e2, m, centroid,
    // area2 set), splitting triangles until their lateral edges are at most
    // MaxEdge(); under a lattice, those of one cell (FindCells).
    template <typename Fn>
    void ForEachFacet(Fn&& fn) const {
        const microgeom::Mesh& mesh = *scene.mesh;
        const double h = MaxEdge();
        const bool cell = Lattice();
        const std::size_t count = cell ? cell_triangles.size() : mesh.triangle_count();
        for (std::size_t k = 0; k < count; ++k) {
            const std::size_t t = cell ? cell_triangles[k] : k;
            const auto& tri = mesh.triangles[t];
            const V3 n = FaceNormal(t);
            Split(ToV3(mesh.positions[tri[0]]), ToV3(mesh.positions[tri[1]]),
                  ToV3(mesh.positions[tri[2]]), n, h, 0, fn);
        }
    }
    template <typename Fn>
    static void Split(V3 p0, V3 p1, V3 p2, V3 n, double h, int depth, Fn&& fn) {
        // Bisect the longest lateral edge (long thin triangles become a row
        // of pieces, not 4^k slivers), keeping the corners' order (and so the
        // orientation).
        auto lateral = [](V3 a, V3 b) { return std::hypot(a.x - b.x, a.y - b.y); };
        const double l01 = lateral(p0, p1), l12 = lateral(p1, p2), l20 = lateral(p2, p0);
        if (h > 0.0 && depth < 24 && std::max({l01, l12, l20}) > h) {
            if (l01 >= l12 && l01 >= l20) {
                const V3 m = (p0 + p1) * 0.5;
                Split(p0, m, p2, n, h, depth + 1, fn);
                Split(m, p1, p2, n, h, depth + 1, fn);
            } else if (l12 >= l20) {
                const V3 m = (p1 + p2) * 0.5;
                Split(p0, p1, m, n, h, depth + 1, fn);
                Split(p0, m, p2, n, h, depth + 1, fn);
            } else {
                const V3 m = (p2 + p0) * 0.5;
                Split(p0, p1, m, n, h, depth + 1, fn);
                Split(m, p1, p2, n, h, depth + 1, fn);
            }
            return;
        }
        Facet f;
        f.a = p0;
        f.b = p1;
        f.c = p2;
        f.e1 = p1 - p0;
        f.e2 = p2 - p0;
        const V3 c = Cross(f.e1, f.e2);
        f.area2 = std::sqrt(Dot(c, c));
        if (!(f.area2 > 0.0)) return;
        f.m = n;
        f.centroid = (p0 + p1 + p2) * (1.0 / 3.0);
        fn(f);
    }
    std::size_t FacetCount() const {
        std::size_t count = 0;
        ForEachFacet([&](const Facet&) { ++count; });
        return count;
    }

    // Whether the window spans copies of a periodic tile: then the integral
    // over the plane is a sum over the tile's reciprocal lattice (Poisson),
    // see the facet loop.
    bool Lattice() const { return scene.periodic && Sigma() > 0.0; }

    // The window on a facet of an open patch (or none): linearised about the
    // centroid, see Copy. False when the window is negligible there (w ≤ 1e-4).
    bool WindowOn(const Facet& f, Copy& cp) const {
        const double sigma = Sigma();
        cp = Copy{};
        if (sigma <= 0.0 || Lattice()) return true;
        const double w = Window(f.centroid.x, f.centroid.y);
        if (w <= 1e-4) return false;
        // ⟨|x − c|²⟩ over a triangle = (|e1|² + |e2|² + |e1 − e2|²)/36 (lateral).
        auto lat2 = [](V3 v) { return v.x * v.x + v.y * v.y; };
        const double spread = (lat2(f.e1) + lat2(f.e2) + lat2(f.e1 - f.e2)) / 36.0;
        const double gx = (f.centroid.x - center_x) / (sigma * sigma);
        const double gy = (f.centroid.y - center_y) / (sigma * sigma);
        cp.ge1 = gx * f.e1.x + gy * f.e1.y;
        cp.ge2 = gx * f.e2.x + gy * f.e2.y;
        const V3 ca = f.centroid - f.a;
        cp.envelope = w * std::exp(gx * ca.x + gy * ca.y - spread / (2.0 * sigma * sigma));
        cp.exp1 = std::exp(-cp.ge1);
        cp.exp2 = std::exp(-cp.ge2);
        return true;
    }

    // Finest angular scale of |I|² in direction cosines (the spacing that
    // resolves a diffraction peak), and the number of directions per bin axis.
    // needed: the number before the cap of 8 (above it, peaks are narrower
    // than the directions sample them).
    int AutoSubsamples(const std::vector<double>& wavelengths_nm, const OutgoingGrid& grid,
                       int* needed = nullptr) const {
        double n_max = 1.0;
        for (double nm : wavelengths_nm) {
            n_max = std::max({n_max, material.OutsideIndex(nm),
                              material.kind() == MaterialKind::kDielectric
                                  ? material.InsideIndex(nm).real()
                                  : 1.0});
        }
        const double lambda = wavelengths_nm.front() * 1e-3 / n_max;
        const double length = std::max(tile_w, tile_h);
        double spacing;
        const double s = Sigma();
        if (s > 0.0 && (scene.periodic || 6.0 * s < std::min(tile_w, tile_h))) {
            // A Gaussian window makes each peak a Gaussian of standard deviation
            // λ/(2√2 π σ) in direction cosines; sampled at 1.25 of it, the sum
            // over bins integrates the peak to ~1e-5 (the Poisson summation
            // error 2·exp(−2π²/1.25²)).
            spacing = 1.25 * lambda / (2.0 * std::sqrt(2.0) * M_PI * s);
        } else {
            // The footprint's sinc: half its main lobe λ/L.
            spacing = 0.5 * lambda / length;
        }
        const double bin = 2.0 / std::min(grid.width, grid.height);
        const int n = int(std::min(std::ceil(bin / spacing), 1e6));
        if (needed != nullptr) *needed = n;
        return std::clamp(n, 1, 8);
    }

    // The host's evaluator of WaveRows over a slice's WaveFacets (wave_internal.h): per row,
    // direction and wavelength each corner's phase once (shared by the facets that meet there; so
    // the facet integral needs no sincos), then the facets' sum.
    void EvaluateRows(const WaveFacets& lit, const WaveRows& work, const std::vector<V3>& vertices,
                      const std::vector<double>& vertex_wi,
                      const std::vector<std::array<std::uint32_t, 3>>& corners,
                      std::vector<MsCx>& out) const {
        const MsWaveParams& p = lit.params;
        const std::size_t n_sub = std::size_t(p.n_sub), n_dirs = n_sub * n_sub;
        const std::size_t n_lambda = std::size_t(p.n_lambda), n_facets = std::size_t(p.n_facets);
        out.assign(work.rows.size() * n_dirs * n_lambda * 2, MsCxMake(0.0, 0.0));
        const V3 wi{p.wi[0], p.wi[1], p.wi[2]};
        arena.execute([&] {
            tbb::parallel_for(
                tbb::blocked_range<std::size_t>(0, work.rows.size(), 1),
                [&](const tbb::blocked_range<std::size_t>& range) {
                    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
                    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
                    CornerPhases cp(vertices.size());
                    std::vector<cd> amp_s, amp_p;
                    for (std::size_t r = range.begin(); r != range.end(); ++r) {
                        const MsWaveRow& row = work.rows[r];
                        const std::size_t side = row.reflection ? 0 : 1;
                        const std::uint32_t* list = work.list.data() + row.begin;
                        const std::size_t count = row.count;
                        amp_s.resize(count);
                        amp_p.resize(count);
                        for (std::size_t sy = 0; sy < n_sub; ++sy) {
                            for (std::size_t sx = 0; sx < n_sub; ++sx) {
                                double w[3];
                                if (!MsSubDirection(row.x0, row.y0, row.dx, row.dy, row.zsign,
                                                    int(n_sub), int(sx), int(sy), w)) {
                                    continue;
                                }
                                const V3 wo{w[0], w[1], w[2]};
                                const std::size_t k = sy * n_sub + sx;
                                for (std::size_t l = 0; l < n_lambda; ++l) {
                                    const double c1 = lit.k[3 * l], c2 = lit.k[3 * l + 1 + side];
                                    const double qx = c1 * wi.x + c2 * wo.x;
                                    const double qy = c1 * wi.y + c2 * wo.y;
                                    const double qz = c1 * wi.z + c2 * wo.z;
                                    const MsWaveAmplitude* table =
                                        lit.amplitudes.data() + (l * 2 + side) * n_facets;
                                    for (std::size_t idx = 0; idx < count; ++idx) {
                                        const MsWaveFacet& f = lit.facets[list[idx]];
                                        MsCx a_s, a_p;
                                        MsAmplitudeAt(table[list[idx]],
                                                      f.m[0] * wo.x + f.m[1] * wo.y + f.m[2] * wo.z,
                                                      &a_s, &a_p);
                                        amp_s[idx] = FromMs(a_s);
                                        amp_p[idx] = FromMs(a_p);
                                    }
                                    // The corners' phases theta = phase(v) for the
                                    // listed facets (each vertex once).
                                    auto phases = [&](auto&& phase) {
                                        cp.Next();
                                        for (std::size_t idx = 0; idx < count; ++idx) {
                                            for (std::uint32_t v : corners[list[idx]]) {
                                                cp.Ensure(v, phase);
                                            }
                                        }
                                    };
                                    // Σ a·∫ e^{iθ} over the facets, under the window
                                    // (0: none, 1: w, 2: w²).
                                    auto facet_sum = [&](int window, cd& sum_s, cd& sum_p) {
                                        sum_s = 0.0;
                                        sum_p = 0.0;
                                        for (std::size_t idx = 0; idx < count; ++idx) {
                                            const MsWaveFacet& f = lit.facets[list[idx]];
                                            const auto& c = corners[list[idx]];
                                            const cd total = FromMs(MsFacetTerm(
                                                cp.theta[c[0]], cp.theta[c[1]], cp.theta[c[2]],
                                                cp.phasor[c[0]], cp.phasor[c[1]], cp.phasor[c[2]],
                                                f.envelope, f.ge1, f.ge2, f.exp1, f.exp2, window));
                                            sum_s += amp_s[idx] * total;
                                            sum_p += amp_p[idx] * total;
                                        }
                                    };
                                    cd sum_s = 0.0, sum_p = 0.0;
                                    if (row.kind == MS_WAVE_MEAN) {
                                        // The mean field: q_z only, under w² (open)
                                        // or over the tile (periodic).
                                        phases([&](std::uint32_t v) { return qz * vertices[v].z; });
                                        facet_sum(p.lattice ? 0 : 2, sum_s, sum_p);
                                    } else if (!p.lattice) {
                                        phases([&](std::uint32_t v) {
                                            return c1 * vertex_wi[v] + c2 * Dot(wo, vertices[v]);
                                        });
                                        facet_sum(1, sum_s, sum_p);
                                    } else {
                                        // Poisson summation over the tile's copies under
                                        // the Gaussian window: I = (1/A) Σ_G W̃(q_t − G) T_G,
                                        // T_G = ∫_tile a e^{i(G·x_t + q_z z)} dA and
                                        // W̃(κ) = 2πσ² e^{iκ·c} e^{−σ²|κ|²/2} (c the centre).
                                        const double sigma = p.sigma, reach = p.reach;
                                        for (long i = long(std::ceil((qx - reach) / p.gx0));
                                             i <= long(std::floor((qx + reach) / p.gx0)); ++i) {
                                            for (long jy = long(std::ceil((qy - reach) / p.gy0));
                                                 jy <= long(std::floor((qy + reach) / p.gy0));
                                                 ++jy) {
                                                const double gx = double(i) * p.gx0;
                                                const double gy = double(jy) * p.gy0;
                                                const double kx = qx - gx, ky = qy - gy;
                                                const double k2 = kx * kx + ky * ky;
                                                if (k2 > reach * reach) continue;
                                                const cd weight = FromMs(MsPoissonWeight(
                                                    kx, ky, sigma, p.area, p.cx, p.cy));
                                                phases([&](std::uint32_t v) {
                                                    const V3& x = vertices[v];
                                                    return gx * x.x + gy * x.y + qz * x.z;
                                                });
                                                cd ts, tp;
                                                facet_sum(0, ts, tp);
                                                sum_s += weight * ts;
                                                sum_p += weight * tp;
                                            }
                                        }
                                    }
                                    const std::size_t at = ((r * n_dirs + k) * n_lambda + l) * 2;
                                    out[at] = ToMs(sum_s);
                                    out[at + 1] = ToMs(sum_p);
                                }
                            }
                        }
                    }
                },
                tbb::simple_partitioner());
        });
    }

    // The steps of Compute, which share one SliceContext (below).
    struct SliceContext;
    struct LitSet;
    struct OrderSet;
    void Prepare(SliceContext& c, const IncidentDirection& incident,
                 const std::vector<double>& wavelengths_nm, const OutgoingGrid& grid) const;
    // Facets lit by ωi (facing it, centroid unshadowed, inside the window),
    // their shared corners, amplitude tables and Fresnel coefficients; adds
    // their geometric masked light (C5 Eq 20's Φ1_msk) to c.
    LitSet CollectLitFacets(SliceContext& c) const;
    void AddGeometricMasked(SliceContext& c, V3 point, V3 m, double cos_i, double weight,
                            const FacetFresnel* fresnel, std::size_t stride,
                            std::uint64_t& rays) const;
    // Per bin c.bins[first, last) and lit facet: 0 facing away from the
    // bin's centre, 1 seen toward it, 2 masked (Embree, the host's threads).
    void VisibilityFlags(SliceContext& c, const LitSet& lit, std::size_t first, std::size_t last,
                         std::vector<std::uint8_t>& flags) const;
    void IntegrateFacets(SliceContext& c, int n_sub,
                         const std::function<void(double)>& progress) const;
    void IntegrateOrders(SliceContext& c, int n_sub, double tolerance,
                         const std::function<void(double)>& progress) const;
    // bins: the bins to estimate (all active ones, or a pilot's subset).
    void IntegrateMonteCarlo(SliceContext& c, int n_sub, std::uint64_t updates,
                             std::uint64_t key) const;
    // The reciprocal-lattice orders that reach a slice's bins, per wavelength
    // and side, with their interpolation nodes (IntegrateOrders).
    OrderSet EnumerateOrders(const SliceContext& c) const;
    void Finish(SliceContext& c) const;
};

WaveSolver::WaveSolver(const TraceScene& scene, const Material& material,
                       const WaveOptions& options, int threads, std::unique_ptr<WaveKernel> kernel)
    : impl_(std::make_unique<Impl>(
          scene, material, options,
          threads > 0 ? threads : std::max(1, int(std::thread::hardware_concurrency())),
          std::move(kernel))) {}

WaveSolver::~WaveSolver() = default;

double WaveSolver::WindowPower() const { return impl_->WindowPower(); }

// What the steps of one slice share: the incidence, the media per
// wavelength, the bins, and the result with its bookkeeping.
struct WaveSolver::Impl::SliceContext {
    V3 wi;
    bool from_below = false;
    double cos_theta_i = 1.0;
    std::vector<Band> bands;
    std::size_t n_lambda = 0;
    bool transmits = false;
    bool upper_refl = true;  // the reflection hemisphere is the light's
    const OutgoingGrid* grid = nullptr;
    std::vector<std::size_t> bins;  // the bins to compute
    double w2 = 0.0, eps = 0.0;
    // The window's spectral reach 4.3/σ (|W̃|² below 1e-8 of its peak beyond); 0 without one.
    double reach = 0.0;
    WaveSlice out;
    std::vector<double> masked_geometric;                      // Φ1_msk per wavelength
    std::vector<std::vector<double>> masked_bins, noise_bins;  // [l][b]
    std::atomic<std::uint64_t> rays{0}, evaluations{0};

    // The result's arrays, zeroed (Prepare leaves them empty: the plan
    // enumerates orders without them).
    void AllocateResult();
    bool Reflection(const BinBox& box) const { return (box.zsign > 0.0) == upper_refl; }
    // Q = c1·ωi + c2·ωo (kernels/phase.h's k): c1 = −k0 n1, c2 = −k0 n_o.
    double C1(std::size_t l) const { return -bands[l].k0 * bands[l].n1; }
    double C2(std::size_t l, bool reflection) const {
        return -bands[l].k0 * (reflection ? bands[l].n1 : bands[l].n2);
    }
    // f = n_o² |I|² / (λ² W2 cosθi |cosθo|).
    double Scale(std::size_t l, bool reflection, double cos_o) const {
        const Band& b = bands[l];
        const double n_o = reflection ? b.n1 : b.n2;
        return n_o * n_o / (b.lambda_um * b.lambda_um * w2 * cos_theta_i * std::abs(cos_o));
    }
    // Whether the coherent field χ·W̃(q_t) reaches a bin: σ|q_t| ≤ 4.3
    // somewhere in it at some wavelength; q_t/c2 = ωo_t − p, p the specular
    // (refracted) direction's cosines. Always without a window.
    bool NearSpecular(const BinBox& box, bool reflection) const {
        if (reach <= 0.0) return true;
        for (std::size_t l = 0; l < n_lambda; ++l) {
            const double c1 = C1(l), c2 = C2(l, reflection);
            const double px = -c1 / c2 * wi.x, py = -c1 / c2 * wi.y;
            const double ddx = std::max({box.x0 - px, 0.0, px - (box.x0 + box.dx)});
            const double ddy = std::max({box.y0 - py, 0.0, py - (box.y0 + box.dy)});
            if (std::abs(c2) * std::hypot(ddx, ddy) <= reach) return true;
        }
        return false;
    }
    // The directions of a bin: n×n points on a regular lattice inside it
    // (direction cosines); false for those outside the unit disk.
    static bool SubDirection(const BinBox& box, int n_sub, int sx, int sy, V3& wo) {
        double w[3];
        if (!MsSubDirection(box.x0, box.y0, box.dx, box.dy, box.zsign, n_sub, sx, sy, w)) {
            return false;
        }
        wo = {w[0], w[1], w[2]};
        return true;
    }
};

// The lit facets of a slice as the deterministic integrators take them.
struct WaveSolver::Impl::LitSet {
    std::vector<Facet> facets;
    std::vector<V3> vertices;  // their corners, each once
    std::vector<std::array<std::uint32_t, 3>> corners;
    WaveFacets tables;                  // kernels/phase.h's layout
    std::vector<FacetFresnel> fresnel;  // [l·facets + f]
};

void WaveSolver::Impl::Prepare(SliceContext& c, const IncidentDirection& incident,
                               const std::vector<double>& wavelengths_nm,
                               const OutgoingGrid& grid) const {
    const Direction wd = incident.ToDirection();
    c.wi = {wd.x, wd.y, wd.z};
    c.from_below = incident.from_below;
    c.cos_theta_i = std::abs(c.wi.z);
    c.bands = Bands(wavelengths_nm, c.from_below);
    c.n_lambda = c.bands.size();
    c.transmits = c.bands.front().transmits;
    c.upper_refl = !c.from_below;
    c.grid = &grid;
    c.bins = ActiveBins(grid, c.upper_refl || c.transmits, !c.upper_refl || c.transmits).bins;
    c.w2 = WindowPower();
    c.eps = double(scene.eps);
    c.reach = Sigma() > 0.0 ? 4.3 / Sigma() : 0.0;
}

void WaveSolver::Impl::SliceContext::AllocateResult() {
    const std::size_t n = n_lambda, count = grid->bin_count();
    out.f.assign(n, std::vector<double>(count, 0.0));
    out.standard_error.assign(n, std::vector<double>(count, 0.0));
    out.coherent.assign(n, std::vector<double>(count, 0.0));
    out.reflected.assign(n, 0.0);
    out.transmitted.assign(n, 0.0);
    out.noise.assign(n, 0.0);
    masked_geometric.assign(n, 0.0);
    masked_bins.assign(n, std::vector<double>(count, 0.0));
}

// Φ1_msk of C5 Eq 20: adds to masked_geometric what geometric optics' first
// bounce at `point` (normal m toward the light, cos_i = m·ωi, carrying
// `weight` of the incident flux) sends into the surface again: its mirror
// ray into the light's hemisphere and its refracted ray into the other
// (only light the first bounce could send there too counts: Eq 20 compares
// the two per outgoing bin). fresnel[l·stride]: at wavelength l.
void WaveSolver::Impl::AddGeometricMasked(SliceContext& c, V3 point, V3 m, double cos_i,
                                          double weight, const FacetFresnel* fresnel,
                                          std::size_t stride, std::uint64_t& ray_count) const {
    const V3 mirror = m * (2.0 * cos_i) - c.wi;
    const bool mirror_masked =
        (mirror.z > 0.0) == c.upper_refl && !Unoccluded(point + m * c.eps, mirror, ray_count);
    for (std::size_t l = 0; l < c.n_lambda; ++l) {
        const FacetFresnel& fr = fresnel[l * stride];
        if (mirror_masked) {
            c.masked_geometric[l] += weight * 0.5 * (std::norm(fr.r_s) + std::norm(fr.r_p));
        }
        if (c.transmits && fr.cos_t > 0.0) {
            const double eta = c.bands[l].n1 / c.bands[l].n2;
            const V3 refracted = c.wi * -eta + m * (eta * cos_i - fr.cos_t);
            if ((refracted.z > 0.0) != c.upper_refl &&
                !Unoccluded(point - m * c.eps, refracted, ray_count)) {
                c.masked_geometric[l] += weight * 0.5 * (fr.t_s + fr.t_p);
            }
        }
    }
}

WaveSolver::Impl::LitSet WaveSolver::Impl::CollectLitFacets(SliceContext& c) const {
    LitSet lit;
    std::uint64_t local_rays = 0;
    // Facets share corners: the host evaluators compute their phases
    // e^{iQ·v} once per vertex and direction (the facet integral then needs
    // no sincos).
    struct KeyHash {
        std::size_t operator()(const std::array<double, 3>& k) const {
            std::size_t h = 1469598103934665603ull;
            for (double d : k) {
                std::uint64_t bits;
                std::memcpy(&bits, &d, sizeof bits);
                h = (h ^ bits) * 1099511628211ull;
            }
            return h;
        }
    };
    std::unordered_map<std::array<double, 3>, std::uint32_t, KeyHash> vertex_index;
    auto vertex_id = [&](V3 p) {
        const auto [it, added] = vertex_index.try_emplace(std::array<double, 3>{p.x, p.y, p.z},
                                                          std::uint32_t(lit.vertices.size()));
        if (added) lit.vertices.push_back(p);
        return it->second;
    };
    ForEachFacet([&](Facet f) {
        const V3 m = c.from_below ? f.m * -1.0 : f.m;
        f.m = m;
        f.cos_i = Dot(m, c.wi);
        if (f.cos_i <= kGrazing) return;
        if (!WindowOn(f, f.window)) return;
        if (!Unoccluded(f.centroid + m * c.eps, c.wi, local_rays)) return;
        f.va = vertex_id(f.a);
        f.vb = vertex_id(f.b);
        f.vc = vertex_id(f.c);
        lit.facets.push_back(f);
    });
    c.rays += local_rays;
    const std::size_t n_facets = lit.facets.size(), n_lambda = c.n_lambda;
    lit.corners.resize(n_facets);
    for (std::size_t f = 0; f < n_facets; ++f) {
        lit.corners[f] = {lit.facets[f].va, lit.facets[f].vb, lit.facets[f].vc};
    }

    // What every evaluator takes (kernels/phase.h).
    MsWaveParams& params = lit.tables.params;
    params.wi[0] = c.wi.x;
    params.wi[1] = c.wi.y;
    params.wi[2] = c.wi.z;
    params.sigma = Sigma();
    params.reach = c.reach;
    params.gx0 = 2.0 * M_PI / cell_w;
    params.gy0 = 2.0 * M_PI / cell_h;
    params.area = LatticeArea();
    params.cx = center_x;
    params.cy = center_y;
    params.n_lambda = int(n_lambda);
    params.n_facets = int(n_facets);
    params.lattice = Lattice() ? 1 : 0;
    lit.tables.facets.resize(n_facets);
    for (std::size_t f = 0; f < n_facets; ++f) {
        const Facet& in = lit.facets[f];
        MsWaveFacet& o = lit.tables.facets[f];
        const V3 corners[4] = {in.a, in.b, in.c, in.m};
        double* dst[4] = {o.a, o.b, o.c, o.m};
        for (int k = 0; k < 4; ++k) {
            dst[k][0] = corners[k].x;
            dst[k][1] = corners[k].y;
            dst[k][2] = corners[k].z;
        }
        o.envelope = in.window.envelope;
        o.ge1 = in.window.ge1;
        o.ge2 = in.window.ge2;
        o.exp1 = in.window.exp1;
        o.exp2 = in.window.exp2;
        o.pad = 0.0;
    }
    lit.tables.amplitudes.resize(n_lambda * 2 * n_facets);
    lit.tables.k.resize(3 * n_lambda);
    lit.fresnel.resize(n_lambda * n_facets);
    for (std::size_t l = 0; l < n_lambda; ++l) {
        const Band& bd = c.bands[l];
        const double nm = bd.lambda_um * 1e3;
        const cd n2 = c.from_below ? cd(material.OutsideIndex(nm), 0.0) : material.InsideIndex(nm);
        // Q = k1 − k2 = −k0 (n1 ωi + n_o ωo).
        lit.tables.k[3 * l] = c.C1(l);
        lit.tables.k[3 * l + 1] = c.C2(l, true);
        lit.tables.k[3 * l + 2] = c.C2(l, false);
        for (std::size_t f = 0; f < n_facets; ++f) {
            const Facet& fc = lit.facets[f];
            const FacetFresnel& fr = lit.fresnel[l * n_facets + f] =
                EvaluateFresnel(material, fc.cos_i, bd.n1, n2, c.transmits);
            lit.tables.amplitudes[(l * 2) * n_facets + f] =
                AmplitudeCoefficients(true, fr, fc.cos_i, fc.area2);
            lit.tables.amplitudes[(l * 2 + 1) * n_facets + f] =
                AmplitudeCoefficients(false, fr, fc.cos_i, fc.area2);
        }
    }

    // Φ1_msk of C5 Eq 20 per lit facet, its flux w²·cos_i·area over the window's.
    std::uint64_t geo_rays = 0;
    const double inv = 1.0 / (c.cos_theta_i * (Lattice() ? LatticeArea() : WindowPower()));
    for (std::size_t f = 0; f < n_facets; ++f) {
        const Facet& fc = lit.facets[f];
        const double w = Lattice() ? 1.0 : Window(fc.centroid.x, fc.centroid.y);
        AddGeometricMasked(c, fc.centroid, fc.m, fc.cos_i, w * w * fc.cos_i * 0.5 * fc.area2 * inv,
                           lit.fresnel.data() + f, n_facets, geo_rays);
    }
    c.rays += geo_rays;
    return lit;
}

// Visibility toward bin centres changes only at silhouettes: with sharing
// on, the bins of even (i, j) are traced for every facet, and a bin between
// them takes a facet's flag from its traced neighbours (the up to four of
// even i, j within one bin) when they all agree that it is seen, or all
// that it is masked; a facet they disagree on, or one without traced
// neighbours, is traced. The facing test (m·ωo) is always exact.
void WaveSolver::Impl::VisibilityFlags(SliceContext& c, const LitSet& lit, std::size_t first,
                                       std::size_t last, std::vector<std::uint8_t>& flags) const {
    const OutgoingGrid& grid = *c.grid;
    const std::size_t n_facets = lit.facets.size();
    const std::size_t per = grid.bins_per_hemisphere(), width = std::size_t(grid.width);
    flags.assign((last - first) * n_facets, 0);
    // The chunk's row of each bin (−1: not in it).
    std::vector<std::int64_t> local(grid.bin_count(), -1);
    for (std::size_t r = first; r < last; ++r) local[c.bins[r]] = std::int64_t(r - first);
    auto traced = [&](std::size_t b) {
        const std::size_t k = b % per;
        return !options.share_visibility || ((k % width) % 2 == 0 && (k / width) % 2 == 0);
    };
    for (int pass = 0; pass < 2; ++pass) {
        arena.execute([&] {
            tbb::parallel_for(
                tbb::blocked_range<std::size_t>(first, last, 4),
                [&](const tbb::blocked_range<std::size_t>& range) {
                    std::uint64_t my_rays = 0;
                    std::vector<const std::uint8_t*> neighbours;
                    for (std::size_t r = range.begin(); r != range.end(); ++r) {
                        const std::size_t b = c.bins[r];
                        if (traced(b) != (pass == 0)) continue;
                        const BinBox box = BoxOf(grid, b);
                        const bool reflection = c.Reflection(box);
                        const V3 centre = BinCentre(box);
                        std::uint8_t* row = flags.data() + (r - first) * n_facets;
                        neighbours.clear();
                        if (pass == 1) {
                            const std::int64_t i = std::int64_t((b % per) % width);
                            const std::int64_t j = std::int64_t((b % per) / width);
                            for (std::int64_t dj = -1; dj <= 1; ++dj) {
                                for (std::int64_t di = -1; di <= 1; ++di) {
                                    const std::int64_t ni = i + di, nj = j + dj;
                                    if (ni < 0 || nj < 0 || ni >= grid.width || nj >= grid.height ||
                                        ni % 2 != 0 || nj % 2 != 0) {
                                        continue;
                                    }
                                    const std::size_t nb =
                                        (b / per) * per + std::size_t(nj) * width + std::size_t(ni);
                                    if (local[nb] >= 0) {
                                        neighbours.push_back(flags.data() +
                                                             std::size_t(local[nb]) * n_facets);
                                    }
                                }
                            }
                        }
                        for (std::size_t f = 0; f < n_facets; ++f) {
                            const Facet& fc = lit.facets[f];
                            const double mo = Dot(fc.m, centre);
                            if (reflection ? mo <= 0.0 : mo >= 0.0) continue;
                            if (!neighbours.empty()) {
                                const std::uint8_t v = neighbours.front()[f];
                                bool agree = v != 0;
                                for (const std::uint8_t* n : neighbours) agree = agree && n[f] == v;
                                if (agree) {
                                    row[f] = v;
                                    continue;
                                }
                            }
                            const V3 org = fc.centroid + fc.m * (reflection ? c.eps : -c.eps);
                            row[f] = Unoccluded(org, centre, my_rays) ? 1 : 2;
                        }
                    }
                    c.rays += my_rays;
                },
                tbb::simple_partitioner());
        });
    }
}

void WaveSolver::Impl::IntegrateFacets(SliceContext& c, int n_sub,
                                       const std::function<void(double)>& progress) const {
    const OutgoingGrid& grid = *c.grid;
    LitSet lit = CollectLitFacets(c);
    lit.tables.params.n_sub = n_sub;
    const std::size_t n_facets = lit.facets.size(), n_lambda = c.n_lambda;
    const std::size_t n_dirs = std::size_t(n_sub) * std::size_t(n_sub);
    const bool lattice_mode = Lattice();
    const MsWaveParams& params = lit.tables.params;
    // Per vertex: ωi·v (the incident half of every phase).
    std::vector<double> vertex_wi(lit.vertices.size());
    for (std::size_t v = 0; v < lit.vertices.size(); ++v) {
        vertex_wi[v] = Dot(c.wi, lit.vertices[v]);
    }
    const double norm_mean = MeanNorm();
    const double inv_sub = 1.0 / double(n_dirs);

    // Bins in chunks that keep the rows' facet lists within ~64 M entries,
    // and at least 16 chunks a slice (its progress).
    const std::size_t chunk = std::max<std::size_t>(
        1, std::min(std::size_t(32e6 / double(std::max<std::size_t>(1, n_facets))),
                    (c.bins.size() + 15) / 16));
    if (kernel) kernel->Load(lit.tables);
    WaveRows work;
    std::vector<std::vector<std::uint32_t>> seen, masked;
    std::vector<std::uint8_t> flags;
    const bool all_flags = double(c.bins.size()) * double(n_facets) <= kMaxFlagBytes;
    if (all_flags) VisibilityFlags(c, lit, 0, c.bins.size(), flags);
    std::vector<MsCx> sums;
    for (std::size_t first = 0; first < c.bins.size(); first += chunk) {
        const std::size_t last = std::min(c.bins.size(), first + chunk);
        seen.assign(last - first, {});
        masked.assign(last - first, {});
        // Visibility toward each bin's centre, as facet lists: for the
        // whole slice at once where its flags fit (so that the sharing
        // between neighbouring bins is the per-order evaluator's), else
        // per chunk.
        if (!all_flags) VisibilityFlags(c, lit, first, last, flags);
        for (std::size_t r = first; r < last; ++r) {
            const std::uint8_t* row = flags.data() + (all_flags ? r : r - first) * n_facets;
            for (std::size_t fi = 0; fi < n_facets; ++fi) {
                if (row[fi] != 0)
                    (row[fi] == 1 ? seen : masked)[r - first].push_back(std::uint32_t(fi));
            }
        }
        // Rows: per bin the seen facets under the full wave vector, the
        // masked ones (C5 Eq 20), and, where the window's transform reaches
        // the bin, the seen facets' mean for the coherent part.
        work.rows.clear();
        work.list.clear();
        std::vector<std::array<std::int64_t, 3>> row_of(last - first, {-1, -1, -1});
        for (std::size_t r = first; r < last; ++r) {
            const BinBox box = BoxOf(grid, c.bins[r]);
            const bool reflection = c.Reflection(box);
            auto add = [&](const std::vector<std::uint32_t>& list, int kind, int slot) {
                if (list.empty()) return;
                MsWaveRow row{};
                row.x0 = box.x0;
                row.y0 = box.y0;
                row.dx = box.dx;
                row.dy = box.dy;
                row.zsign = box.zsign;
                row.begin = std::uint32_t(work.list.size());
                row.count = std::uint32_t(list.size());
                row.kind = kind;
                row.reflection = reflection ? 1 : 0;
                row_of[r - first][std::size_t(slot)] = std::int64_t(work.rows.size());
                work.rows.push_back(row);
                work.list.insert(work.list.end(), list.begin(), list.end());
            };
            add(seen[r - first], MS_WAVE_FULL, 0);
            add(masked[r - first], MS_WAVE_FULL, 1);
            if (c.NearSpecular(box, reflection)) add(seen[r - first], MS_WAVE_MEAN, 2);
        }
        if (progress) progress(double(first) / double(c.bins.size()));
        if (work.rows.empty()) continue;
        if (kernel) {
            kernel->Evaluate(work, sums);
        } else {
            EvaluateRows(lit.tables, work, lit.vertices, vertex_wi, lit.corners, sums);
        }
        for (const MsWaveRow& row : work.rows) {
            const std::uint64_t orders =
                lattice_mode && row.kind == MS_WAVE_FULL
                    ? std::uint64_t(std::max(1.0, M_PI * params.reach * params.reach * params.area /
                                                      (4.0 * M_PI * M_PI)))
                    : 1;
            c.evaluations += std::uint64_t(row.count) * n_dirs * n_lambda * orders;
        }
        // |I|² per bin: the mean over its directions.
        for (std::size_t r = first; r < last; ++r) {
            const std::size_t b = c.bins[r];
            const BinBox box = BoxOf(grid, b);
            const bool reflection = c.Reflection(box);
            for (int slot = 0; slot < 3; ++slot) {
                const std::int64_t row = row_of[r - first][std::size_t(slot)];
                if (row < 0) continue;
                for (std::size_t l = 0; l < n_lambda; ++l) {
                    const double c1 = c.C1(l), c2 = c.C2(l, reflection);
                    double acc = 0.0;
                    for (int sy = 0; sy < n_sub; ++sy) {
                        for (int sx = 0; sx < n_sub; ++sx) {
                            V3 wo;
                            if (!SliceContext::SubDirection(box, n_sub, sx, sy, wo)) continue;
                            const std::size_t k = std::size_t(sy * n_sub + sx);
                            const std::size_t at =
                                ((std::size_t(row) * n_dirs + k) * n_lambda + l) * 2;
                            cd vs = FromMs(sums[at]), vp = FromMs(sums[at + 1]);
                            if (slot == 2) {
                                const cd t = WindowTransform(c1 * c.wi.x + c2 * wo.x,
                                                             c1 * c.wi.y + c2 * wo.y) /
                                             norm_mean;
                                vs *= t;
                                vp *= t;
                            }
                            acc += 0.5 * (std::norm(vs) + std::norm(vp)) *
                                   c.Scale(l, reflection, wo.z);
                        }
                    }
                    acc *= inv_sub;
                    if (slot == 0) c.out.f[l][b] = acc;
                    if (slot == 1) c.masked_bins[l][b] = acc;
                    if (slot == 2) c.out.coherent[l][b] = acc;
                }
            }
        }
    }
}

// The per-order evaluator (WaveIntegrator::kOrders). On a periodic tile
// (its cell of area A, reciprocal lattice G; FindCells) under the Gaussian
// window, I(ωo) = Σ_G W̃(q_t − G)/A·T_G(ωo), T_G(ωo) = ∫_cell a V
// e^{i(G·x_t + q_z z)} dA (the facet integral's Poisson sum). T_G depends on
// ωo only through
//   - the amplitude a = A + B·(m·ωo), linear: T_G = S_A + ωo·S_B with
//     S_B = Σ B·m·J over the facets, exactly;
//   - q_z, which spans [q_mid − h, q_mid + h] over the directions within the
//     window's reach of the order (|q_t − G| ≤ 4.3/σ). With the heights
//     centred, T_G·e^{−i q_z z_c} = Σ c e^{i q_z (z − z_c)}, |z − z_c| ≤ Z, is
//     interpolated at n Chebyshev nodes, error ≤ (hZ)^n/(2^{n−1} n!)·Σ|c|
//     (its n-th derivative is below Z^n·Σ|c|); n is the smallest meeting the
//     plan's tolerance. The common factor e^{i q_z z_c} of all orders at one
//     direction drops out of |I|²;
//   - the visibility, taken toward the order's own direction (to a quarter
//     bin) for every direction it reaches: it changes only at silhouettes
//     (the facet integral takes it toward each bin's centre instead).
// Each bin direction then sums the orders within reach coherently. The cost
// is orders × nodes × facets, against the facet integral's bins × n_sub² ×
// ~9 orders × facets.
struct WaveSolver::Impl::OrderSet {
    struct Order {
        std::int64_t i = 0, j = 0;
        std::size_t l = 0;
        bool reflection = true;
        double gx = 0.0, gy = 0.0;
        double q_mid = 0.0, q_half = 0.0;  // its q_z interval
        int nodes = 1;
        std::size_t first = 0;    // its node sums: [first, first + nodes)
        std::size_t ref_bin = 0;  // the bin holding its direction: its visibility
        double zsign = 1.0;
    };
    // Per wavelength and side (l·2 + side, side 1: transmission): the index
    // of order (i, j), −1 where none reaches the hemisphere.
    struct Map {
        std::int64_t i0 = 0, j0 = 0, ni = 0, nj = 0;
        std::vector<std::int32_t> index;
        std::int32_t At(std::int64_t i, std::int64_t j) const {
            if (i < i0 || j < j0 || i >= i0 + ni || j >= j0 + nj) return -1;
            return index[std::size_t((j - j0) * ni + (i - i0))];
        }
    };
    std::vector<Order> orders;
    std::vector<Map> maps;
    std::size_t nodes = 0;
    double worst_bound = 0.0;  // the largest interpolation bound (relative to Σ|c|)
    static constexpr int kMaxNodes = 48;
    static constexpr std::size_t kSums = 16;  // per node: seen s, p; masked s, p; each A, B·m
    // Each order's Chebyshev nodes, the fewest whose bound (relative to the
    // order's Σ|c|) is within tolerance for heights within ±z_half, and
    // where its sums start.
    void AssignNodes(double tolerance, double z_half);
    // The most orders of one wavelength and side.
    std::size_t MostPerBand() const;
};

WaveSolver::Impl::OrderSet WaveSolver::Impl::EnumerateOrders(const SliceContext& c) const {
    OrderSet set;
    const OutgoingGrid& grid = *c.grid;
    const double gx0 = 2.0 * M_PI / cell_w, gy0 = 2.0 * M_PI / cell_h;
    set.maps.resize(c.n_lambda * 2);
    for (std::size_t l = 0; l < c.n_lambda; ++l) {
        for (int side = 0; side < 2; ++side) {
            const bool reflection = side == 0;
            if (!reflection && !c.transmits) continue;
            const double c1 = c.C1(l), c2 = c.C2(l, reflection);
            const double zsign = reflection == c.upper_refl ? 1.0 : -1.0;
            const double rho = c.reach / std::abs(c2);  // the reach in direction cosines
            const double px = c1 * c.wi.x, py = c1 * c.wi.y, extent = std::abs(c2) + c.reach;
            OrderSet::Map& map = set.maps[l * 2 + std::size_t(side)];
            map.i0 = std::int64_t(std::ceil((px - extent) / gx0));
            map.j0 = std::int64_t(std::ceil((py - extent) / gy0));
            map.ni = std::int64_t(std::floor((px + extent) / gx0)) - map.i0 + 1;
            map.nj = std::int64_t(std::floor((py + extent) / gy0)) - map.j0 + 1;
            map.index.assign(std::size_t(map.ni * map.nj), -1);
            for (std::int64_t j = map.j0; j < map.j0 + map.nj; ++j) {
                for (std::int64_t i = map.i0; i < map.i0 + map.ni; ++i) {
                    OrderSet::Order o;
                    o.i = i;
                    o.j = j;
                    o.l = l;
                    o.reflection = reflection;
                    o.zsign = zsign;
                    o.gx = double(i) * gx0;
                    o.gy = double(j) * gy0;
                    // The order's direction cosines (q_t = G there).
                    const double ux = (o.gx - px) / c2, uy = (o.gy - py) / c2;
                    const double r = std::hypot(ux, uy);
                    if (r - rho >= 1.0) continue;
                    const double r_min = std::max(0.0, r - rho), r_max = std::min(1.0, r + rho);
                    const double qa = c1 * c.wi.z + c2 * zsign * std::sqrt(1.0 - r_min * r_min);
                    const double qb = c1 * c.wi.z + c2 * zsign * std::sqrt(1.0 - r_max * r_max);
                    o.q_mid = 0.5 * (qa + qb);
                    o.q_half = 0.5 * std::abs(qa - qb);
                    const double shrink = r > 0.9999 ? 0.9999 / r : 1.0;
                    o.ref_bin = BinOf(grid, ux * shrink, uy * shrink, zsign);
                    map.index[std::size_t((j - map.j0) * map.ni + (i - map.i0))] =
                        std::int32_t(set.orders.size());
                    set.orders.push_back(o);
                }
            }
        }
    }
    return set;
}

void WaveSolver::Impl::OrderSet::AssignNodes(double tolerance, double z_half) {
    nodes = 0;
    worst_bound = 0.0;
    for (Order& o : orders) {
        const double x = o.q_half * z_half;
        double bound = x;  // n = 1
        o.nodes = 1;
        while (bound > tolerance && o.nodes < kMaxNodes) {
            ++o.nodes;
            bound *= x / (2.0 * o.nodes);
        }
        worst_bound = std::max(worst_bound, bound);
        o.first = nodes;
        nodes += std::size_t(o.nodes);
    }
}

std::size_t WaveSolver::Impl::OrderSet::MostPerBand() const {
    std::vector<std::size_t> count(maps.size(), 0);
    std::size_t most = 0;
    for (const Order& o : orders) {
        most = std::max(most, ++count[o.l * 2 + (o.reflection ? 0 : 1)]);
    }
    return most;
}

namespace {

// An order's sum toward ωo from its four (phase.h's MsOrderAccumulate):
// S_A + ωo·S_B.
cd TowardDirection(const MsCx* p, V3 wo) {
    return FromMs(p[0]) + FromMs(p[1]) * wo.x + FromMs(p[2]) * wo.y + FromMs(p[3]) * wo.z;
}

// Barycentric weights of Chebyshev interpolation (first kind, n nodes
// x_k = cos(π(k + ½)/n)) at x in [−1, 1], normalised to sum 1.
void ChebyshevWeights(int n, double x, double* lambda) {
    if (n == 1) {
        lambda[0] = 1.0;
        return;
    }
    double total = 0.0;
    for (int k = 0; k < n; ++k) {
        const double angle = M_PI * (k + 0.5) / n;
        const double d = x - std::cos(angle);
        if (std::abs(d) < 1e-14) {
            for (int m = 0; m < n; ++m) lambda[m] = m == k ? 1.0 : 0.0;
            return;
        }
        lambda[k] = ((k & 1) ? -1.0 : 1.0) * std::sin(angle) / d;
        total += lambda[k];
    }
    for (int k = 0; k < n; ++k) lambda[k] /= total;
}

}  // namespace

void WaveSolver::Impl::IntegrateOrders(SliceContext& c, int n_sub, double tolerance,
                                       const std::function<void(double)>& progress) const {
    const OutgoingGrid& grid = *c.grid;
    const LitSet lit = CollectLitFacets(c);
    const std::size_t n_facets = lit.facets.size(), n_lambda = c.n_lambda;
    if (n_facets == 0) return;
    double z_min = 1e300, z_max = -1e300;
    for (const V3& v : lit.vertices) {
        z_min = std::min(z_min, v.z);
        z_max = std::max(z_max, v.z);
    }
    const double z_c = 0.5 * (z_min + z_max), z_half = 0.5 * (z_max - z_min);
    OrderSet set = EnumerateOrders(c);
    set.AssignNodes(tolerance, z_half);
    constexpr std::size_t kSums = OrderSet::kSums;

    // Visibility toward every bin's centre, as the facet integral takes it:
    // per bin and facet 0 (facing away), 1 (seen) or 2 (masked).
    std::vector<std::int64_t> row_of(grid.bin_count(), -1);
    for (std::size_t r = 0; r < c.bins.size(); ++r) row_of[c.bins[r]] = std::int64_t(r);
    std::vector<std::uint8_t> flags;
    VisibilityFlags(c, lit, 0, c.bins.size(), flags);
    if (progress) progress(0.4);

    // One facet's share at order o's node q (phase.h's MsOrderAccumulate),
    // given its corners' phases, times sign.
    auto accumulate = [&](const OrderSet::Order& o, std::size_t f, std::uint8_t flag, double sign,
                          const double* theta, const MsCx* phasor, MsCx* acc) {
        const MsCx j = MsCxScale(MsFacetTerm(theta[0], theta[1], theta[2], phasor[0], phasor[1],
                                             phasor[2], 1.0, 0.0, 0.0, 1.0, 1.0, 0),
                                 sign);
        const V3& m = lit.facets[f].m;
        MsOrderAccumulate(lit.tables.amplitudes[(o.l * 2 + (o.reflection ? 0 : 1)) * n_facets + f],
                          m.x, m.y, m.z, j, flag, acc);
    };
    auto node_q = [](const OrderSet::Order& o, int k) {
        return o.q_mid + o.q_half * std::cos(M_PI * (k + 0.5) / o.nodes);
    };
    auto phase = [&](const OrderSet::Order& o, double q, const V3& x) {
        return MsOrderPhase(o.gx, o.gy, q, z_c, x.x, x.y, x.z);
    };

    // Each order's sums at its nodes over the facets its reference bin (the
    // one holding its direction) sees and masks: in the OpenCL kernel, or on
    // the host's threads (the corners' phases once per node there).
    std::vector<MsCx> sums(set.nodes * kSums, MsCxMake(0.0, 0.0));
    if (kernel) {
        WaveFacets tables = lit.tables;
        tables.params.n_sub = n_sub;
        kernel->Load(tables);
        // The reference rows the orders use, packed.
        std::vector<std::int64_t> packed(c.bins.size(), -1);
        std::vector<std::uint8_t> rows;
        std::vector<MsOrderItem> items;
        items.reserve(set.nodes);
        for (const OrderSet::Order& o : set.orders) {
            const std::int64_t ref = row_of[o.ref_bin];
            if (ref < 0) continue;
            if (packed[std::size_t(ref)] < 0) {
                packed[std::size_t(ref)] = std::int64_t(rows.size() / n_facets);
                rows.insert(rows.end(), flags.begin() + ref * std::int64_t(n_facets),
                            flags.begin() + (ref + 1) * std::int64_t(n_facets));
            }
            for (int k = 0; k < o.nodes; ++k) {
                MsOrderItem item{};
                item.gx = o.gx;
                item.gy = o.gy;
                item.q = node_q(o, k);
                item.z_c = z_c;
                item.row = std::uint32_t(packed[std::size_t(ref)]);
                item.table = std::uint32_t(o.l * 2 + (o.reflection ? 0 : 1));
                items.push_back(item);
            }
        }
        std::vector<MsCx> out;
        kernel->OrderSums(items, rows, out);
        std::size_t at = 0;
        for (const OrderSet::Order& o : set.orders) {
            if (row_of[o.ref_bin] < 0) continue;
            std::copy(out.begin() + std::ptrdiff_t(at * kSums),
                      out.begin() + std::ptrdiff_t((at + std::size_t(o.nodes)) * kSums),
                      sums.begin() + std::ptrdiff_t(o.first * kSums));
            at += std::size_t(o.nodes);
            const std::uint8_t* row = flags.data() + std::size_t(row_of[o.ref_bin]) * n_facets;
            c.evaluations +=
                std::uint64_t(o.nodes) *
                std::uint64_t(n_facets - std::size_t(std::count(row, row + n_facets, 0)));
        }
    } else {
        arena.execute([&] {
            tbb::parallel_for(
                tbb::blocked_range<std::size_t>(0, set.orders.size(), 1),
                [&](const tbb::blocked_range<std::size_t>& range) {
                    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
                    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
                    CornerPhases cp(lit.vertices.size());
                    std::uint64_t count = 0;
                    for (std::size_t oi = range.begin(); oi != range.end(); ++oi) {
                        const OrderSet::Order& o = set.orders[oi];
                        const std::int64_t ref = row_of[o.ref_bin];
                        if (ref < 0) continue;
                        const std::uint8_t* row = flags.data() + std::size_t(ref) * n_facets;
                        for (int k = 0; k < o.nodes; ++k) {
                            const double q = node_q(o, k);
                            auto vertex_phase = [&](std::uint32_t v) {
                                return phase(o, q, lit.vertices[v]);
                            };
                            cp.Next();
                            MsCx* acc = sums.data() + (o.first + std::size_t(k)) * kSums;
                            for (std::size_t f = 0; f < n_facets; ++f) {
                                if (row[f] == 0) continue;
                                const auto& corner = lit.corners[f];
                                double t[3];
                                MsCx p[3];
                                for (int v = 0; v < 3; ++v) {
                                    const std::uint32_t id = corner[std::size_t(v)];
                                    cp.Ensure(id, vertex_phase);
                                    t[v] = cp.theta[id];
                                    p[v] = cp.phasor[id];
                                }
                                accumulate(o, f, row[f], 1.0, t, p, acc);
                                ++count;
                            }
                        }
                    }
                    c.evaluations += count;
                },
                tbb::simple_partitioner());
        });
    }
    if (progress) progress(0.8);

    // Every bin: the orders within the window's reach of its directions,
    // their sums corrected for the facets whose visibility toward this bin
    // differs from the reference bin's (silhouettes), interpolated at each
    // direction's q_z and summed coherently (seen, masked, and the zeroth
    // order alone: the coherent part).
    const double gx0 = 2.0 * M_PI / cell_w, gy0 = 2.0 * M_PI / cell_h;
    const double sigma = Sigma(), area = LatticeArea(), reach = c.reach;
    const std::size_t n_dirs = std::size_t(n_sub) * std::size_t(n_sub);
    arena.execute([&] {
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, c.bins.size(), 8),
            [&](const tbb::blocked_range<std::size_t>& range) {
                double lambda[OrderSet::kMaxNodes];
                struct Reaching {
                    const OrderSet::Order* order;
                    std::size_t corrections;  // offset into corr, or SIZE_MAX: none
                };
                std::vector<Reaching> reaching;
                std::vector<MsCx> corr;
                std::uint64_t count = 0;
                for (std::size_t r = range.begin(); r != range.end(); ++r) {
                    const std::size_t b = c.bins[r];
                    const BinBox box = BoxOf(grid, b);
                    const bool reflection = c.Reflection(box);
                    const bool near = c.NearSpecular(box, reflection);
                    const std::uint8_t* mine = flags.data() + r * n_facets;
                    for (std::size_t l = 0; l < n_lambda; ++l) {
                        const OrderSet::Map& map = set.maps[l * 2 + (reflection ? 0 : 1)];
                        const double c1 = c.C1(l), c2 = c.C2(l, reflection);
                        // q_t over the bin: c1·ωi,t + c2·ωo,t for ωo,t in the box.
                        const double qx0 = c1 * c.wi.x + c2 * box.x0;
                        const double qx1 = c1 * c.wi.x + c2 * (box.x0 + box.dx);
                        const double qy0 = c1 * c.wi.y + c2 * box.y0;
                        const double qy1 = c1 * c.wi.y + c2 * (box.y0 + box.dy);
                        reaching.clear();
                        corr.clear();
                        for (auto i = std::int64_t(std::ceil((std::min(qx0, qx1) - reach) / gx0));
                             i <= std::int64_t(std::floor((std::max(qx0, qx1) + reach) / gx0));
                             ++i) {
                            for (auto j =
                                     std::int64_t(std::ceil((std::min(qy0, qy1) - reach) / gy0));
                                 j <= std::int64_t(std::floor((std::max(qy0, qy1) + reach) / gy0));
                                 ++j) {
                                const std::int32_t index = map.At(i, j);
                                if (index < 0) continue;
                                const OrderSet::Order& o = set.orders[std::size_t(index)];
                                const std::int64_t ref = row_of[o.ref_bin];
                                Reaching item{&o, SIZE_MAX};
                                if (ref >= 0 && std::size_t(ref) != r) {
                                    const std::uint8_t* theirs =
                                        flags.data() + std::size_t(ref) * n_facets;
                                    std::size_t offset = SIZE_MAX;
                                    for (std::size_t f = 0; f < n_facets; ++f) {
                                        // Eight flags at a time where they agree.
                                        if ((f & 7) == 0 && f + 8 <= n_facets) {
                                            std::uint64_t x, y;
                                            std::memcpy(&x, mine + f, 8);
                                            std::memcpy(&y, theirs + f, 8);
                                            if (x == y) {
                                                f += 7;
                                                continue;
                                            }
                                        }
                                        if (mine[f] == theirs[f]) continue;
                                        if (offset == SIZE_MAX) {
                                            offset = corr.size();
                                            corr.resize(offset + std::size_t(o.nodes) * kSums);
                                        }
                                        for (int k = 0; k < o.nodes; ++k) {
                                            const double q = node_q(o, k);
                                            double t[3];
                                            MsCx p[3];
                                            for (int v = 0; v < 3; ++v) {
                                                t[v] = phase(
                                                    o, q,
                                                    lit.vertices[lit.corners[f][std::size_t(v)]]);
                                                p[v] = MsCxPolar(t[v]);
                                            }
                                            MsCx* acc =
                                                corr.data() + offset + std::size_t(k) * kSums;
                                            if (theirs[f] != 0)
                                                accumulate(o, f, theirs[f], -1.0, t, p, acc);
                                            if (mine[f] != 0)
                                                accumulate(o, f, mine[f], 1.0, t, p, acc);
                                            ++count;
                                        }
                                    }
                                    item.corrections = offset;
                                }
                                reaching.push_back(item);
                            }
                        }
                        double acc[3] = {0.0, 0.0, 0.0};
                        for (int sy = 0; sy < n_sub; ++sy) {
                            for (int sx = 0; sx < n_sub; ++sx) {
                                V3 wo;
                                if (!SliceContext::SubDirection(box, n_sub, sx, sy, wo)) continue;
                                const V3 q = c.wi * c1 + wo * c2;
                                cd field[3][2] = {};  // seen, masked, coherent × s, p
                                for (const Reaching& item : reaching) {
                                    const OrderSet::Order& o = *item.order;
                                    const double kx = q.x - o.gx, ky = q.y - o.gy;
                                    if (kx * kx + ky * ky > reach * reach) continue;
                                    const cd weight = FromMs(
                                        MsPoissonWeight(kx, ky, sigma, area, center_x, center_y));
                                    const double x =
                                        o.q_half > 0.0
                                            ? std::clamp((q.z - o.q_mid) / o.q_half, -1.0, 1.0)
                                            : 0.0;
                                    ChebyshevWeights(o.nodes, x, lambda);
                                    cd t[4] = {};  // seen s, p; masked s, p
                                    for (int k = 0; k < o.nodes; ++k) {
                                        const MsCx* s =
                                            sums.data() + (o.first + std::size_t(k)) * kSums;
                                        const MsCx* d = item.corrections == SIZE_MAX
                                                            ? nullptr
                                                            : corr.data() + item.corrections +
                                                                  std::size_t(k) * kSums;
                                        for (int part = 0; part < 4; ++part) {
                                            cd v = TowardDirection(s + 4 * part, wo);
                                            if (d) v += TowardDirection(d + 4 * part, wo);
                                            t[part] += lambda[k] * v;
                                        }
                                    }
                                    field[0][0] += weight * t[0];
                                    field[0][1] += weight * t[1];
                                    field[1][0] += weight * t[2];
                                    field[1][1] += weight * t[3];
                                    if (o.i == 0 && o.j == 0) {
                                        field[2][0] = weight * t[0];
                                        field[2][1] = weight * t[1];
                                    }
                                }
                                const double scale = c.Scale(l, reflection, wo.z);
                                for (int part = 0; part < 3; ++part) {
                                    acc[part] +=
                                        0.5 *
                                        (std::norm(field[part][0]) + std::norm(field[part][1])) *
                                        scale;
                                }
                            }
                        }
                        c.out.f[l][b] = acc[0] / double(n_dirs);
                        c.masked_bins[l][b] = acc[1] / double(n_dirs);
                        if (near) c.out.coherent[l][b] = acc[2] / double(n_dirs);
                    }
                }
                c.evaluations += count;
            },
            tbb::simple_partitioner());
    });
    if (progress) progress(1.0);
}

void WaveSolver::Impl::IntegrateMonteCarlo(SliceContext& c, int n_sub, std::uint64_t updates,
                                           std::uint64_t key) const {
    c.noise_bins.assign(c.n_lambda, std::vector<double>(c.grid->bin_count(), 0.0));
    // C5 App. A: per update and bin one point on A' distributed as the
    // window, summed into the bin's phasor (Eq 17/18 by Monte Carlo over
    // A', Eq 21's change of variables: dA = dA'·cosθi/(m·ωi)). Two
    // departures from the thesis, both to remove a bias: the updates
    // cycle through the facet integral's fixed directions in the bin
    // (the thesis draws ωo anew each time, which averages phasors across
    // the bin and loses the energy of peaks narrower than a bin), and
    // |I|² is estimated without its noise floor, |mean|² − var(mean).
    // The same samples give the masked field (C5 Eq 20) and the mean
    // field χ of the coherent part (wave_internal.h).
    const double mass = WindowMass();
    const double sigma = Sigma();
    const double power = WindowPower();
    const std::size_t n_dirs = std::size_t(n_sub * n_sub);
    const V3 down = c.wi * -1.0;
    // A point of A' distributed as the window (uniform without one).
    auto sample_point = [&](ms_u64 k, double& x, double& y) {
        if (sigma > 0.0) {
            // Box–Muller: the window's Gaussian.
            const double u1 = 1.0 - double(MsUniform(k, 0));
            const double u2 = double(MsUniform(k, 1));
            const double radius = sigma * std::sqrt(-2.0 * std::log(u1));
            x = center_x + radius * std::cos(2.0 * M_PI * u2);
            y = center_y + radius * std::sin(2.0 * M_PI * u2);
        } else {
            x = scene.footprint[0] + double(MsUniform(k, 0)) * tile_w;
            y = scene.footprint[1] + double(MsUniform(k, 1)) * tile_h;
        }
    };
    // Accumulators per direction, wavelength and polarisation: the seen
    // field (0), the masked field (1) and the mean field χ (2).
    constexpr std::size_t kFields = 3;
    arena.execute([&] {
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, c.bins.size(), 4),
            [&](const tbb::blocked_range<std::size_t>& range) {
                _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
                _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
                std::uint64_t my_rays = 0;
                const std::size_t slots = kFields * 2 * c.n_lambda * n_dirs;
                std::vector<cd> sum(slots);
                std::vector<double> sum2(slots);
                std::vector<std::uint64_t> count(n_dirs);
                std::vector<V3> dirs(n_dirs);
                std::vector<char> inside(n_dirs);
                auto slot = [&](std::size_t field, std::size_t d, std::size_t l, int pol) {
                    return ((field * n_dirs + d) * c.n_lambda + l) * 2 + std::size_t(pol);
                };
                for (std::size_t r = range.begin(); r != range.end(); ++r) {
                    const std::size_t b = c.bins[r];
                    const BinBox box = BoxOf(*c.grid, b);
                    const bool reflection = (box.zsign > 0.0) == c.upper_refl;
                    const bool near = c.NearSpecular(box, reflection);
                    for (int sy = 0; sy < n_sub; ++sy) {
                        for (int sx = 0; sx < n_sub; ++sx) {
                            const std::size_t d = std::size_t(sy * n_sub + sx);
                            inside[d] = SliceContext::SubDirection(box, n_sub, sx, sy, dirs[d]);
                        }
                    }
                    std::fill(sum.begin(), sum.end(), cd(0.0, 0.0));
                    std::fill(sum2.begin(), sum2.end(), 0.0);
                    std::fill(count.begin(), count.end(), 0);
                    for (std::uint64_t u = 0; u < updates; ++u) {
                        const std::size_t d = std::size_t(u % n_dirs);
                        ++count[d];
                        if (!inside[d]) continue;
                        const V3& wo = dirs[d];
                        double x, y;
                        sample_point(MsSampleKey(key, ms_u32(u), ms_u32(b)), x, y);
                        const Impl::Hit hit = FirstHit(x, y, down, my_rays);
                        if (!hit.hit) continue;
                        V3 n = FaceNormal(hit.prim);
                        const V3 m = c.from_below ? n * -1.0 : n;
                        const double cos_i = Dot(m, c.wi);
                        const double mo = Dot(m, wo);
                        if (cos_i <= kGrazing || (reflection ? mo <= 0.0 : mo >= 0.0)) continue;
                        const V3 local = InTile(hit.position);
                        const bool seen =
                            Unoccluded(local + m * (reflection ? c.eps : -c.eps), wo, my_rays);
                        const double jacobian = mass * c.cos_theta_i / cos_i;
                        // The mean field only where the coherent part reaches.
                        const bool mean_field = seen && near;
                        const double w = mean_field ? Window(x, y) : 0.0;
                        for (std::size_t l = 0; l < c.n_lambda; ++l) {
                            const Band& bd = c.bands[l];
                            const double n_o = reflection ? bd.n1 : bd.n2;
                            const V3 q = (c.wi * (-bd.k0 * bd.n1)) + (wo * (-bd.k0 * n_o));
                            const Amplitudes amp =
                                Amplitude(AmplitudeCoefficients(reflection, LookUp(bd.table, cos_i),
                                                                cos_i, 1.0),
                                          mo);
                            const cd phasor = jacobian * std::polar(1.0, Dot(q, hit.position));
                            const cd mean_phasor =
                                mean_field
                                    ? w * jacobian / power * std::polar(1.0, q.z * hit.position.z)
                                    : cd(0.0, 0.0);
                            const cd amps[2] = {amp.s, amp.p};
                            for (int pol = 0; pol < 2; ++pol) {
                                const cd v = amps[pol] * phasor;
                                const std::size_t at = slot(seen ? 0 : 1, d, l, pol);
                                sum[at] += v;
                                sum2[at] += std::norm(v);
                                if (mean_field) {
                                    const cd term = amps[pol] * mean_phasor;
                                    const std::size_t ac = slot(2, d, l, pol);
                                    sum[ac] += term;
                                    sum2[ac] += std::norm(term);
                                }
                            }
                        }
                    }
                    for (std::size_t l = 0; l < c.n_lambda; ++l) {
                        double value[kFields] = {0.0, 0.0, 0.0};
                        double variance = 0.0, floor = 0.0;
                        for (std::size_t d = 0; d < n_dirs; ++d) {
                            if (!inside[d] || count[d] < 2) continue;
                            const double cs = c.Scale(l, reflection, dirs[d].z);
                            const double n = double(count[d]);
                            const Band& bd = c.bands[l];
                            const double n_o = reflection ? bd.n1 : bd.n2;
                            const V3 q = (c.wi * (-bd.k0 * bd.n1)) + (dirs[d] * (-bd.k0 * n_o));
                            const double transform = std::norm(WindowTransform(q.x, q.y));
                            for (std::size_t field = 0; field < kFields; ++field) {
                                const double weight = field == 2 ? transform : 1.0;
                                for (int pol = 0; pol < 2; ++pol) {
                                    const std::size_t at = slot(field, d, l, pol);
                                    const cd mean = sum[at] / n;
                                    const double var_mean =
                                        std::max(0.0, sum2[at] / n - std::norm(mean)) / (n - 1.0);
                                    value[field] +=
                                        0.5 * cs * weight * (std::norm(mean) - var_mean);
                                    if (field != 0) continue;
                                    floor += 0.5 * cs * var_mean;
                                    // Var(|mean|²) ≈ 2|I|²·var + var² for a complex mean.
                                    const double se2 =
                                        2.0 * std::norm(mean) * var_mean + var_mean * var_mean;
                                    variance += 0.25 * cs * cs * se2;
                                }
                            }
                        }
                        // Unbiased but noisy: clamped so the BSDF stays >= 0.
                        c.out.f[l][b] = std::max(0.0, value[0] / double(n_dirs));
                        c.masked_bins[l][b] = std::max(0.0, value[1] / double(n_dirs));
                        c.out.coherent[l][b] = std::max(0.0, value[2] / double(n_dirs));
                        c.noise_bins[l][b] = floor / double(n_dirs);
                        c.out.standard_error[l][b] = std::sqrt(variance) / double(n_dirs);
                    }
                }
                c.rays += my_rays;
            },
            tbb::simple_partitioner());
    });
    c.evaluations = updates * c.bins.size();
    // Φ1_msk of C5 Eq 20 by its own samples of A': the first hit's mirror
    // (and refracted) ray meets the surface again. Each sample carries
    // w·mass/∫w², the incident flux's density over the window's.
    constexpr std::uint64_t kGeometricSamples = 16384;
    const ms_u32 stream = 0xFFFFFFFFu;  // no bin has this index
    std::uint64_t geo_rays = 0;
    std::vector<FacetFresnel> fresnel(c.n_lambda);
    for (std::uint64_t u = 0; u < kGeometricSamples; ++u) {
        double x, y;
        sample_point(MsSampleKey(key, ms_u32(u), stream), x, y);
        const Impl::Hit hit = FirstHit(x, y, down, geo_rays);
        if (!hit.hit) continue;
        const V3 n = FaceNormal(hit.prim);
        const V3 m = c.from_below ? n * -1.0 : n;
        const double cos_i = Dot(m, c.wi);
        if (cos_i <= kGrazing) continue;
        for (std::size_t l = 0; l < c.n_lambda; ++l) fresnel[l] = LookUp(c.bands[l].table, cos_i);
        AddGeometricMasked(c, InTile(hit.position), m, cos_i,
                           Window(x, y) * mass / power / double(kGeometricSamples), fresnel.data(),
                           1, geo_rays);
    }
    c.rays += geo_rays;
}

void WaveSolver::Impl::Finish(SliceContext& c) const {
    embree.Check("tracing visibility rays");
    const OutgoingGrid& grid = *c.grid;
    WaveSlice& out = c.out;
    const double omega = grid.projected_solid_angle();
    const std::size_t per = grid.bins_per_hemisphere(), n_lambda = c.n_lambda;
    out.coherent_reflected.assign(n_lambda, 0.0);
    out.coherent_transmitted.assign(n_lambda, 0.0);
    out.masked_wave.assign(n_lambda, 0.0);
    out.masked_geometric = c.masked_geometric;
    for (std::size_t l = 0; l < n_lambda; ++l) {
        for (std::size_t b = 0; b < grid.bin_count(); ++b) {
            const bool upper = b < per;
            (upper == c.upper_refl ? out.reflected[l] : out.transmitted[l]) += out.f[l][b] * omega;
            (upper == c.upper_refl ? out.coherent_reflected[l] : out.coherent_transmitted[l]) +=
                out.coherent[l][b] * omega;
            out.masked_wave[l] += c.masked_bins[l][b] * omega;
            if (!c.noise_bins.empty()) out.noise[l] += c.noise_bins[l][b] * omega;
        }
    }
    out.rays = c.rays.load();
    out.evaluations = c.evaluations.load();
}

namespace {

// Throughput per thread on this project's machines (docs/benchmarks.md, the
// wave-optics section: 2-core AMD EPYC), which turns a plan's counts into
// its predicted seconds: phase evaluations of the facet integral, facet-node
// sums of the per-order evaluator, visibility rays, Monte Carlo samples
// (with their rays).
constexpr double kFacetRate = 2.6e7;
constexpr double kOrderRate = 2.6e7;
constexpr double kRayRate = 2.0e6;
constexpr double kSampleRate = 0.6e6;

std::string Seconds(double s) {
    if (!std::isfinite(s)) return "never";
    if (s < 120.0) return fmt::format("{:.3g} s", s);
    if (s < 7200.0) return fmt::format("{:.3g} min", s / 60.0);
    return fmt::format("{:.3g} h", s / 3600.0);
}

}  // namespace

WavePlan WaveSolver::Plan(const std::vector<double>& wavelengths_nm, const OutgoingGrid& grid,
                          std::uint64_t samples,
                          const std::vector<IncidentDirection>& incident) const {
    const Impl& s = *impl_;
    WavePlan plan;
    plan.cells_x = s.cells.nx;
    plan.cells_y = s.cells.ny;
    const WaveOptions& o = s.options;
    const double threads = double(s.threads);
    const bool transmits = s.material.kind() == MaterialKind::kDielectric;
    const double bins = double(ActiveBins(grid, true, false).bins.size());  // per hemisphere
    const double active = std::max(1.0, bins * (transmits ? 2.0 : 1.0));
    const double facets = double(s.FacetCount());
    int needed = 1;
    const int automatic = s.AutoSubsamples(wavelengths_nm, grid, &needed);
    const int facet_sub = o.direction_subsamples > 0 ? o.direction_subsamples : automatic;
    // The per-order evaluator's directions are cheap: up to 32 a bin axis.
    const int orders_sub =
        o.direction_subsamples > 0 ? o.direction_subsamples : std::clamp(needed, 1, 32);
    const double lambdas = double(wavelengths_nm.size());

    // The facet integral: every bin's directions against every facet (and,
    // on a periodic tile, the ~9 lattice orders within the window's reach).
    double orders_in_reach = 1.0;
    if (s.Lattice()) {
        const double reach = 4.3 / s.Sigma();
        orders_in_reach =
            std::max(1.0, M_PI * reach * reach * s.LatticeArea() / (4.0 * M_PI * M_PI));
    }
    plan.facet.available = true;
    plan.facet.evaluations = facets * orders_in_reach * active * facet_sub * facet_sub * lambdas;
    plan.facet.rays = facets * active;
    plan.facet.seconds =
        (plan.facet.evaluations / kFacetRate + plan.facet.rays / kRayRate) / threads;
    // Under-resolved peaks: the error is not bounded.
    plan.facet.error = needed > facet_sub ? INFINITY : 0.0;
    if (needed > facet_sub) {
        plan.warning = fmt::format(
            "wave optics: the diffraction peaks are about {}x narrower than a bin, sampled at "
            "{}x{} directions per bin: their energy per bin is mis-estimated (a peak between the "
            "directions is missed). Use a coherence window (--coherence; without one the whole "
            "{:.3g} um patch is coherent), a finer --resolution, or --subsamples {}",
            needed, facet_sub, facet_sub, std::max(s.tile_w, s.tile_h), std::min(needed, 64));
    }

    // The per-order evaluator (periodic tiles under a window): enumerate the
    // orders of each incident direction, with the mesh's height range for
    // the nodes (the lit facets' is within it).
    // Its visibility flags (a byte per bin and facet) must fit in memory.
    const double flag_bytes = active * facets;
    if (!s.Lattice()) {
        plan.orders.unavailable =
            "needs a periodic tile under a coherence window (--boundary periodic, --coherence)";
    } else if (flag_bytes > kMaxFlagBytes) {
        plan.orders.unavailable = fmt::format(
            "its visibility flags (a byte per bin and facet) would take {:.3g} GB, above {:.3g} "
            "GB: fewer bins (--res) or a coarser mesh",
            flag_bytes * 1e-9, kMaxFlagBytes * 1e-9);
    } else {
        double z_min = 1e300, z_max = -1e300;
        for (std::size_t t : s.cell_triangles) {
            for (auto v : s.scene.mesh->triangles[t]) {
                z_min = std::min(z_min, double(s.scene.mesh->positions[v].z));
                z_max = std::max(z_max, double(s.scene.mesh->positions[v].z));
            }
        }
        plan.orders.available = true;
        for (const IncidentDirection& dir : incident) {
            Impl::SliceContext c;
            s.Prepare(c, dir, wavelengths_nm, grid);
            // The tolerance per order: N orders of a band with errors ε·Σ|c|
            // each (Σ_G |T_G|² ~ (Σ|c|)² by Parseval) leave a relative L2
            // error of about ε·√N; a quarter of the target.
            Impl::OrderSet set = s.EnumerateOrders(c);
            const double per_band = double(std::max<std::size_t>(1, set.MostPerBand()));
            const double tolerance = 0.25 * o.target_error / std::sqrt(per_band);
            set.AssignNodes(tolerance, 0.5 * (z_max - z_min));
            const double evaluations = double(set.nodes) * facets;
            const double rays = double(c.bins.size()) * facets;
            const double seconds = (evaluations / kOrderRate + rays / kRayRate) / threads;
            if (seconds >= plan.orders.seconds) {
                plan.orders.evaluations = evaluations;
                plan.orders.rays = rays;
                plan.orders.seconds = seconds;
            }
            plan.node_tolerance = std::min(plan.node_tolerance, tolerance);
            plan.orders.error = std::max(plan.orders.error, set.worst_bound * std::sqrt(per_band));
        }
        if (needed > orders_sub) plan.orders.error = INFINITY;
    }

    // Monte Carlo: samples per bin from the slice's budget; its error by a
    // pilot (below) when it could be the cheapest.
    plan.updates = std::max<std::uint64_t>(1, std::uint64_t(double(samples) / active));
    plan.mc.available = true;
    plan.mc.evaluations = double(samples);
    plan.mc.seconds = double(samples) / kSampleRate / threads;
    plan.mc.error = INFINITY;
    double mc_factor = INFINITY;  // the samples Monte Carlo needs for the target, over the run's
    bool piloted = false;
    auto pilot = [&] {
        piloted = true;
        // Every k-th active bin (at most 512), 64 updates per direction: the
        // per-bin noise floor φ (variance of the phasor means) falls as
        // 1/updates, and |I|²'s standard error is about √(2fφ + φ²).
        Impl::SliceContext c;
        s.Prepare(c, incident.front(), wavelengths_nm, grid);
        c.AllocateResult();
        const std::size_t stride = std::max<std::size_t>(1, c.bins.size() / 512);
        std::vector<std::size_t> subset;
        for (std::size_t k = 0; k < c.bins.size(); k += stride) subset.push_back(c.bins[k]);
        c.bins = subset;
        const std::uint64_t pilot_updates = std::uint64_t(64 * facet_sub * facet_sub);
        s.IntegrateMonteCarlo(c, facet_sub, pilot_updates, 0x5EEDull);
        const double ratio = double(pilot_updates) / double(plan.updates);
        double f2 = 0.0, fphi = 0.0, phi2 = 0.0;
        for (std::size_t l = 0; l < c.n_lambda; ++l) {
            for (std::size_t b : c.bins) {
                const double f = c.out.f[l][b], phi = c.noise_bins[l][b] * ratio;
                f2 += f * f;
                fphi += f * phi;
                phi2 += phi * phi;
            }
        }
        plan.mc.error = f2 > 0.0 ? std::sqrt((2.0 * fphi + phi2) / f2) : INFINITY;
        // The sample factor m that meets the target: e²·Σf² = 2Σfφ/m + Σφ²/m².
        const double a = o.target_error * o.target_error * f2, b = 2.0 * fphi;
        mc_factor = a > 0.0 ? (b + std::sqrt(b * b + 4.0 * a * phi2)) / (2.0 * a) : INFINITY;
    };

    auto eligible = [&](const WaveEstimate& e) { return e.available && e.error <= o.target_error; };
    switch (o.integrator) {
        case WaveIntegrator::kFacet:
            plan.integrator = WaveIntegrator::kFacet;
            plan.reason = "facet (asked for)";
            break;
        case WaveIntegrator::kOrders:
            if (!plan.orders.available) {
                throw InvalidArgument(fmt::format("--integrator orders {}; use facet, mc or auto",
                                                  plan.orders.unavailable));
            }
            plan.integrator = WaveIntegrator::kOrders;
            plan.reason = "orders (asked for)";
            break;
        case WaveIntegrator::kMonteCarlo:
            pilot();
            plan.integrator = WaveIntegrator::kMonteCarlo;
            plan.reason = "mc (asked for)";
            break;
        case WaveIntegrator::kAuto: {
            const WaveEstimate* best = nullptr;
            for (const WaveEstimate* e : {&plan.facet, &plan.orders}) {
                if (eligible(*e) && (!best || e->seconds < best->seconds)) best = e;
            }
            if (!best || plan.mc.seconds < best->seconds) {
                pilot();
                if (eligible(plan.mc) && (!best || plan.mc.seconds < best->seconds)) {
                    best = &plan.mc;
                }
            }
            auto describe = [&](std::string_view name, const WaveEstimate& e) {
                if (!e.available) return fmt::format("{}: {}", name, e.unavailable);
                if (&e == &plan.mc && !piloted) {
                    return fmt::format("{}: {} a slice (not piloted: no faster than the others)",
                                       name, Seconds(e.seconds));
                }
                return fmt::format("{}: {} a slice, error {}", name, Seconds(e.seconds),
                                   std::isfinite(e.error) ? fmt::format("{:.2g}", e.error)
                                                          : std::string("unbounded"));
            };
            const std::string all = fmt::format(
                "{}; {}; {}", describe("facet", plan.facet), describe("orders", plan.orders),
                describe(fmt::format("mc at {} samples", samples), plan.mc));
            if (!best || best->seconds > o.time_budget_s) {
                const std::string mc_needs =
                    !piloted ? std::string("Monte Carlo is slower still at these samples")
                    : std::isfinite(mc_factor)
                        ? fmt::format("Monte Carlo would need about {:.3g} samples a slice ({})",
                                      mc_factor * double(samples),
                                      Seconds(plan.mc.seconds * mc_factor))
                        : std::string("Monte Carlo's pilot found no signal above its noise");
                throw InvalidArgument(fmt::format(
                    "wave optics: no integrator is predicted to reach the target error {:.3g} "
                    "(relative L2 of the first bounce) within {} a slice ({}); {}. To make it "
                    "affordable: fewer bins (--res), fewer wavelengths, a smaller coherence "
                    "window (--coherence), a smaller patch, a GPU (--backend opencl); or raise "
                    "--target-error or --time-budget",
                    o.target_error, Seconds(o.time_budget_s), all, mc_needs));
            }
            plan.integrator = best == &plan.facet    ? WaveIntegrator::kFacet
                              : best == &plan.orders ? WaveIntegrator::kOrders
                                                     : WaveIntegrator::kMonteCarlo;
            plan.reason = fmt::format(
                "{}: the cheapest predicted to reach the target error {:.3g} within {} ({})",
                WaveIntegratorName(plan.integrator), o.target_error, Seconds(o.time_budget_s), all);
            break;
        }
    }
    plan.subsamples = plan.integrator == WaveIntegrator::kOrders ? orders_sub : facet_sub;
    if (plan.integrator != WaveIntegrator::kFacet) plan.warning.clear();
    return plan;
}

WaveSlice WaveSolver::Compute(const WavePlan& plan, const IncidentDirection& incident,
                              const std::vector<double>& wavelengths_nm, const OutgoingGrid& grid,
                              std::uint64_t key,
                              const std::function<void(double)>& progress) const {
    const Impl& s = *impl_;
    const auto start = Clock::now();
    Impl::SliceContext c;
    s.Prepare(c, incident, wavelengths_nm, grid);
    c.AllocateResult();
    switch (plan.integrator) {
        case WaveIntegrator::kFacet:
            s.IntegrateFacets(c, plan.subsamples, progress);
            break;
        case WaveIntegrator::kOrders:
            s.IntegrateOrders(c, plan.subsamples, plan.node_tolerance, progress);
            break;
        case WaveIntegrator::kMonteCarlo:
        case WaveIntegrator::kAuto:
            s.IntegrateMonteCarlo(c, plan.subsamples, plan.updates, key);
            break;
    }
    s.Finish(c);
    c.out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return std::move(c.out);
}

}  // namespace detail
}  // namespace microscatter::bsdf
