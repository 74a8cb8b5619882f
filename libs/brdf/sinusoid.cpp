#include "microscatter/brdf/sinusoid.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "microscatter/core/error.h"
#include "microscatter/spectral/fresnel.h"
#include "microscatter/spectral/ior.h"

namespace microscatter::brdf {
namespace {

constexpr double kPi = 3.14159265358979323846;

void Require(bool ok, const char* field, double value, const char* range) {
    if (!ok) {
        throw InvalidArgument(fmt::format("SinusoidG1: {} = {} is outside the allowed range {}",
                                          field, value, range));
    }
}

void CheckProfile(double amplitude, double wavelength) {
    Require(std::isfinite(amplitude) && amplitude >= 0.0, "amplitude", amplitude, "[0, inf)");
    Require(std::isfinite(wavelength) && wavelength > 0.0, "wavelength", wavelength, "(0, inf)");
}

// Eq 4-5 on the unit profile h(ξ) = sin ξ (ξ = kx, slope amplitude a = Ak),
// which leaves G1 unchanged: h'(ξ) = a cos ξ in the scaled units. The light
// comes from +ξ; s = cot θ is the ray slope in the original units.
double G1Unchecked(double theta_rad, double amplitude, double wavelength) {
    if (amplitude == 0.0) return 1.0;
    const double k = 2.0 * kPi / wavelength;
    const double a = amplitude * k;  // largest slope of the profile
    const double s = std::cos(theta_rad) / std::sin(theta_rad);
    if (!(s < a)) return 1.0;  // |s/(Ak)| ≥ 1: no tangent ray, no shadow (θ = 0 lands here)
    // Tangent point on the concave rising flank: a cos ξ0 = s, ξ0 ∈ (0, π/2].
    const double xi0 = std::acos(s / a);
    // Gap between the tangent line and the profile, in units of A:
    //   g(ξ) = sin ξ0 + (s/a)(ξ − ξ0) − sin ξ.
    // g' = s/a − cos ξ > 0 on (ξ0 − 2π, −ξ0) and < 0 on (−ξ0, ξ0), so g rises
    // from g(ξ0 − 2π) = −2π s/a < 0 to g(−ξ0) > 0 and falls to g(ξ0) = 0: the
    // intersection x1 is the one root in the bracket [ξ0 − 2π, −ξ0], found by
    // bisection (robust near grazing and near the tangent limit s → a, where
    // Newton's derivative vanishes).
    const double sa = s / a;
    const double h0 = std::sin(xi0);
    auto gap = [&](double xi) { return h0 + sa * (xi - xi0) - std::sin(xi); };
    double lo = xi0 - 2.0 * kPi, hi = -xi0;
    for (int it = 0; it < 200 && hi - lo > 1e-13 * 2.0 * kPi; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (gap(mid) < 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    const double xi1 = 0.5 * (lo + hi);
    const double g1 = 1.0 - (xi0 - xi1) / (2.0 * kPi);
    return std::fmin(1.0, std::fmax(0.0, g1));  // only round-off can leave [0, 1]
}

// G1 depends on the ray slope s and the slope amplitude a only through
// r = s/a (G1Unchecked works on the unit profile), so SinusoidBrdf looks it
// up in one table over r ∈ [0, 1] (G1 = 1 beyond), built once: linear
// interpolation between 4097 nodes spaced evenly in ρ = √(1 − r), which
// resolves the steep onset at r → 1 (within 1e-5 of the bisection).
class G1Table {
  public:
    static constexpr int kNodes = 4097;

    G1Table() {
        for (int i = 0; i < kNodes; ++i) {
            const double rho = double(i) / (kNodes - 1);
            const double r = 1.0 - rho * rho;
            // Unit profile (A = 1, Λ = 2π: a = 1), ray slope s = r = cot θ.
            values_[static_cast<std::size_t>(i)] =
                i == kNodes - 1 ? 0.0 : G1Unchecked(std::atan2(1.0, r), 1.0, 2.0 * kPi);
        }
    }

    // G1 for a direction whose projection has horizontal component |t| and
    // vertical z > 0, on a profile of slope amplitude a >= 0.
    double operator()(double t, double z, double a) const {
        const double run = a * std::abs(t);
        if (!(z < run)) return 1.0;  // r = z/run >= 1: no tangent ray
        const double f = std::sqrt(1.0 - z / run) * (kNodes - 1);
        const int i = std::min(kNodes - 2, static_cast<int>(f));
        const double u = f - i;
        return (1.0 - u) * values_[static_cast<std::size_t>(i)] +
               u * values_[static_cast<std::size_t>(i) + 1];
    }

  private:
    std::array<double, kNodes> values_{};
};

const G1Table& SharedG1Table() {
    static const G1Table table;
    return table;
}

}  // namespace

// C4 App. B Eq 4-5; see sinusoid.h.
double SinusoidG1(double theta_rad, double amplitude, double wavelength) {
    CheckProfile(amplitude, wavelength);
    Require(std::isfinite(theta_rad) && theta_rad >= 0.0 && theta_rad <= 0.5 * kPi, "theta_rad",
            theta_rad, "[0, pi/2]");
    return G1Unchecked(theta_rad, amplitude, wavelength);
}

double SinusoidG1Projected(const Vec3& w, bool proj_x, double amplitude, double wavelength) {
    CheckProfile(amplitude, wavelength);
    Require(std::isfinite(w.z) && w.z >= 0.0, "w.z", w.z, "[0, 1]");
    const double t = proj_x ? w.x : w.y;
    return G1Unchecked(std::atan2(std::abs(t), w.z), amplitude, wavelength);
}

// C4 App. B: G1(ω) = G1(ω_x) G1(ω_y).
double SinusoidG1_2D(const Vec3& w, double amplitude, double wavelength_u, double wavelength_v) {
    return SinusoidG1Projected(w, true, amplitude, wavelength_u) *
           SinusoidG1Projected(w, false, amplitude, wavelength_v);
}

}  // namespace microscatter::brdf

// ---------------------------------------------------------------------------
// SinusoidBrdf

namespace microscatter::brdf {
namespace {

double Dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

Vec3 Normalize(const Vec3& a) {
    const double len = std::sqrt(Dot(a, a));
    return {a.x / len, a.y / len, a.z / len};
}

void RequireParam(bool ok, const char* field, double value, const char* range) {
    if (!ok) {
        throw InvalidArgument(fmt::format("SinusoidBrdf: {} = {} is outside the allowed range {}",
                                          field, value, range));
    }
}

// Two uniforms in [0, 1) from one, 26 bits each (the sampler needs four
// numbers when rough: two phases, two Gaussian slopes).
std::pair<double, double> SplitUniform(double u) {
    const double scaled = u * 67108864.0;  // 2^26
    const double whole = std::floor(scaled);
    return {(whole + 0.5) / 67108864.0, scaled - whole};
}

// The slope of the profile at phases (ξ, η) ∈ [0, 2π)²: (au cos ξ sin η,
// av sin ξ cos η) for the product, (au cos ξ, 0) for the 1-D profile.
std::pair<double, double> ProfileSlope(SinusoidProfile profile, double au, double av, double xi,
                                       double eta) {
    if (profile == SinusoidProfile::kOneD) return {au * std::cos(xi), 0.0};
    return {au * std::cos(xi) * std::sin(eta), av * std::sin(xi) * std::cos(eta)};
}

// Gaussian blur along one axis of a row-major grid (nx × ny), kernel radius
// 6σ, in place: stride 1 along x, nx along y.
void BlurAxis(std::vector<double>& grid, int nx, int ny, bool along_x, double sigma_cells) {
    const int radius = static_cast<int>(std::ceil(6.0 * sigma_cells));
    std::vector<double> kernel(static_cast<std::size_t>(2 * radius + 1));
    double sum = 0.0;
    for (int k = -radius; k <= radius; ++k) {
        const double v = std::exp(-0.5 * k * k / (sigma_cells * sigma_cells));
        kernel[static_cast<std::size_t>(k + radius)] = v;
        sum += v;
    }
    for (double& v : kernel) v /= sum;
    const int n = along_x ? nx : ny, lines = along_x ? ny : nx;
    std::vector<double> line(static_cast<std::size_t>(n)), out(static_cast<std::size_t>(n));
    for (int l = 0; l < lines; ++l) {
        auto at = [&](int i) -> double& {
            return grid[along_x ? static_cast<std::size_t>(l) * nx + i
                                : static_cast<std::size_t>(i) * nx + l];
        };
        for (int i = 0; i < n; ++i) line[static_cast<std::size_t>(i)] = at(i);
        for (int i = 0; i < n; ++i) {
            double acc = 0.0;
            const int k0 = std::max(-radius, -i), k1 = std::min(radius, n - 1 - i);
            for (int k = k0; k <= k1; ++k) {
                acc += kernel[static_cast<std::size_t>(k + radius)] *
                       line[static_cast<std::size_t>(i + k)];
            }
            out[static_cast<std::size_t>(i)] = acc;
        }
        for (int i = 0; i < n; ++i) at(i) = out[static_cast<std::size_t>(i)];
    }
}

}  // namespace

// The slope density of the rough profile: the profile's slopes on a phase
// grid, splatted bilinearly onto a grid of nodes spaced σ/6 (the splat's tent
// adds a variance of h²/6, taken off the blur), blurred by the roughness'
// Gaussian, looked up by cubic convolution. The 1-D profile tabulates sx only; its sy
// density is the Gaussian itself.
class SinusoidSlopeTable {
  public:
    static constexpr double kNodesPerSigma = 6.0;

