#include "microscatter/microgeom/procedural.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

#include "microscatter/core/error.h"

namespace microscatter::microgeom {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSqrt2 = 1.41421356237309504880;

// A generator refuses to start on more vertices than this (268 M vertices,
// ~3 GB of positions and indices): a resolution far too fine for the patch is
// a mistake to report, not a reason to exhaust memory.
constexpr double kMaxVertices = 268435456.0;

double DegToRad(double deg) { return deg * kPi / 180.0; }

std::string Num(double v) { return fmt::format("{:g}", v); }

void CheckFinite(std::string_view kind, std::string_view name, double value) {
    if (!std::isfinite(value)) {
        throw InvalidArgument(fmt::format("{}: {} = {} is not a finite number", kind, name, value));
    }
}

void CheckPositive(std::string_view kind, std::string_view name, double value) {
    CheckFinite(kind, name, value);
    if (!(value > 0.0)) {
        throw InvalidArgument(
            fmt::format("{}: {} = {} is out of range: allowed > 0", kind, name, Num(value)));
    }
}

void CheckSize(std::string_view kind, const PatchSize& size) {
    CheckPositive(kind, "size width_um", size.width_um);
    CheckPositive(kind, "size height_um", size.height_um);
}

void CheckResolution(std::string_view kind, double resolution_um) {
    CheckFinite(kind, "resolution_um", resolution_um);
    if (resolution_um < 0.0) {
        throw InvalidArgument(
            fmt::format("{}: resolution_um = {} is out of range: allowed >= 0 (0: automatic)", kind,
                        Num(resolution_um)));
    }
}

void CheckVertexBudget(std::string_view kind, double estimated_vertices, double resolution_um) {
    if (!(estimated_vertices <= kMaxVertices)) {
        throw InvalidArgument(fmt::format(
            "{}: resolution_um = {} would need about {:.3g} vertices; at most {:.3g} are allowed "
            "(use a coarser resolution or a smaller size)",
            kind, Num(resolution_um), estimated_vertices, kMaxVertices));
    }
}

// Number of cells of length <= max_length that cover `length` (at least 1).
int CellCount(double length, double max_length) {
    return std::max(1, static_cast<int>(std::ceil(length / max_length * (1.0 - 1e-12))));
}

struct Periods {
    int count = 1;
    double length_um = 0.0;
};

// Whole periods along one axis: a period larger than the patch is an error;
// otherwise the size is rounded to the nearest whole number of periods.
Periods WholePeriods(std::string_view kind, std::string_view period_name, double period_um,
                     std::string_view axis_name, double size_um) {
    if (period_um > size_um * (1.0 + 1e-12)) {
        throw InvalidArgument(fmt::format(
            "{}: {} = {} um is a period larger than the patch ({} = {} um); allowed: "
            "0 < {} <= {}",
            kind, period_name, Num(period_um), axis_name, Num(size_um), period_name, Num(size_um)));
    }
    Periods p;
    p.count = std::max(1, static_cast<int>(std::llround(size_um / period_um)));
    p.length_um = p.count * period_um;
    return p;
}

std::string SizeText(double w, double h) { return fmt::format("{}x{}um", Num(w), Num(h)); }

std::string RoundingNote(const PatchSize& requested, double w, double h) {
    const auto differs = [](double a, double b) {
        return std::abs(a - b) > 1e-9 * std::max(std::abs(a), std::abs(b));
    };
    if (!differs(requested.width_um, w) && !differs(requested.height_um, h)) return {};
    return fmt::format("; size rounded from {} to whole periods",
                       SizeText(requested.width_um, requested.height_um));
}

Vec3f ToVec3f(double x, double y, double z) {
    return {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)};
}

Mesh MakeMesh(double width_um, double height_um, std::string source) {
    Mesh mesh;
    mesh.tiling.tile = Box2{0.0, 0.0, width_um, height_um};
    mesh.tiling.periodic = true;
    mesh.source = std::move(source);
    return mesh;
}

// A regular (n0+1) × (n1+1) vertex grid, vertex (i, j) at pos(i, j), two
// triangles per cell, oriented so that the normal is along ∂/∂i × ∂/∂j.
template <class Pos>
void AppendGrid(Mesh& mesh, int n0, int n1, Pos pos) {
    const auto base = static_cast<std::uint32_t>(mesh.positions.size());
    const auto row = static_cast<std::uint32_t>(n0 + 1);
    mesh.positions.reserve(mesh.positions.size() + static_cast<std::size_t>(n0 + 1) * (n1 + 1));
    mesh.triangles.reserve(mesh.triangles.size() + 2 * static_cast<std::size_t>(n0) * n1);
    for (int j = 0; j <= n1; ++j) {
        for (int i = 0; i <= n0; ++i) mesh.positions.push_back(pos(i, j));
    }
    for (int j = 0; j < n1; ++j) {
        for (int i = 0; i < n0; ++i) {
            const std::uint32_t v00 =
                base + static_cast<std::uint32_t>(j) * row + static_cast<std::uint32_t>(i);
            const std::uint32_t v10 = v00 + 1;
            const std::uint32_t v01 = v00 + row;
            const std::uint32_t v11 = v01 + 1;
            mesh.triangles.push_back({v00, v10, v11});
            mesh.triangles.push_back({v00, v11, v01});
        }
    }
}

// ---------------------------------------------------------------------------
// Arrays of ellipsoidal caps on a plane (hemispheres, overhang, axicon).
//
// One cell of the lattice is meshed once (a template) and copied. The cell
// [−hx, hx] × [−hy, hy] is covered by rays from its centre: on each ray, the
// plane part runs from the cap's base ellipse (t = 0) to the cell border
// (t = 1), so plane rings of constant t never cross. Rays are symmetric
// under x → −x and y → −y and include the axes and the cell corners, so the
// vertices on opposite cell borders coincide after a shift by one spacing
// (neighbouring cells share them, and the tile is periodic). Outwards, a ring
// may double its rays (bisection of the angles) to keep its edges short; up
// the cap, a ring may halve them, so that triangles near the apex are not
// needlessly thin. The cap's base ring is the plane's innermost ring (the same
// vertices), so the mesh is watertight.

struct Ray {
    double phi = 0.0;  // polar angle in [0, π/2]
    double c = 1.0;    // cos φ (exact on the axes)
    double s = 0.0;    // sin φ
    bool corner = false;
};

struct CapSpec {
    std::string_view kind;
    double a = 0.0, b = 0.0, c = 0.0;  // semi-axes along x, y, z
    double center_z = 0.0;             // height of the ellipsoid centre above the plane, [0, c)
    double sx = 0.0, sy = 0.0;         // lattice spacing
    int nx = 1, ny = 1;                // cells in the tile
    double resolution_um = 0.0;        // > 0
};

struct TemplateVertex {
    double dx = 0.0, dy = 0.0, z = 0.0;  // offset from the cell centre
    int bx = 0, by = 0;                  // ±1: on the cell border x = ±hx (y = ±hy) exactly
};

struct CellTemplate {
    std::vector<TemplateVertex> vertices;
    std::vector<Triangle> triangles;
};

// A ring element: a quadrant-1 ray index and the signs that mirror it.
struct RingSlot {
    int j = 0;
    int sgx = 1, sgy = 1;
};

// The full ring (counter-clockwise from +x) of a quadrant-1 ray list with M
// intervals: 4M slots. Quadrants 2 and 4 traverse the list backwards, mirrored.
std::vector<RingSlot> Unfold(int m) {
    std::vector<RingSlot> ring;
    ring.reserve(4 * static_cast<std::size_t>(m));
    for (int j = 0; j < m; ++j) ring.push_back({j, 1, 1});
    for (int j = m; j > 0; --j) ring.push_back({j, -1, 1});
    for (int j = 0; j < m; ++j) ring.push_back({j, -1, -1});
    for (int j = m; j > 0; --j) ring.push_back({j, 1, -1});
    return ring;
}

class CellBuilder {
  public:
    CellBuilder(const CapSpec& spec, double target)
        : spec_(spec), hx_(0.5 * spec.sx), hy_(0.5 * spec.sy), target_(target) {
        const double q = spec.center_z / spec.c;
        beta0_ = -std::asin(q);
        const double cos_beta0 = std::sqrt(std::max(0.0, 1.0 - q * q));
        a0_ = spec.a * cos_beta0;
        b0_ = spec.b * cos_beta0;
        phi_c_ = std::atan2(hy_, hx_);
    }

    CellTemplate Build() {
        ChooseBaseRays();
        ChoosePlaneLevels();
        CellTemplate cell;
        BuildPlane(cell);
        BuildCap(cell);
        return cell;
    }

  private:
    using P2 = std::array<double, 2>;

    static double Dist(const P2& p, const P2& q) { return std::hypot(p[0] - q[0], p[1] - q[1]); }

    P2 Ellipse(const Ray& r) const {
        const double rho = a0_ * b0_ / std::hypot(b0_ * r.c, a0_ * r.s);
        return {rho * r.c, rho * r.s};
    }

    // The cell border along ray r; which edge it lies on goes to bx, by.
    P2 Border(const Ray& r, int* bx, int* by) const {
        if (r.corner) {
            *bx = 1;
            *by = 1;
            return {hx_, hy_};
        }
        if (r.s * hx_ < r.c * hy_) {
            *bx = 1;
            *by = 0;
            return {hx_, hx_ * r.s / r.c};
        }
        *bx = 0;
        *by = 1;
        return {hy_ * r.c / r.s, hy_};
    }

    P2 PlanePoint(const Ray& r, double t) const {
        int bx = 0, by = 0;
        const P2 e = Ellipse(r);
        const P2 o = Border(r, &bx, &by);
        if (t >= 1.0) return o;
        return {(1.0 - t) * e[0] + t * o[0], (1.0 - t) * e[1] + t * o[1]};
    }

    static Ray MakeRay(double phi) {
        Ray r;
        r.phi = phi;
        r.c = std::cos(phi);
        r.s = std::sin(phi);
        return r;
    }

    // Quadrant-1 rays: m_r uniform intervals on [0, φc], m_t on [φc, π/2].
    std::vector<Ray> BaseRays(int m_r, int m_t) const {
        std::vector<Ray> rays;
        for (int k = 0; k < m_r; ++k) rays.push_back(MakeRay(phi_c_ * k / m_r));
        rays.front().c = 1.0;
        rays.front().s = 0.0;
        Ray corner;
        corner.phi = phi_c_;
        corner.c = hx_ / std::hypot(hx_, hy_);
        corner.s = hy_ / std::hypot(hx_, hy_);
        corner.corner = true;
        rays.push_back(corner);
        for (int k = 1; k < m_t; ++k) {
            rays.push_back(MakeRay(phi_c_ + (0.5 * kPi - phi_c_) * k / m_t));
        }
        Ray top;
        top.phi = 0.5 * kPi;
        top.c = 0.0;
        top.s = 1.0;
        rays.push_back(top);
        return rays;
    }

    // Rays of refinement level d (each interval of level d−1 bisected).
    const std::vector<Ray>& Rays(int d) {
        while (static_cast<int>(rays_.size()) <= d) {
            const std::vector<Ray>& prev = rays_.back();
            std::vector<Ray> next;
            next.reserve(2 * prev.size() - 1);
            for (std::size_t k = 0; k + 1 < prev.size(); ++k) {
                next.push_back(prev[k]);
                next.push_back(MakeRay(0.5 * (prev[k].phi + prev[k + 1].phi)));
            }
            next.push_back(prev.back());
            rays_.push_back(std::move(next));
        }
        return rays_[static_cast<std::size_t>(d)];
    }

    double MaxChordOnEllipse(const std::vector<Ray>& rays) const {
        double m = 0.0;
        for (std::size_t k = 0; k + 1 < rays.size(); ++k) {
            m = std::max(m, Dist(Ellipse(rays[k]), Ellipse(rays[k + 1])));
        }
        return m;
    }

    double MaxChordOnRing(int d, double t) {
        const std::vector<Ray>& rays = Rays(d);
        double m = 0.0;
        for (std::size_t k = 0; k + 1 < rays.size(); ++k) {
            m = std::max(m, Dist(PlanePoint(rays[k], t), PlanePoint(rays[k + 1], t)));
        }
        return m;
    }

    void ChooseBaseRays() {
        // Start from the arc-length estimate, then grow until every chord fits.
        const double rho_max = std::max(a0_, b0_);
        int m_r = std::max(1, static_cast<int>(std::ceil(rho_max * phi_c_ / target_)));
        int m_t =
            std::max(1, static_cast<int>(std::ceil(rho_max * (0.5 * kPi - phi_c_) / target_)));
        for (;;) {
            const std::vector<Ray> rays = BaseRays(m_r, m_t);
            bool grown = false;
            for (int k = 0; k < m_r + m_t; ++k) {
                if (Dist(Ellipse(rays[k]), Ellipse(rays[k + 1])) > target_) {
                    (k < m_r ? m_r : m_t) += 1;
                    grown = true;
                    break;
                }
            }
            if (!grown) {
                rays_.assign(1, rays);
                m_ = m_r + m_t;
                return;
            }
        }
    }