    SinusoidSlopeTable(SinusoidProfile profile, double au, double av, double alpha_u,
                       double alpha_v)
        : one_d_(profile == SinusoidProfile::kOneD) {
        const double sx = alpha_u / std::sqrt(2.0), sy = alpha_v / std::sqrt(2.0);
        sigma_y_ = sy;
        hx_ = sx / kNodesPerSigma;
        hy_ = sy / kNodesPerSigma;
        nx_ = Nodes(au, sx, hx_, "alpha_u", alpha_u);
        ny_ = one_d_ ? 1 : Nodes(av, sy, hy_, "alpha_v", alpha_v);
        x0_ = -0.5 * (nx_ - 1) * hx_;
        y0_ = -0.5 * (ny_ - 1) * hy_;
        values_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), 0.0);
        // Phase nodes: both phases move both slopes, so four per table node of
        // the longer axis (at least 512) along each, which keeps a phase step
        // below a third of a node and the splatted histogram smooth at the
        // scale of the blur.
        const int mx = std::max(512, 4 * std::max(nx_, ny_)), my = one_d_ ? 1 : mx;
        const double two_pi = 2.0 * kPi;
        for (int j = 0; j < my; ++j) {
            const double eta = two_pi * (j + 0.5) / my;
            for (int i = 0; i < mx; ++i) {
                const auto [px, py] =
                    ProfileSlope(one_d_ ? SinusoidProfile::kOneD : SinusoidProfile::kProduct, au,
                                 av, two_pi * (i + 0.5) / mx, eta);
                Splat(px, py);
            }
        }
        const double tent = 1.0 / 6.0;  // the splat's variance, in cells²
        const double blur = std::sqrt(kNodesPerSigma * kNodesPerSigma - tent);
        BlurAxis(values_, nx_, ny_, true, blur);
        if (!one_d_) BlurAxis(values_, nx_, ny_, false, blur);
        const double norm = 1.0 / (double(mx) * double(my) * hx_ * (one_d_ ? 1.0 : hy_));
        for (double& v : values_) v *= norm;
    }