    // Number of plane rings L and the refinement level d_l of each (d_0 = 0 at
    // the base ellipse, d_l − d_{l−1} ∈ {0, 1}) so that every ring edge and
    // every radial step is within the target.
    void ChoosePlaneLevels() {
        double radial0 = 0.0;
        for (const Ray& r : rays_[0])
            radial0 = std::max(radial0, Dist(Ellipse(r), PlanePoint(r, 1.0)));
        for (int levels = CellCount(radial0, target_);; ++levels) {
            std::vector<int> d{0};
            bool ok = true;
            for (int l = 1; l <= levels && ok; ++l) {
                const double t = static_cast<double>(l) / levels;
                int dl = d.back();
                if (MaxChordOnRing(dl, t) > target_) ++dl;
                ok = MaxChordOnRing(dl, t) <= target_;
                d.push_back(dl);
            }
            if (!ok) continue;
            double radial = 0.0;
            for (const Ray& r : Rays(d.back())) {
                radial = std::max(radial, Dist(Ellipse(r), PlanePoint(r, 1.0)));
            }
            if (radial / levels > target_) continue;
            levels_ = std::move(d);
            return;
        }
    }

    std::uint32_t AddVertex(CellTemplate& cell, double dx, double dy, double z, int bx, int by) {
        cell.vertices.push_back({dx + 0.0, dy + 0.0, z, bx, by});
        return static_cast<std::uint32_t>(cell.vertices.size() - 1);
    }

    // Adds two triangles for the quad (p0, p1, p2, p3) (counter-clockwise seen
    // from the side the normal points to), split along its shorter diagonal.
    static void AddQuad(CellTemplate& cell, std::uint32_t p0, std::uint32_t p1, std::uint32_t p2,
                        std::uint32_t p3) {
        const auto d2 = [&](std::uint32_t u, std::uint32_t v) {
            const TemplateVertex& a = cell.vertices[u];
            const TemplateVertex& b = cell.vertices[v];
            return (a.dx - b.dx) * (a.dx - b.dx) + (a.dy - b.dy) * (a.dy - b.dy) +
                   (a.z - b.z) * (a.z - b.z);
        };
        if (d2(p0, p2) <= d2(p1, p3)) {
            cell.triangles.push_back({p0, p1, p2});
            cell.triangles.push_back({p0, p2, p3});
        } else {
            cell.triangles.push_back({p0, p1, p3});
            cell.triangles.push_back({p1, p2, p3});
        }
    }

    void BuildPlane(CellTemplate& cell) {
        const int levels = static_cast<int>(levels_.size()) - 1;
        std::vector<std::uint32_t> prev;
        for (int l = 0; l <= levels; ++l) {
            const int d = levels_[static_cast<std::size_t>(l)];
            const std::vector<Ray>& rays = Rays(d);
            const double t = static_cast<double>(l) / levels;
            std::vector<std::uint32_t> ring;
            for (const RingSlot& slot : Unfold(m_ << d)) {
                const Ray& r = rays[static_cast<std::size_t>(slot.j)];
                int bx = 0, by = 0;
                P2 p;
                if (l == 0) {
                    p = Ellipse(r);
                } else if (l == levels) {
                    p = Border(r, &bx, &by);
                } else {
                    p = PlanePoint(r, t);
                }
                ring.push_back(AddVertex(cell, slot.sgx * p[0], slot.sgy * p[1], 0.0, slot.sgx * bx,
                                         slot.sgy * by));
            }
            if (l == 0) base_ring_ = ring;
            const std::size_t n = prev.size();
            if (l > 0 && ring.size() == n) {
                for (std::size_t k = 0; k < n; ++k) {
                    const std::size_t k1 = (k + 1) % n;
                    // The plane faces up: inner, outer, outer next, inner next.
                    AddQuad(cell, prev[k], ring[k], ring[k1], prev[k1]);
                }
            } else if (l > 0) {  // this ring doubles the rays of the previous one
                for (std::size_t k = 0; k < n; ++k) {
                    const std::size_t k1 = (k + 1) % n;
                    const std::uint32_t o0 = ring[2 * k], o1 = ring[2 * k + 1],
                                        o2 = ring[(2 * k + 2) % ring.size()];
                    cell.triangles.push_back({prev[k], o0, o1});
                    cell.triangles.push_back({prev[k], o1, prev[k1]});
                    cell.triangles.push_back({prev[k1], o1, o2});
                }
            }
            prev = std::move(ring);
        }
    }

    double MaxCyclicChord(const CellTemplate& cell, const std::vector<std::uint32_t>& ring) const {
        double m = 0.0;
        for (std::size_t k = 0; k < ring.size(); ++k) {
            const TemplateVertex& p = cell.vertices[ring[k]];
            const TemplateVertex& q = cell.vertices[ring[(k + 1) % ring.size()]];
            m = std::max(m, std::hypot(p.dx - q.dx, p.dy - q.dy));
        }
        return m;
    }

    void BuildCap(CellTemplate& cell) {
        const double a = spec_.a, b = spec_.b, c = spec_.c, zc = spec_.center_z;
        const double lateral = std::max(a, b);
        // Meridian levels of the parametric angle β, uniform on [β0, 0] (the
        // undercut, if any) and on [0, π/2], so the equator, the widest ring,
        // is sampled; as many as the longest meridian (semi-axes max(a, b), c)
        // needs.
        std::vector<double> betas{beta0_};
        const auto append_levels = [&](double lo, double hi) {
            int n = std::max(
                1, static_cast<int>(std::ceil(std::max(lateral, c) * (hi - lo) / target_)));
            const auto fits = [&](int steps) {
                for (int i = 0; i < steps; ++i) {
                    const double b1 = lo + (hi - lo) * i / steps,
                                 b2 = lo + (hi - lo) * (i + 1) / steps;
                    const double chord = std::hypot(lateral * (std::cos(b2) - std::cos(b1)),
                                                    c * (std::sin(b2) - std::sin(b1)));
                    if (chord > target_) return false;
                }
                return true;
            };
            while (!fits(n)) ++n;
            for (int i = 1; i < n; ++i) betas.push_back(lo + (hi - lo) * i / n);
            betas.push_back(hi);
        };
        if (beta0_ < 0.0) append_levels(beta0_, 0.0);
        append_levels(std::max(beta0_, 0.0), 0.5 * kPi);
        betas.back() = 0.5 * kPi;
        const int steps = static_cast<int>(betas.size()) - 1;

        // cos ψ, sin ψ of each base vertex (its parametric angle on the ellipse).
        std::vector<std::array<double, 2>> psi;
        for (std::uint32_t v : base_ring_) {
            psi.push_back({cell.vertices[v].dx / a0_, cell.vertices[v].dy / b0_});
        }
        std::vector<std::size_t> slots(base_ring_.size());  // base-ring positions in use
        for (std::size_t k = 0; k < slots.size(); ++k) slots[k] = k;
        std::vector<std::uint32_t> lower = base_ring_;
        for (int i = 1; i < steps; ++i) {
            const double beta = betas[static_cast<std::size_t>(i)];
            const double cb = beta == 0.0 ? 1.0 : std::cos(beta), z = zc + c * std::sin(beta);
            const auto make_ring = [&](const std::vector<std::size_t>& use) {
                std::vector<std::uint32_t> ring;
                for (std::size_t k : use) {
                    ring.push_back(
                        AddVertex(cell, a * cb * psi[k][0], b * cb * psi[k][1], z, 0, 0));
                }
                return ring;
            };
            std::vector<std::uint32_t> ring;
            bool halved = false;
            if (slots.size() % 2 == 0 && slots.size() >= 16) {
                std::vector<std::size_t> half;
                for (std::size_t k = 0; k < slots.size(); k += 2) half.push_back(slots[k]);
                const std::size_t mark = cell.vertices.size();
                ring = make_ring(half);
                if (MaxCyclicChord(cell, ring) <= target_) {
                    slots = std::move(half);
                    halved = true;
                } else {
                    cell.vertices.resize(mark);
                }
            }
            if (!halved) ring = make_ring(slots);
            const std::size_t n = ring.size();
            if (!halved) {
                for (std::size_t k = 0; k < n; ++k) {
                    const std::size_t k1 = (k + 1) % n;
                    AddQuad(cell, lower[k], lower[k1], ring[k1], ring[k]);
                }
            } else {
                for (std::size_t k = 0; k < n; ++k) {
                    const std::size_t k1 = (k + 1) % n;
                    const std::uint32_t l0 = lower[2 * k], l1 = lower[2 * k + 1],
                                        l2 = lower[(2 * k + 2) % lower.size()];
                    cell.triangles.push_back({l0, l1, ring[k]});
                    cell.triangles.push_back({l1, ring[k1], ring[k]});
                    cell.triangles.push_back({l1, l2, ring[k1]});
                }
            }
            lower = std::move(ring);
        }
        const std::uint32_t apex = AddVertex(cell, 0.0, 0.0, zc + c, 0, 0);
        for (std::size_t k = 0; k < lower.size(); ++k) {
            cell.triangles.push_back({lower[k], lower[(k + 1) % lower.size()], apex});
        }
    }

    CapSpec spec_;
    double hx_, hy_, target_;
    double beta0_ = 0.0, a0_ = 0.0, b0_ = 0.0, phi_c_ = 0.0;
    std::vector<std::vector<Ray>> rays_;  // per refinement level, quadrant 1
    int m_ = 0;                           // intervals per quadrant at level 0
    std::vector<int> levels_;             // refinement level of each plane ring
    std::vector<std::uint32_t> base_ring_;
};

double MaxEdge(const CellTemplate& cell) {
    double m = 0.0;
    for (const Triangle& t : cell.triangles) {
        for (int e = 0; e < 3; ++e) {
            const TemplateVertex& p = cell.vertices[t[static_cast<std::size_t>(e)]];
            const TemplateVertex& q = cell.vertices[t[static_cast<std::size_t>((e + 1) % 3)]];
            m = std::max(m, std::sqrt((p.dx - q.dx) * (p.dx - q.dx) +
                                      (p.dy - q.dy) * (p.dy - q.dy) + (p.z - q.z) * (p.z - q.z)));
        }
    }
    return m;
}

Mesh CapArray(const CapSpec& spec, std::string source) {
    // Ring edges and radial steps within res/√2 keep quad diagonals within
    // res; where a skewed quad still exceeds it, the targets shrink and the
    // cell is rebuilt (it is small: one cell of the lattice).
    double target = spec.resolution_um / kSqrt2;
    CellTemplate cell;
    for (int attempt = 0; attempt < 16; ++attempt) {
        cell = CellBuilder(spec, target).Build();
        if (MaxEdge(cell) <= spec.resolution_um) break;
        target *= 0.9;
    }

    const double total = static_cast<double>(cell.vertices.size()) * spec.nx * spec.ny;
    CheckVertexBudget(spec.kind, total, spec.resolution_um);

    Mesh mesh = MakeMesh(spec.nx * spec.sx, spec.ny * spec.sy, std::move(source));
    mesh.positions.reserve(static_cast<std::size_t>(total));
    mesh.triangles.reserve(cell.triangles.size() * static_cast<std::size_t>(spec.nx) * spec.ny);
    // Border vertices are shared with the neighbouring cell: their positions
    // are computed identically from both sides (border coordinate i·s, the
    // other one centre + mirrored offset), so an exact lookup welds them.
    std::unordered_map<std::uint64_t, std::uint32_t> border;
    const auto key = [](float x, float y) {
        std::uint32_t bx = 0, by = 0;
        std::memcpy(&bx, &x, sizeof bx);
        std::memcpy(&by, &y, sizeof by);
        return (static_cast<std::uint64_t>(bx) << 32) | by;
    };
    std::vector<std::uint32_t> index(cell.vertices.size());
    for (int j = 0; j < spec.ny; ++j) {
        for (int i = 0; i < spec.nx; ++i) {
            const double cx = (i + 0.5) * spec.sx, cy = (j + 0.5) * spec.sy;
            for (std::size_t v = 0; v < cell.vertices.size(); ++v) {
                const TemplateVertex& tv = cell.vertices[v];
                const double x = tv.bx > 0   ? (i + 1) * spec.sx
                                 : tv.bx < 0 ? i * spec.sx
                                             : cx + tv.dx;
                const double y = tv.by > 0   ? (j + 1) * spec.sy
                                 : tv.by < 0 ? j * spec.sy
                                             : cy + tv.dy;
                const Vec3f p = ToVec3f(x, y, tv.z);
                if (tv.bx != 0 || tv.by != 0) {
                    const auto [it, inserted] = border.try_emplace(
                        key(p.x, p.y), static_cast<std::uint32_t>(mesh.positions.size()));
                    if (inserted) mesh.positions.push_back(p);
                    index[v] = it->second;
                } else {
                    index[v] = static_cast<std::uint32_t>(mesh.positions.size());
                    mesh.positions.push_back(p);
                }
            }
            for (const Triangle& t : cell.triangles) {
                mesh.triangles.push_back({index[t[0]], index[t[1]], index[t[2]]});
            }
        }
    }
    return mesh;
}

// Rough vertex count of a cap array, checked before any meshing.
double EstimateCapVertices(const CapSpec& spec) {
    const double r = std::max({spec.a, spec.b, spec.c});
    const double per_cell =
        (spec.sx * spec.sy + 4.0 * kPi * r * r) / (0.25 * spec.resolution_um * spec.resolution_um);
    return per_cell * spec.nx * spec.ny;
}

Mesh GenerateCaps(CapSpec spec, const PatchSize& size, std::string description) {
    const Periods px = WholePeriods(spec.kind, spec.sx == spec.sy ? "spacing_um" : "spacing_x_um",
                                    spec.sx, "size width_um", size.width_um);
    const Periods py = WholePeriods(spec.kind, spec.sx == spec.sy ? "spacing_um" : "spacing_y_um",
                                    spec.sy, "size height_um", size.height_um);
    spec.nx = px.count;
    spec.ny = py.count;
    CheckVertexBudget(spec.kind, EstimateCapVertices(spec), spec.resolution_um);
    std::string source = fmt::format("{}({}, size={}, res={}um){}", spec.kind, description,
                                     SizeText(px.length_um, py.length_um), Num(spec.resolution_um),
                                     RoundingNote(size, px.length_um, py.length_um));
    return CapArray(spec, std::move(source));
}