    // Catmull–Rom (cubic convolution) lookup: within 0.2 % of the direct
    // convolution where bilinear interpolation at the same spacing was off by
    // 0.8 % (at the blurred edges of the smooth density). It can undershoot
    // next to the table's empty margins: clamped at 0.
    double Density(double sx, double sy) const {
        const double fx = (sx - x0_) / hx_;
        if (!(fx >= 0.0) || fx > nx_ - 1) return 0.0;
        const int i = std::min(nx_ - 2, static_cast<int>(fx));
        double wx[4];
        CubicWeights(fx - i, wx);
        if (one_d_) {
            double px = 0.0;
            for (int a = 0; a < 4; ++a) px += wx[a] * At(i - 1 + a, 0);
            return std::max(0.0, px) * std::exp(-0.5 * sy * sy / (sigma_y_ * sigma_y_)) /
                   (std::sqrt(2.0 * kPi) * sigma_y_);
        }
        const double fy = (sy - y0_) / hy_;
        if (!(fy >= 0.0) || fy > ny_ - 1) return 0.0;
        const int j = std::min(ny_ - 2, static_cast<int>(fy));
        double wy[4];
        CubicWeights(fy - j, wy);
        double sum = 0.0;
        for (int b = 0; b < 4; ++b) {
            double row = 0.0;
            for (int a = 0; a < 4; ++a) row += wx[a] * At(i - 1 + a, j - 1 + b);
            sum += wy[b] * row;
        }
        return std::max(0.0, sum);
    }