// Caps of semi-axis `radius_um` along an axis whose lattice spacing is
// `spacing_um` must not touch their neighbours.
void CheckCapSpacing(std::string_view kind, std::string_view spacing_name, double spacing_um,
                     std::string_view radius_name, double radius_um) {
    if (!(spacing_um > 2.0 * radius_um)) {
        throw InvalidArgument(
            fmt::format("{}: {} = {} is out of range: allowed > 2 {} = {} (neighbouring caps "
                        "would touch or overlap)",
                        kind, spacing_name, Num(spacing_um), radius_name, Num(2.0 * radius_um)));
    }
}

// A square lattice of spherical caps (hemispheres, overhang); the default
// resolution is an eighth of the radius.
CapSpec SphereCapSpec(std::string_view kind, double radius_um, double spacing_um,
                      double resolution_um) {
    CapSpec spec;
    spec.kind = kind;
    spec.a = spec.b = spec.c = radius_um;
    spec.sx = spec.sy = spacing_um;
    spec.resolution_um = resolution_um > 0.0 ? resolution_um : radius_um / 8.0;
    return spec;
}

}  // namespace

Mesh GenerateFlat(const FlatParams& params) {
    constexpr std::string_view kind = "flat";
    CheckSize(kind, params.size);
    CheckResolution(kind, params.resolution_um);
    const double w = params.size.width_um, h = params.size.height_um;
    int nx = 1, ny = 1;
    if (params.resolution_um > 0.0) {
        // Square-ish cells whose diagonal is within the resolution.
        const double cell = params.resolution_um / kSqrt2;
        CheckVertexBudget(kind, (w / cell + 2.0) * (h / cell + 2.0), params.resolution_um);
        nx = CellCount(w, cell);
        ny = CellCount(h, cell);
    }
    std::string source = fmt::format("flat(size={}", SizeText(w, h));
    if (params.resolution_um > 0.0) source += fmt::format(", res={}um", Num(params.resolution_um));
    source += ")";
    Mesh mesh = MakeMesh(w, h, std::move(source));
    AppendGrid(mesh, nx, ny, [&](int i, int j) {
        return ToVec3f(i == nx ? w : w * i / nx, j == ny ? h : h * j / ny, 0.0);
    });
    return mesh;
}

namespace {

void CheckRidgeAngles(std::string_view kind, const RidgedParams& p) {
    CheckFinite(kind, "ridge_angle_deg", p.ridge_angle_deg);
    if (!(p.ridge_angle_deg > 0.0 && p.ridge_angle_deg < 90.0)) {
        throw InvalidArgument(
            fmt::format("{}: ridge_angle_deg = {} is out of range: allowed (0, 90)", kind,
                        Num(p.ridge_angle_deg)));
    }
    CheckFinite(kind, "back_wall_angle_deg", p.back_wall_angle_deg);
    if (!(p.back_wall_angle_deg >= p.ridge_angle_deg && p.back_wall_angle_deg <= 90.0)) {
        throw InvalidArgument(fmt::format(
            "{}: back_wall_angle_deg = {} is out of range: allowed [ridge_angle_deg = {}, 90] "
            "(the back wall is the steeper side)",
            kind, Num(p.back_wall_angle_deg), Num(p.ridge_angle_deg)));
    }
    CheckPositive(kind, "pitch_um", p.pitch_um);
}

// cot θ with cot 90° = 0 exactly (a vertical wall has no horizontal extent).
double Cot(double deg) { return deg == 90.0 ? 0.0 : 1.0 / std::tan(DegToRad(deg)); }

}  // namespace

// Thesis C3, Appendix A, Eq 8: r = p tan θr for a vertical back wall; with a
// wall of slope θw the pitch splits into r cot θr + r cot θw.
double RidgeHeightUm(const RidgedParams& params) {
    CheckRidgeAngles("ridged", params);
    return params.pitch_um / (Cot(params.ridge_angle_deg) + Cot(params.back_wall_angle_deg));
}

// Thesis C3 Fig. 1 / Appendix A: the sawtooth of pitch faces (slope θr) and
// back walls, extruded along the ridges.
Mesh GenerateRidged(const RidgedParams& params) {
    constexpr std::string_view kind = "ridged";
    CheckRidgeAngles(kind, params);
    CheckSize(kind, params.size);
    CheckResolution(kind, params.resolution_um);
    if (params.ridge_axis != RidgeAxis::kX && params.ridge_axis != RidgeAxis::kY) {
        throw InvalidArgument("ridged: ridge_axis must be x or y");
    }
    const bool along_x = params.ridge_axis == RidgeAxis::kX;
    const double length_u = along_x ? params.size.width_um : params.size.height_um;
    const double size_v = along_x ? params.size.height_um : params.size.width_um;
    const Periods pv = WholePeriods(kind, "pitch_um", params.pitch_um,
                                    along_x ? "size height_um" : "size width_um", size_v);
    const double p = params.pitch_um;
    const double h = RidgeHeightUm(params);
    const double face = params.back_wall_angle_deg == 90.0 ? p : h * Cot(params.ridge_angle_deg);
    const double wall = p - face;

    // Profile across the ridges (v, z), starting and ending at mid-face.
    std::vector<std::array<double, 2>> corners{{0.0, 0.5 * h}};
    for (int k = 0; k < pv.count; ++k) {
        corners.push_back({k * p + 0.5 * face, h});
        corners.push_back({k * p + 0.5 * face + wall, 0.0});
    }
    corners.push_back({pv.length_um, 0.5 * h});
    const double res = params.resolution_um;
    const double cell = res / kSqrt2;
    if (res > 0.0) {
        const double profile_length =
            pv.count * (face / std::cos(DegToRad(params.ridge_angle_deg)) + std::hypot(wall, h));
        CheckVertexBudget(kind, (length_u / cell + 2.0) * (profile_length / cell + 3.0 * pv.count),
                          res);
    }
    std::vector<std::array<double, 2>> profile{corners.front()};
    for (std::size_t k = 0; k + 1 < corners.size(); ++k) {
        const auto& c0 = corners[k];
        const auto& c1 = corners[k + 1];
        const int n = res > 0.0 ? CellCount(std::hypot(c1[0] - c0[0], c1[1] - c0[1]), cell) : 1;
        for (int i = 1; i <= n; ++i) {
            if (i == n) {
                profile.push_back(c1);
            } else {
                const double t = static_cast<double>(i) / n;
                profile.push_back({c0[0] + t * (c1[0] - c0[0]), c0[1] + t * (c1[1] - c0[1])});
            }
        }
    }
    const int nu = res > 0.0 ? CellCount(length_u, cell) : 1;
    const double tile_w = along_x ? length_u : pv.length_um;
    const double tile_h = along_x ? pv.length_um : length_u;

    std::string source =
        fmt::format("ridged(theta_r={}deg, pitch={}um, wall={}deg, axis={}, size={}",
                    Num(params.ridge_angle_deg), Num(p), Num(params.back_wall_angle_deg),
                    along_x ? "x" : "y", SizeText(tile_w, tile_h));
    if (res > 0.0) source += fmt::format(", res={}um", Num(res));
    source += ")" + RoundingNote(params.size, tile_w, tile_h);

    Mesh mesh = MakeMesh(tile_w, tile_h, std::move(source));
    const int n_profile = static_cast<int>(profile.size()) - 1;
    // Grid axis 0 along u, axis 1 along the profile: normal ∝ u × profile
    // tangent = (0, −dz, dv) in (u, v, n), up on pitch faces, +v on walls.
    AppendGrid(mesh, nu, n_profile, [&](int i, int j) {
        const double u = i == nu ? length_u : length_u * i / nu;
        const auto& vz = profile[static_cast<std::size_t>(j)];
        return along_x ? ToVec3f(u, vz[0], vz[1]) : ToVec3f(pv.length_um - vz[0], u, vz[1]);
    });
    return mesh;
}

// Thesis C4 Eq 3 (pattern I = ½ sin(2πu/λu) sin(2πv/λv) + ½) as the height
// field A sin(2πx/λu) sin(2πy/λv) of C4 Appendix B.
Mesh GenerateSinusoid(const SinusoidParams& params) {
    constexpr std::string_view kind = "sinusoid";
    CheckFinite(kind, "amplitude_um", params.amplitude_um);
    if (params.amplitude_um < 0.0) {
        throw InvalidArgument(fmt::format("{}: amplitude_um = {} is out of range: allowed >= 0",
                                          kind, Num(params.amplitude_um)));
    }
    CheckPositive(kind, "wavelength_u_um", params.wavelength_u_um);
    CheckPositive(kind, "wavelength_v_um", params.wavelength_v_um);
    CheckSize(kind, params.size);
    CheckResolution(kind, params.resolution_um);
    const double lu = params.wavelength_u_um, lv = params.wavelength_v_um, a = params.amplitude_um;
    const Periods px =
        WholePeriods(kind, "wavelength_u_um", lu, "size width_um", params.size.width_um);
    const Periods py =
        WholePeriods(kind, "wavelength_v_um", lv, "size height_um", params.size.height_um);
    const double res = params.resolution_um > 0.0 ? params.resolution_um : std::min(lu, lv) / 32.0;
    // |∇z| <= G = 2πA √(1/λu² + 1/λv²), so an edge of lateral length l is at
    // most l √(1 + G²) long in 3-D: cells with diagonal res / √(1 + G²).
    const double g = 2.0 * kPi * a * std::hypot(1.0 / lu, 1.0 / lv);
    const double cell = res / (kSqrt2 * std::sqrt(1.0 + g * g));
    CheckVertexBudget(kind, (px.length_um / cell + 2.0) * (py.length_um / cell + 2.0), res);
    // A multiple of 4 cells per wavelength puts vertices on every crest, trough
    // and zero crossing, so the extremes ±A are sampled exactly.
    const int nx = 4 * CellCount(lu / 4.0, cell) * px.count;
    const int ny = 4 * CellCount(lv / 4.0, cell) * py.count;
    std::string source =
        fmt::format("sinusoid(A={}um, lambda_u={}um, lambda_v={}um, size={}, res={}um){}", Num(a),
                    Num(lu), Num(lv), SizeText(px.length_um, py.length_um), Num(res),
                    RoundingNote(params.size, px.length_um, py.length_um));
    Mesh mesh = MakeMesh(px.length_um, py.length_um, std::move(source));
    std::vector<double> sx(static_cast<std::size_t>(nx) + 1), sy(static_cast<std::size_t>(ny) + 1);
    // The last row and column repeat the first exactly, so opposite borders
    // have equal heights (sin(2πn) is not exactly 0 in floating point).
    for (int i = 0; i <= nx; ++i) {
        sx[static_cast<std::size_t>(i)] =
            std::sin(2.0 * kPi * (i == nx ? 0.0 : px.length_um * i / nx) / lu);
    }
    for (int j = 0; j <= ny; ++j) {
        sy[static_cast<std::size_t>(j)] =
            std::sin(2.0 * kPi * (j == ny ? 0.0 : py.length_um * j / ny) / lv);
    }
    AppendGrid(mesh, nx, ny, [&](int i, int j) {
        const double x = i == nx ? px.length_um : px.length_um * i / nx;
        const double y = j == ny ? py.length_um : py.length_um * j / ny;
        return ToVec3f(x, y, a * sx[static_cast<std::size_t>(i)] * sy[static_cast<std::size_t>(j)]);
    });
    return mesh;
}

// Thesis C5 §6, HEMISPHERES (Fig. 1 left, Fig. 11).
Mesh GenerateHemispheres(const HemispheresParams& params) {
    constexpr std::string_view kind = "hemispheres";
    CheckPositive(kind, "radius_um", params.radius_um);
    CheckPositive(kind, "spacing_um", params.spacing_um);
    CheckSize(kind, params.size);
    CheckResolution(kind, params.resolution_um);
    CheckCapSpacing(kind, "spacing_um", params.spacing_um, "radius_um", params.radius_um);
    return GenerateCaps(
        SphereCapSpec(kind, params.radius_um, params.spacing_um, params.resolution_um), params.size,
        fmt::format("radius={}um, spacing={}um", Num(params.radius_um), Num(params.spacing_um)));
}

// Thesis C5 §6, OVERHANG (Fig. 1 right; ch. 4 Fig. 4.11): more than a
// hemisphere above the plane, so the caps overhang their base.
Mesh GenerateOverhang(const OverhangParams& params) {
    constexpr std::string_view kind = "overhang";
    CheckPositive(kind, "radius_um", params.radius_um);
    CheckFinite(kind, "center_height_um", params.center_height_um);
    if (!(params.center_height_um > 0.0 && params.center_height_um < params.radius_um)) {
        throw InvalidArgument(fmt::format(
            "{}: center_height_um = {} is out of range: allowed (0, radius_um = {}) (0 gives "
            "hemispheres without undercut; radius_um or more detaches the sphere from the plane)",
            kind, Num(params.center_height_um), Num(params.radius_um)));
    }
    CheckPositive(kind, "spacing_um", params.spacing_um);
    CheckSize(kind, params.size);
    CheckResolution(kind, params.resolution_um);
    CheckCapSpacing(kind, "spacing_um", params.spacing_um, "radius_um", params.radius_um);
    CapSpec spec = SphereCapSpec(kind, params.radius_um, params.spacing_um, params.resolution_um);
    spec.center_z = params.center_height_um;
    return GenerateCaps(
        spec, params.size,
        fmt::format("radius={}um, center_height={}um, spacing={}um", Num(params.radius_um),
                    Num(params.center_height_um), Num(params.spacing_um)));
}