  private:
    // Nodes covering [−(a + 6σ), a + 6σ] at spacing h, odd (a node at 0).
    static int Nodes(double a, double sigma, double h, const char* field, double alpha) {
        const double half = std::ceil((a + 6.0 * sigma) / h);
        if (!(2.0 * half + 1.0 <= SinusoidBrdf::kMaxTableCells)) {
            // 2 ceil((a + 6σ)/h) + 1 <= N with h = σ/K and σ = α/√2.
            const double k = kNodesPerSigma;
            const double minimum =
                std::sqrt(2.0) * 2.0 * k * a / (SinusoidBrdf::kMaxTableCells - 1 - 12.0 * k - 2.0);
            throw InvalidArgument(fmt::format(
                "SinusoidBrdf: {} = {} is outside the allowed range: its slope table would need "
                "{} cells per axis (at most {}) for the slope amplitude {:.4g}; use {} >= {:.3g}, "
                "or 0 for smooth facets",
                field, alpha, 2.0 * half + 1.0, SinusoidBrdf::kMaxTableCells, a, field,
                minimum * 1.01));
        }
        return static_cast<int>(2.0 * half + 1.0);
    }

    static void CubicWeights(double t, double w[4]) {
        const double t2 = t * t, t3 = t2 * t;
        w[0] = 0.5 * (-t3 + 2.0 * t2 - t);
        w[1] = 0.5 * (3.0 * t3 - 5.0 * t2 + 2.0);
        w[2] = 0.5 * (-3.0 * t3 + 4.0 * t2 + t);
        w[3] = 0.5 * (t3 - t2);
    }

    // A node's value, 0 beyond the table (its margins are empty anyway).
    double At(int i, int j) const {
        if (i < 0 || i >= nx_ || j < 0 || j >= ny_) return 0.0;
        return values_[static_cast<std::size_t>(j) * nx_ + i];
    }

    void Splat(double sx, double sy) {
        const double fx = (sx - x0_) / hx_;
        const int i = std::min(nx_ - 2, std::max(0, static_cast<int>(fx)));
        const double tx = fx - i;
        if (one_d_) {
            values_[static_cast<std::size_t>(i)] += 1.0 - tx;
            values_[static_cast<std::size_t>(i) + 1] += tx;
            return;
        }
        const double fy = (sy - y0_) / hy_;
        const int j = std::min(ny_ - 2, std::max(0, static_cast<int>(fy)));
        const double ty = fy - j;
        const std::size_t k = static_cast<std::size_t>(j) * nx_ + i;
        values_[k] += (1.0 - tx) * (1.0 - ty);
        values_[k + 1] += tx * (1.0 - ty);
        values_[k + nx_] += (1.0 - tx) * ty;
        values_[k + nx_ + 1] += tx * ty;
    }