// Thesis C5 §6, AXICON (Fig. 12 bottom; ch. 3.3.1 "nine prolonged hemispheres").
Mesh GenerateAxicon(const AxiconParams& params) {
    constexpr std::string_view kind = "axicon";
    CheckPositive(kind, "radius_x_um", params.radius_x_um);
    CheckPositive(kind, "radius_y_um", params.radius_y_um);
    CheckPositive(kind, "height_um", params.height_um);
    CheckPositive(kind, "spacing_x_um", params.spacing_x_um);
    CheckPositive(kind, "spacing_y_um", params.spacing_y_um);
    CheckSize(kind, params.size);
    CheckResolution(kind, params.resolution_um);
    CheckCapSpacing(kind, "spacing_x_um", params.spacing_x_um, "radius_x_um", params.radius_x_um);
    CheckCapSpacing(kind, "spacing_y_um", params.spacing_y_um, "radius_y_um", params.radius_y_um);
    CapSpec spec;
    spec.kind = kind;
    spec.a = params.radius_x_um;
    spec.b = params.radius_y_um;
    spec.c = params.height_um;
    spec.sx = params.spacing_x_um;
    spec.sy = params.spacing_y_um;
    spec.resolution_um = params.resolution_um > 0.0 ? params.resolution_um
                                                    : std::min({spec.a, spec.b, spec.c}) / 8.0;
    return GenerateCaps(spec, params.size,
                        fmt::format("radii={}x{}x{}um, spacing={}x{}um", Num(spec.a), Num(spec.b),
                                    Num(spec.c), Num(spec.sx), Num(spec.sy)));
}

std::string_view ToString(GratingProfile profile) {
    switch (profile) {
        case GratingProfile::kSinusoidal:
            return "sinusoidal";
        case GratingProfile::kBinary:
            return "binary";
        case GratingProfile::kBlazed:
            return "blazed";
    }
    return "unknown";
}

GratingProfile ParseGratingProfile(std::string_view name) {
    for (GratingProfile p :
         {GratingProfile::kSinusoidal, GratingProfile::kBinary, GratingProfile::kBlazed}) {
        if (name == ToString(p)) return p;
    }
    throw InvalidArgument(
        fmt::format("grating: profile '{}' is unknown: allowed sinusoidal, binary, blazed", name));
}

namespace {

constexpr std::string_view kGratingKind = "grating";

void CheckGrating(const GratingParams& p) {
    constexpr std::string_view kind = kGratingKind;
    if (p.profile != GratingProfile::kSinusoidal && p.profile != GratingProfile::kBinary &&
        p.profile != GratingProfile::kBlazed) {
        throw InvalidArgument("grating: profile must be sinusoidal, binary or blazed");
    }
    CheckPositive(kind, "period_um", p.period_um);
    CheckFinite(kind, "blaze_deg", p.blaze_deg);
    const bool blazed = p.profile == GratingProfile::kBlazed;
    if (!blazed && p.blaze_deg != 0.0) {
        throw InvalidArgument(fmt::format(
            "{}: blaze_deg = {} applies to profile blazed only (profile is {}); allowed 0 here",
            kind, Num(p.blaze_deg), ToString(p.profile)));
    }
    if (!(p.blaze_deg >= 0.0 && p.blaze_deg < 90.0)) {
        throw InvalidArgument(fmt::format(
            "{}: blaze_deg = {} is out of range: allowed (0, 90), or 0 to take it from depth_um",
            kind, Num(p.blaze_deg)));
    }
    if (!(blazed && p.blaze_deg > 0.0)) CheckPositive(kind, "depth_um", p.depth_um);
    CheckFinite(kind, "duty", p.duty);
    if (!(p.duty > 0.0 && p.duty < 1.0)) {
        throw InvalidArgument(
            fmt::format("{}: duty = {} is out of range: allowed (0, 1) (land width / period)", kind,
                        Num(p.duty)));
    }
    if (p.chords_per_period < 4 || p.chords_per_period % 2 != 0) {
        throw InvalidArgument(fmt::format(
            "{}: chords_per_period = {} is out of range: allowed even numbers >= 4 (crests and "
            "troughs are vertices)",
            kind, p.chords_per_period));
    }
    if (p.rows < 1) {
        throw InvalidArgument(
            fmt::format("{}: rows = {} is out of range: allowed >= 1", kind, p.rows));
    }
    CheckSize(kind, p.size);
    CheckResolution(kind, p.resolution_um);
}

// One period of the profile, (x, z) for x from 0 to Λ (the last point repeats
// the first shifted by Λ); a wall is two consecutive points with equal x.
std::vector<std::array<double, 2>> GratingPeriod(const GratingParams& p, double depth_um) {
    const double l = p.period_um, d = depth_um;
    switch (p.profile) {
        case GratingProfile::kSinusoidal: {
            const int n = p.chords_per_period;
            std::vector<std::array<double, 2>> period;
            for (int i = 0; i <= n; ++i) {
                // i % n: the last point's height equals the first exactly.
                const double phase = 2.0 * kPi * static_cast<double>(i % n) / n;
                period.push_back({i == n ? l : l * i / n, 0.5 * d * (1.0 - std::cos(phase))});
            }
            period[static_cast<std::size_t>(n / 2)][1] = d;  // the crest exactly
            return period;
        }
        case GratingProfile::kBinary: {
            const double x1 = 0.5 * (1.0 - p.duty) * l, x2 = 0.5 * (1.0 + p.duty) * l;
            return {{0.0, 0.0}, {x1, 0.0}, {x1, d}, {x2, d}, {x2, 0.0}, {l, 0.0}};
        }
        case GratingProfile::kBlazed:
            return {{0.0, 0.5 * d}, {0.5 * l, d}, {0.5 * l, 0.0}, {l, 0.5 * d}};
    }
    return {};
}

}  // namespace

double GratingBlazeDeg(const GratingParams& params) {
    CheckGrating(params);
    if (params.blaze_deg > 0.0) return params.blaze_deg;
    return std::atan(params.depth_um / params.period_um) * 180.0 / kPi;
}

double GratingDepthUm(const GratingParams& params) {
    CheckGrating(params);
    if (params.profile == GratingProfile::kBlazed && params.blaze_deg > 0.0) {
        return params.period_um * std::tan(DegToRad(params.blaze_deg));
    }
    return params.depth_um;
}