    bool one_d_;
    double sigma_y_ = 0.0;
    double hx_ = 0.0, hy_ = 0.0, x0_ = 0.0, y0_ = 0.0;
    int nx_ = 0, ny_ = 0;
    std::vector<double> values_;
};

const char* ToString(SinusoidProfile profile) {
    return profile == SinusoidProfile::kOneD ? "1d" : "product";
}

SinusoidProfile ParseSinusoidProfile(const std::string& name) {
    if (name == "product") return SinusoidProfile::kProduct;
    if (name == "1d") return SinusoidProfile::kOneD;
    throw InvalidArgument(
        fmt::format("sinusoid profile '{}' is unknown: allowed product, 1d", name));
}

SinusoidBrdf::SinusoidBrdf(const SinusoidParams& params) : params_(params) {
    const auto& p = params;
    RequireParam(p.profile == SinusoidProfile::kProduct || p.profile == SinusoidProfile::kOneD,
                 "profile", static_cast<double>(p.profile), "{product, 1d}");
    RequireParam(std::isfinite(p.amplitude_um) && p.amplitude_um > 0.0, "amplitude_um",
                 p.amplitude_um, "(0, inf)");
    RequireParam(std::isfinite(p.wavelength_u_um) && p.wavelength_u_um > 0.0, "wavelength_u_um",
                 p.wavelength_u_um, "(0, inf)");
    if (p.profile == SinusoidProfile::kProduct) {
        RequireParam(std::isfinite(p.wavelength_v_um) && p.wavelength_v_um > 0.0, "wavelength_v_um",
                     p.wavelength_v_um, "(0, inf)");
    }
    RequireParam(std::isfinite(p.alpha_u) && p.alpha_u >= 0.0, "alpha_u", p.alpha_u, "[0, inf)");
    RequireParam(std::isfinite(p.alpha_v) && p.alpha_v >= 0.0, "alpha_v", p.alpha_v, "[0, inf)");
    if ((p.alpha_u == 0.0) != (p.alpha_v == 0.0)) {
        throw InvalidArgument(fmt::format(
            "SinusoidBrdf: alpha_u = {} and alpha_v = {} conflict: both 0 (smooth facets) or "
            "both > 0 (rough facets)",
            p.alpha_u, p.alpha_v));
    }
    if (p.profile == SinusoidProfile::kOneD && p.alpha_u == 0.0) {
        throw InvalidArgument(
            "SinusoidBrdf: alpha_u = 0 is outside the allowed range (0, inf) for the 1d profile: "
            "its smooth slopes across the ridges are all 0 (a Dirac D), so it needs roughness");
    }
    RequireParam(std::isfinite(p.eta) && p.eta > 0.0, "eta", p.eta, "(0, inf)");
    RequireParam(std::isfinite(p.rho_d) && p.rho_d >= 0.0 && p.rho_d <= 1.0, "rho_d", p.rho_d,
                 "[0, 1]");
    if (p.ior && !p.ior->real_valued()) {
        throw InvalidArgument(fmt::format(
            "SinusoidBrdf: ior '{}' is absorbing (complex); the sinusoid model needs a dielectric",
            p.ior->name()));
    }
    slope_u_ = 2.0 * kPi * p.amplitude_um / p.wavelength_u_um;
    slope_v_ = p.profile == SinusoidProfile::kProduct
                   ? 2.0 * kPi * p.amplitude_um / p.wavelength_v_um
                   : 0.0;
    if (p.alpha_u > 0.0) {
        table_ = std::make_shared<const SinusoidSlopeTable>(p.profile, slope_u_, slope_v_,
                                                            p.alpha_u, p.alpha_v);
    }
}

std::string SinusoidBrdf::Describe() const {
    const auto& p = params_;
    return fmt::format(
        "sinusoid(profile={}, A_um={}, lambda_u_um={}{}, alpha_u={}, alpha_v={}, eta={}, "
        "rho_d={})",
        ToString(p.profile), p.amplitude_um, p.wavelength_u_um,
        p.profile == SinusoidProfile::kProduct ? fmt::format(", lambda_v_um={}", p.wavelength_v_um)
                                               : std::string(),
        p.alpha_u, p.alpha_v, p.ior ? p.ior->name() : fmt::format("{}", p.eta), p.rho_d);
}

double SinusoidBrdf::Eta(double wavelength_nm) const {
    return params_.ior ? params_.ior->RealIndex(wavelength_nm) : params_.eta;
}

// The product profile's closed form (sinusoid.h) when smooth, else the table.
double SinusoidBrdf::SlopeDensity(double sx, double sy) const {
    if (table_) return table_->Density(sx, sy);
    const double p = sx / slope_u_, q = sy / slope_v_;
    const double s = p + q, t = q - p;
    if (!(std::abs(s) < 1.0 && std::abs(t) < 1.0)) return 0.0;
    return 2.0 / (kPi * kPi * slope_u_ * slope_v_ * std::sqrt((1.0 - s * s) * (1.0 - t * t)));
}

double SinusoidBrdf::D(const Vec3& wm) const {
    if (!(wm.z > 0.0)) return 0.0;
    const double z2 = wm.z * wm.z;
    return SlopeDensity(wm.x / wm.z, wm.y / wm.z) / (z2 * z2);
}

// SinusoidG1_2D (or its u factor), from the shared table.
double SinusoidBrdf::G1(const Vec3& w) const {
    const G1Table& table = SharedG1Table();
    const double gu = table(w.x, w.z, slope_u_);
    if (params_.profile == SinusoidProfile::kOneD) return gu;
    return gu * table(w.y, w.z, slope_v_);
}

// C4 App. B with C3 Eq 6's form: reflection and subsurface terms.
double SinusoidBrdf::Eval(const Vec3& wi, const Vec3& wo, double wavelength_nm) const {
    if (wi.z <= 0.0 || wo.z <= 0.0) return 0.0;
    const Vec3 h = Normalize({wi.x + wo.x, wi.y + wo.y, wi.z + wo.z});
    const double d = D(h);
    if (d == 0.0) return 0.0;
    const double g = G1(wi) * G1(wo);
    const double fr = spectral::FresnelDielectric(Dot(wi, h), Eta(wavelength_nm));
    const double ft = 1.0 - fr;
    return g * d * (fr + params_.rho_d / kPi * ft * ft) / (4.0 * wi.z * wo.z);
}

Vec3 SinusoidBrdf::SampleNormal(const std::array<double, 3>& u) const {
    const auto [u0, g0] = SplitUniform(u[0]);
    const auto [u1, g1] = SplitUniform(u[1]);
    auto [sx, sy] =
        ProfileSlope(params_.profile, slope_u_, slope_v_, 2.0 * kPi * u0, 2.0 * kPi * u1);
    if (table_) {
        // Beckmann's slopes are Gaussian with variance α²/2 per axis (Box–Muller).
        const double r = std::sqrt(-std::log(1.0 - g0));
        sx += params_.alpha_u * r * std::cos(2.0 * kPi * g1);
        sy += params_.alpha_v * r * std::sin(2.0 * kPi * g1);
    }
    return Normalize({-sx, -sy, 1.0});
}

// Density of wo = reflect(wi, ωm), ωm ~ D(ωm)(ωm·n), counting the normals
// Sample keeps (wi·ωm > 0): the Jacobian 1/(4 wo·ωh).
double SinusoidBrdf::LobePdf(const Vec3& wi, const Vec3& wo) const {
    const Vec3 h = Normalize({wi.x + wo.x, wi.y + wo.y, wi.z + wo.z});
    const double cos_oh = Dot(wo, h);
    if (!(cos_oh > 0.0)) return 0.0;
    return D(h) * h.z / (4.0 * cos_oh);
}

double SinusoidBrdf::Pdf(const Vec3& wi, const Vec3& wo, double /*wavelength_nm*/) const {
    if (wi.z <= 0.0 || wo.z <= 0.0) return 0.0;
    return kLobeProbability * LobePdf(wi, wo) + (1.0 - kLobeProbability) * wo.z / kPi;
}

std::optional<BrdfSample> SinusoidBrdf::Sample(const Vec3& wi, const std::array<double, 3>& u,
                                               double wavelength_nm) const {
    if (wi.z <= 0.0) return std::nullopt;
    Vec3 wo;
    if (u[2] < kLobeProbability) {
        const Vec3 wm = SampleNormal(u);
        const double cos_im = Dot(wi, wm);
        if (cos_im <= 0.0) return std::nullopt;  // a back-facing normal: lost
        wo = {2.0 * cos_im * wm.x - wi.x, 2.0 * cos_im * wm.y - wi.y, 2.0 * cos_im * wm.z - wi.z};
    } else {
        const double r = std::sqrt(u[0]);
        const double phi = 2.0 * kPi * u[1];
        wo = {r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0, 1.0 - u[0]))};
    }
    if (wo.z <= 0.0) return std::nullopt;
    wo = Normalize(wo);
    const double pdf = Pdf(wi, wo, wavelength_nm);
    if (!(pdf > 0.0)) return std::nullopt;
    return BrdfSample{wo, pdf, Eval(wi, wo, wavelength_nm) * wo.z / pdf};
}

}  // namespace microscatter::brdf