// A 1D grating: the profile of GratingPeriod repeated over whole periods
// along x and extruded along y.
Mesh GenerateGrating(const GratingParams& params) {
    constexpr std::string_view kind = kGratingKind;
    CheckGrating(params);
    const double depth = GratingDepthUm(params);
    const Periods px =
        WholePeriods(kind, "period_um", params.period_um, "size width_um", params.size.width_um);
    const double height = params.size.height_um;
    const std::vector<std::array<double, 2>> period = GratingPeriod(params, depth);
    const double res = params.resolution_um;
    const double cell = res / kSqrt2;  // a cell's diagonal is within res
    if (res > 0.0) {
        double length = 0.0;
        for (std::size_t k = 0; k + 1 < period.size(); ++k) {
            length += std::hypot(period[k + 1][0] - period[k][0], period[k + 1][1] - period[k][1]);
        }
        CheckVertexBudget(kind,
                          (px.count * (length / cell + static_cast<double>(period.size()))) *
                              (height / cell + params.rows + 2.0),
                          res);
    } else {
        CheckVertexBudget(kind, px.count * static_cast<double>(period.size()) * (params.rows + 1.0),
                          res);
    }

    // The whole profile, each segment split to the resolution.
    std::vector<std::array<double, 2>> profile{period.front()};
    for (int k = 0; k < px.count; ++k) {
        const double shift = k * params.period_um;
        for (std::size_t s = 0; s + 1 < period.size(); ++s) {
            const std::array<double, 2> c0{shift + period[s][0], period[s][1]};
            std::array<double, 2> c1{shift + period[s + 1][0], period[s + 1][1]};
            if (k + 1 == px.count && s + 2 == period.size()) c1[0] = px.length_um;
            const int n = res > 0.0 ? CellCount(std::hypot(c1[0] - c0[0], c1[1] - c0[1]), cell) : 1;
            for (int i = 1; i < n; ++i) {
                const double t = static_cast<double>(i) / n;
                profile.push_back({c0[0] + t * (c1[0] - c0[0]), c0[1] + t * (c1[1] - c0[1])});
            }
            profile.push_back(c1);
        }
    }
    const int ny = std::max(params.rows, res > 0.0 ? CellCount(height, cell) : 1);

    std::string source = fmt::format("grating(profile={}, period={}um, depth={}um",
                                     ToString(params.profile), Num(params.period_um), Num(depth));
    if (params.profile == GratingProfile::kSinusoidal) {
        source += fmt::format(", chords={}", params.chords_per_period);
    } else if (params.profile == GratingProfile::kBinary) {
        source += fmt::format(", duty={}", Num(params.duty));
    } else {
        source += fmt::format(", blaze={}deg", Num(GratingBlazeDeg(params)));
    }
    source += fmt::format(", size={}, rows={}", SizeText(px.length_um, height), ny);
    if (res > 0.0) source += fmt::format(", res={}um", Num(res));
    source += ")" + RoundingNote(params.size, px.length_um, height);

    Mesh mesh = MakeMesh(px.length_um, height, std::move(source));
    const int n_profile = static_cast<int>(profile.size()) - 1;
    // Grid axis 0 along the profile, axis 1 along y: normal ∝ (dx, 0, dz) ×
    // (0, dy, 0) = (−dz, 0, dx) dy, up on faces, towards −x on rising walls.
    AppendGrid(mesh, n_profile, ny, [&](int i, int j) {
        const auto& xz = profile[static_cast<std::size_t>(i)];
        return ToVec3f(xz[0], j == ny ? height : height * j / ny, xz[1]);
    });
    return mesh;
}

std::string_view ToString(ProceduralKind kind) {
    switch (kind) {
        case ProceduralKind::kFlat:
            return "flat";
        case ProceduralKind::kRidged:
            return "ridged";
        case ProceduralKind::kSinusoid:
            return "sinusoid";
        case ProceduralKind::kHemispheres:
            return "hemispheres";
        case ProceduralKind::kOverhang:
            return "overhang";
        case ProceduralKind::kAxicon:
            return "axicon";
        case ProceduralKind::kGrating:
            return "grating";
    }
    return "unknown";
}

ProceduralKind ParseProceduralKind(std::string_view name) {
    for (ProceduralKind k :
         {ProceduralKind::kFlat, ProceduralKind::kRidged, ProceduralKind::kSinusoid,
          ProceduralKind::kHemispheres, ProceduralKind::kOverhang, ProceduralKind::kAxicon,
          ProceduralKind::kGrating}) {
        if (name == ToString(k)) return k;
    }
    throw InvalidArgument(fmt::format(
        "unknown procedural microgeometry '{}': allowed flat, ridged, sinusoid, hemispheres, "
        "overhang, axicon, grating",
        name));
}

// KindOf relies on the variant's alternatives being in the enum's order.
template <ProceduralKind kKind, class T>
constexpr bool kAlternativeIs =
    std::is_same_v<std::variant_alternative_t<static_cast<std::size_t>(kKind), ProceduralParams>,
                   T>;
static_assert(kAlternativeIs<ProceduralKind::kFlat, FlatParams> &&
              kAlternativeIs<ProceduralKind::kRidged, RidgedParams> &&
              kAlternativeIs<ProceduralKind::kSinusoid, SinusoidParams> &&
              kAlternativeIs<ProceduralKind::kHemispheres, HemispheresParams> &&
              kAlternativeIs<ProceduralKind::kOverhang, OverhangParams> &&
              kAlternativeIs<ProceduralKind::kAxicon, AxiconParams> &&
              kAlternativeIs<ProceduralKind::kGrating, GratingParams>);

ProceduralKind KindOf(const ProceduralParams& params) {
    return static_cast<ProceduralKind>(params.index());
}

ProceduralParams DefaultProceduralParams(ProceduralKind kind) {
    switch (kind) {
        case ProceduralKind::kFlat:
            return FlatParams{};
        case ProceduralKind::kRidged:
            return RidgedParams{};
        case ProceduralKind::kSinusoid:
            return SinusoidParams{};
        case ProceduralKind::kHemispheres:
            return HemispheresParams{};
        case ProceduralKind::kOverhang:
            return OverhangParams{};
        case ProceduralKind::kAxicon:
            return AxiconParams{};
        case ProceduralKind::kGrating:
            return GratingParams{};
    }
    throw InvalidArgument("unknown procedural microgeometry kind");
}

namespace {
struct GenerateVisitor {
    Mesh operator()(const FlatParams& p) const { return GenerateFlat(p); }
    Mesh operator()(const RidgedParams& p) const { return GenerateRidged(p); }
    Mesh operator()(const SinusoidParams& p) const { return GenerateSinusoid(p); }
    Mesh operator()(const HemispheresParams& p) const { return GenerateHemispheres(p); }
    Mesh operator()(const OverhangParams& p) const { return GenerateOverhang(p); }
    Mesh operator()(const AxiconParams& p) const { return GenerateAxicon(p); }
    Mesh operator()(const GratingParams& p) const { return GenerateGrating(p); }
};
}  // namespace

Mesh Generate(const ProceduralParams& params) { return std::visit(GenerateVisitor{}, params); }

}  // namespace microscatter::microgeom
