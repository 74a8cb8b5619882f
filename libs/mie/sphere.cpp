#include "microscatter/mie/sphere.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "microscatter/core/error.h"
#include "sphere_internal.h"

namespace microscatter::mie {

namespace {

using cd = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;

double Abs(double v) { return std::abs(v); }
double Abs(const cd& v) { return std::abs(v); }
double RealPart(double v) { return v; }
double RealPart(const cd& v) { return v.real(); }
cd ToComplex(double v) { return {v, 0.0}; }
cd ToComplex(const cd& v) { return v; }
double Norm(const cd& v) { return v.real() * v.real() + v.imag() * v.imag(); }
// Smith's (1962) complex division: GCC's operator/ goes through __divdc3
// (C99 Annex G inf/nan handling), several times slower in the inner loops.
inline cd Div(const cd& p, const cd& q) {
    const double qr = q.real(), qi = q.imag();
    if (std::abs(qr) >= std::abs(qi)) {
        const double t = qi / qr, inv = 1.0 / (qr + qi * t);
        return {(p.real() + p.imag() * t) * inv, (p.imag() - p.real() * t) * inv};
    }
    const double t = qr / qi, inv = 1.0 / (qr * t + qi);
    return {(p.real() * t + p.imag()) * inv, (p.imag() * t - p.real()) * inv};
}

// ξ_n = ψ_n − iχ_n.
inline cd Xi(double psi, double chi) { return {psi, -chi}; }
inline cd Xi(const cd& psi, const cd& chi) { return psi - cd(0.0, 1.0) * chi; }

// Lentz (1976), "Generating Bessel functions in Mie scattering calculations
// using continued fractions", Appl. Opt. 15, 668: D_n(z) = −n/z +
// J_{n−1/2}(z)/J_{n+1/2}(z), the ratio as the continued fraction
// a_1 + 1/(a_2 + 1/(a_3 + ...)), a_k = (−1)^{k+1} 2(n + k − 1/2)/z, summed by the
// modified Lentz method (Thompson & Barnett 1986) instead of Lentz's
// original product form.
cd LentzLogDerivative(int n, cd z) {
    const double nu = n + 0.5;
    constexpr double kTiny = 1e-300;
    const cd inv_z = Div(cd(1.0), z);
    auto term = [&](int k) { return ((k % 2 == 1) ? 2.0 : -2.0) * (nu + k - 1) * inv_z; };
    cd f = term(1);
    if (f == 0.0) f = kTiny;
    cd c = f, d = 0.0;
    // Converges in about max(0, |z| − n) + a few dozen steps.
    const long max_steps = 4000000 + 4 * static_cast<long>(std::abs(z));
    for (long k = 2; k < max_steps; ++k) {
        const cd ak = term(static_cast<int>(k));
        d = ak + d;
        if (d == 0.0) d = kTiny;
        d = Div(cd(1.0), d);
        c = ak + Div(cd(1.0), c);
        if (c == 0.0) c = kTiny;
        const cd delta = c * d;
        f *= delta;
        if (std::abs(delta - 1.0) < 1e-16) return -static_cast<double>(n) * inv_z + f;
    }
    throw RuntimeFailure(
        fmt::format("mie: Lentz continued fraction for D_{}(mx), mx = {}{:+}i, did not converge", n,
                    z.real(), z.imag()));
}

// The same continued fraction for a real argument, in real arithmetic (the
// seed of ψ_n(x) for a clear host).
double LentzRatioReal(int n, double z) {
    const double nu = n + 0.5, inv_z = 1.0 / z;
    constexpr double kTiny = 1e-300;
    double f = 2.0 * nu * inv_z, c = f, d = 0.0;
    if (f == 0.0) f = c = kTiny;
    for (int k = 2; k < 100000000; ++k) {
        const double ak = ((k % 2 == 1) ? 2.0 : -2.0) * (nu + k - 1) * inv_z;
        d = ak + d;
        if (d == 0.0) d = kTiny;
        d = 1.0 / d;
        c = ak + 1.0 / c;
        if (c == 0.0) c = kTiny;
        const double delta = c * d;
        f *= delta;
        if (std::abs(delta - 1.0) < 1e-16) return f;  // J_{n−1/2}(z)/J_{n+1/2}(z)
    }
    throw RuntimeFailure(
        fmt::format("mie: continued fraction for ψ_{}({}) did not converge", n, z));
}

// ψ_N/ψ_{N+1} = J_{N+1/2}/J_{N+3/2}.
double PsiRatio(int terms, double x) { return LentzRatioReal(terms + 1, x); }
cd PsiRatio(int terms, const cd& x) {
    return LentzLogDerivative(terms + 1, x) + static_cast<double>(terms + 1) * Div(cd(1.0), x);
}

// Wiscombe (1980), Eqs. (4)–(7) (in his exp(+iωt) convention, m = n − ik):
// â_1, b̂_1, â_2 with a_n = x³ â_n for |m|x < 0.1. Returned in ours.
void SmallParticleSeries(cd m_ours, double x, MieCoefficients& out) {
    const cd m = std::conj(m_ours);
    const cd m2 = m * m;
    const double x2 = x * x, x3 = x2 * x, x4 = x2 * x2;
    const cd i(0.0, 1.0);
    const cd denominator = m2 + 2.0 + (1.0 - 0.7 * m2) * x2 -
                           (8.0 * m2 * m2 - 385.0 * m2 + 350.0) * x4 / 1400.0 +
                           2.0 * i * (m2 - 1.0) * x3 * (1.0 - 0.1 * x2) / 3.0;
    const cd a1 = 2.0 * i * (m2 - 1.0) / 3.0 * (1.0 - 0.1 * x2 + (4.0 * m2 + 5.0) * x4 / 1400.0) /
                  denominator;
    const cd b1 = i * x2 * (m2 - 1.0) / 45.0 * (1.0 + (2.0 * m2 - 5.0) / 70.0 * x2) /
                  (1.0 - (2.0 * m2 - 5.0) / 30.0 * x2);
    const cd a2 = i * x2 * (m2 - 1.0) / 15.0 * (1.0 - x2 / 14.0) /
                  (2.0 * m2 + 3.0 - (2.0 * m2 - 7.0) / 14.0 * x2);
    // â_1 carries the radiative reaction in its denominator; b̂_1 and â_2 do
    // not, so they get it here: a coefficient P/(P − iQ) ≈ c = iP/Q is
    // c/(1 + c), which keeps Re a = |a|² for real m (Qext = Qsca to O(x^10)).
    const cd b1_full = std::conj(b1) * x3, a2_full = std::conj(a2) * x3;
    out.a = {std::conj(a1) * x3, a2_full / (1.0 + a2_full)};
    out.b = {b1_full / (1.0 + b1_full), cd(0.0)};
    out.small_particle_series = true;
}

// Wiscombe's switch: |m|x < 0.1, and x < 0.1 for m < 1 (the series' relative
// error grows like max(1, |m|)^2 x^2 per term; about 1e-6 at the switch).
bool UseSmallParticleSeries(cd m, double x) { return std::max(1.0, std::abs(m)) * x < 0.1; }

void CheckIndex(cd m) {
    if (!std::isfinite(m.real()) || !std::isfinite(m.imag()) || m.real() < 0.0 ||
        std::abs(m) == 0.0 || std::abs(m) > 1e4) {
        throw InvalidArgument(fmt::format(
            "mie: relative index m = {}{:+}i is outside the supported range (finite, Re m >= 0, "
            "0 < |m| <= 1e4)",
            m.real(), m.imag()));
    }
}

template <typename X>
void CheckSize(X x, cd m) {
    const double ax = Abs(x);
    if (!std::isfinite(ax) || !(RealPart(x) > 0.0) || ax > 2e5) {
        throw InvalidArgument(
            fmt::format("mie: size parameter x = {} is outside (0, 2e5]", RealPart(x)));
    }
    if (std::abs(m) * ax > 2e6) {
        throw InvalidArgument(fmt::format(
            "mie: |m|x = {:g} exceeds 2e6 (m = {}{:+}i, x = {}); the recurrences are not run "
            "that far",
            std::abs(m) * ax, m.real(), m.imag(), RealPart(x)));
    }
}

}  // namespace

namespace internal {

// The general algorithm for a real (non-absorbing host) or complex (absorbing
// host) size parameter. ψ_n(x) = x j_n(x), χ_n(x) = −x y_n(x), ξ_n = ψ_n − iχ_n
// (Bohren & Huffman §4.8 with their exp(−iωt)); m with Im m >= 0.
template <typename X>
void ComputeCoefficientsGeneral(cd m, X x, int terms, MieScratch<X>& s, cd* a, cd* b) {
    const cd mx = m * ToComplex(x);
    const cd inv_mx = Div(cd(1.0), mx);

    // D_n(mx): the continued fraction gives D_N exactly, so the downward
    // recurrence needs no start above N (an arbitrary start would: the
    // "+15" of BHMIE loses digits for nearly real m at x >= 100).
    s.d.resize(static_cast<std::size_t>(terms) + 1);
    cd d = LentzLogDerivative(terms, mx);
    s.d[static_cast<std::size_t>(terms)] = d;
    for (int n = terms; n > 1; --n) {
        const cd nz = static_cast<double>(n) * inv_mx;
        d = nz - Div(cd(1.0), d + nz);
        s.d[static_cast<std::size_t>(n - 1)] = d;
    }

    // ψ_n(x) downward from the exact ratio ψ_N/ψ_{N+1} = D_{N+1}(x) + (N+1)/x
    // (the same continued fraction), normalised to sin x or ψ_1 below.
    s.psi.resize(static_cast<std::size_t>(terms) + 1);
    X next = X(1.0), current = PsiRatio(terms, x);
    s.psi[static_cast<std::size_t>(terms)] = current;
    const X inv_x = X(1.0) / x;
    for (int n = terms; n > 0; --n) {
        X prev = static_cast<double>(2 * n + 1) * inv_x * current - next;
        next = current;
        current = prev;
        if (Abs(current) > 1e200) {  // rescale what is stored so far
            for (int k = n; k <= terms; ++k) s.psi[static_cast<std::size_t>(k)] *= 1e-200;
            current *= 1e-200;
            next *= 1e-200;
        }
        s.psi[static_cast<std::size_t>(n - 1)] = current;
    }
    const X sin_x = std::sin(x), cos_x = std::cos(x);
    {
        const X psi0 = sin_x;
        const X psi1 = sin_x * inv_x - cos_x;
        const X scale = Abs(psi0) >= Abs(psi1) ? psi0 / s.psi[0] : psi1 / s.psi[1];
        for (auto& v : s.psi) v *= scale;
    }

    X chi_prev = -sin_x;  // χ_{−1}
    X chi = cos_x;        // χ_0
    const cd inv_m = Div(cd(1.0), m);
    for (int n = 1; n <= terms; ++n) {
        const X chi_next = static_cast<double>(2 * n - 1) * inv_x * chi - chi_prev;
        chi_prev = chi;
        chi = chi_next;
        const auto un = static_cast<std::size_t>(n);
        const cd psi_n = ToComplex(s.psi[un]), psi_prev = ToComplex(s.psi[un - 1]);
        const cd xi = Xi(s.psi[un], chi);
        const cd xi_prev = Xi(s.psi[un - 1], chi_prev);
        const cd n_over_x = static_cast<double>(n) * ToComplex(inv_x);
        const cd da = s.d[un] * inv_m + n_over_x;
        const cd db = m * s.d[un] + n_over_x;
        a[n - 1] = Div(da * psi_n - psi_prev, da * xi - xi_prev);
        b[n - 1] = Div(db * psi_n - psi_prev, db * xi - xi_prev);
    }
}

void ComputeCoefficientsReal(double m, double x, int terms, MieScratch<double>& s, cd* a, cd* b) {
    const double mx = m * x, inv_mx = 1.0 / mx, inv_x = 1.0 / x, inv_m = 1.0 / m;
    // D_N(mx) = −N/mx + J_{N−1/2}(mx)/J_{N+1/2}(mx) from the continued fraction.
    s.d_real.resize(static_cast<std::size_t>(terms) + 1);
    double d = LentzRatioReal(terms, mx) - static_cast<double>(terms) * inv_mx;
    s.d_real[static_cast<std::size_t>(terms)] = d;
    for (int n = terms; n > 1; --n) {
        const double nz = static_cast<double>(n) * inv_mx;
        d = nz - 1.0 / (d + nz);
        s.d_real[static_cast<std::size_t>(n - 1)] = d;
    }
    s.psi.resize(static_cast<std::size_t>(terms) + 1);
    double next = 1.0, current = LentzRatioReal(terms + 1, x);
    s.psi[static_cast<std::size_t>(terms)] = current;
    for (int n = terms; n > 0; --n) {
        const double prev = static_cast<double>(2 * n + 1) * inv_x * current - next;
        next = current;
        current = prev;
        if (std::abs(current) > 1e200) {
            for (int k = n; k <= terms; ++k) s.psi[static_cast<std::size_t>(k)] *= 1e-200;
            current *= 1e-200;
            next *= 1e-200;
        }
        s.psi[static_cast<std::size_t>(n - 1)] = current;
    }
    const double sin_x = std::sin(x), cos_x = std::cos(x);
    {
        const double psi1 = sin_x * inv_x - cos_x;
        const double scale = std::abs(sin_x) >= std::abs(psi1) ? sin_x / s.psi[0] : psi1 / s.psi[1];
        for (auto& v : s.psi) v *= scale;
    }
    double chi_prev = -sin_x, chi = cos_x;
    for (int n = 1; n <= terms; ++n) {
        const double chi_next = static_cast<double>(2 * n - 1) * inv_x * chi - chi_prev;
        chi_prev = chi;
        chi = chi_next;
        const auto un = static_cast<std::size_t>(n);
        const double psi_n = s.psi[un], psi_prev = s.psi[un - 1];
        const double n_over_x = static_cast<double>(n) * inv_x;
        const double da = s.d_real[un] * inv_m + n_over_x;
        const double db = m * s.d_real[un] + n_over_x;
        // a_n = P/(P − iQ) = P(P + iQ)/(P² + Q²).
        const double pa = da * psi_n - psi_prev, qa = da * chi - chi_prev;
        const double pb = db * psi_n - psi_prev, qb = db * chi - chi_prev;
        const double fa = pa / (pa * pa + qa * qa), fb = pb / (pb * pb + qb * qb);
        a[n - 1] = {pa * fa, qa * fa};
        b[n - 1] = {pb * fb, qb * fb};
    }
}

template void ComputeCoefficientsGeneral<double>(cd, double, int, MieScratch<double>&, cd*, cd*);
template void ComputeCoefficientsGeneral<cd>(cd, cd, int, MieScratch<cd>&, cd*, cd*);

QscaG FastQscaG(cd m, double x, MieScratch<double>& s) {
    m = cd(m.real(), std::abs(m.imag()));
    MieCoefficients series;
    const cd* a;
    const cd* b;
    int terms;
    if (UseSmallParticleSeries(m, x)) {
        SmallParticleSeries(m, x, series);
        a = series.a.data();
        b = series.b.data();
        terms = 2;
    } else {
        terms = WiscombeTermCount(x);
        s.a.resize(static_cast<std::size_t>(terms));
        s.b.resize(static_cast<std::size_t>(terms));
        if (m.imag() == 0.0) {
            ComputeCoefficientsReal(m.real(), x, terms, s, s.a.data(), s.b.data());
        } else {
            ComputeCoefficientsGeneral(m, x, terms, s, s.a.data(), s.b.data());
        }
        a = s.a.data();
        b = s.b.data();
    }
    double ext = 0.0, sca = 0.0, gsum = 0.0;
    for (int n = 1; n <= terms; ++n) {
        const cd an = a[n - 1], bn = b[n - 1];
        const double dn = n;
        ext += (2.0 * dn + 1.0) * (an.real() + bn.real());
        sca += (2.0 * dn + 1.0) * (Norm(an) + Norm(bn));
        gsum += (2.0 * dn + 1.0) / (dn * (dn + 1.0)) * (an * std::conj(bn)).real();
        if (n < terms) {
            const cd an1 = a[n], bn1 = b[n];
            gsum +=
                dn * (dn + 2.0) / (dn + 1.0) * (an * std::conj(an1) + bn * std::conj(bn1)).real();
        }
    }
    QscaG out;
    out.qext = 2.0 / (x * x) * ext;
    out.qsca = 2.0 / (x * x) * sca;
    out.g = sca > 0.0 ? 2.0 * gsum / sca : 0.0;
    return out;
}

}  // namespace internal

int WiscombeTermCount(double x) {
    const double c = std::cbrt(x);
    double n;
    if (x <= 8.0) {
        n = x + 4.0 * c + 1.0;
    } else if (x < 4200.0) {
        n = x + 4.05 * c + 2.0;
    } else {
        n = x + 4.0 * c + 2.0;
    }
    return std::max(2, static_cast<int>(n));
}

MieCoefficients ComputeMieCoefficients(std::complex<double> m, double x) {
    CheckIndex(m);
    CheckSize(x, m);
    m = cd(m.real(), std::abs(m.imag()));
    MieCoefficients out;
    if (UseSmallParticleSeries(m, x)) {
        SmallParticleSeries(m, x, out);
        return out;
    }
    const int terms = WiscombeTermCount(x);
    out.a.resize(static_cast<std::size_t>(terms));
    out.b.resize(static_cast<std::size_t>(terms));
    internal::MieScratch<double> scratch;
    if (m.imag() == 0.0) {
        internal::ComputeCoefficientsReal(m.real(), x, terms, scratch, out.a.data(), out.b.data());
    } else {
        internal::ComputeCoefficientsGeneral(m, x, terms, scratch, out.a.data(), out.b.data());
    }
    return out;
}

MieEfficiencies EfficienciesFromCoefficients(const MieCoefficients& c, double x) {
    const std::size_t terms = c.a.size();
    double ext = 0.0, sca = 0.0, gsum = 0.0;
    cd back = 0.0;
    for (std::size_t k = 0; k < terms; ++k) {
        const double n = static_cast<double>(k + 1);
        const cd an = c.a[k], bn = c.b[k];
        ext += (2.0 * n + 1.0) * (an.real() + bn.real());
        sca += (2.0 * n + 1.0) * (Norm(an) + Norm(bn));
        gsum += (2.0 * n + 1.0) / (n * (n + 1.0)) * (an * std::conj(bn)).real();
        if (k + 1 < terms) {
            gsum += n * (n + 2.0) / (n + 1.0) *
                    (an * std::conj(c.a[k + 1]) + bn * std::conj(c.b[k + 1])).real();
        }
        back += ((k % 2 == 0) ? -1.0 : 1.0) * (2.0 * n + 1.0) * (an - bn);
    }
    MieEfficiencies out;
    out.qext = 2.0 / (x * x) * ext;
    out.qsca = 2.0 / (x * x) * sca;
    // A passive sphere absorbs nothing or more; below zero is rounding.
    out.qabs = std::max(0.0, out.qext - out.qsca);
    out.qback = Norm(back) / (x * x);
    out.g = sca > 0.0 ? 2.0 * gsum / sca : 0.0;
    out.terms = static_cast<int>(terms);
    return out;
}

MieEfficiencies SphereEfficiencies(std::complex<double> m, double x) {
    return EfficienciesFromCoefficients(ComputeMieCoefficients(m, x), x);
}

std::vector<ScatteringAmplitudes> SphereAmplitudes(std::complex<double> m, double x,
                                                   const std::vector<double>& mu) {
    for (std::size_t i = 0; i < mu.size(); ++i) {
        if (!(mu[i] >= -1.0 && mu[i] <= 1.0)) {
            throw InvalidArgument(
                fmt::format("mie: mu[{}] = {} is not a cosine in [-1, 1]", i, mu[i]));
        }
    }
    const MieCoefficients c = ComputeMieCoefficients(m, x);
    std::vector<ScatteringAmplitudes> out(mu.size());
    for (std::size_t i = 0; i < mu.size(); ++i) {
        // Angular functions π_n, τ_n (Bohren & Huffman Eq. 4.47).
        double pi_prev = 0.0, pi = 1.0;
        cd s1 = 0.0, s2 = 0.0;
        for (std::size_t k = 0; k < c.a.size(); ++k) {
            const double n = static_cast<double>(k + 1);
            const double tau = n * mu[i] * pi - (n + 1.0) * pi_prev;
            const double f = (2.0 * n + 1.0) / (n * (n + 1.0));
            s1 += f * (c.a[k] * pi + c.b[k] * tau);
            s2 += f * (c.a[k] * tau + c.b[k] * pi);
            const double pi_next = ((2.0 * n + 1.0) * mu[i] * pi - (n + 1.0) * pi_prev) / n;
            pi_prev = pi;
            pi = pi_next;
        }
        out[i] = {s1, s2};
    }
    return out;
}

std::vector<double> PhaseFunction(std::complex<double> m, double x, const std::vector<double>& mu) {
    const auto s = SphereAmplitudes(m, x, mu);
    const double qsca = SphereEfficiencies(m, x).qsca;
    std::vector<double> p(mu.size());
    for (std::size_t i = 0; i < mu.size(); ++i) {
        p[i] = (Norm(s[i].s1) + Norm(s[i].s2)) / (2.0 * kPi * x * x * qsca);
    }
    return p;
}

CrossSections SphereCrossSections(std::complex<double> n_particle, std::complex<double> n_host,
                                  double radius_um, double wavelength_nm) {
    if (!(radius_um > 0.0) || !std::isfinite(radius_um)) {
        throw InvalidArgument(fmt::format("mie: radius_um = {} must be > 0", radius_um));
    }
    if (!(wavelength_nm > 0.0) || !std::isfinite(wavelength_nm)) {
        throw InvalidArgument(fmt::format("mie: wavelength_nm = {} must be > 0", wavelength_nm));
    }
    if (!(n_host.real() > 0.0)) {
        throw InvalidArgument(
            fmt::format("mie: host index {}{:+}i must have n > 0", n_host.real(), n_host.imag()));
    }
    n_host = cd(n_host.real(), std::abs(n_host.imag()));
    n_particle = cd(n_particle.real(), std::abs(n_particle.imag()));
    const double wavelength_um = wavelength_nm * 1e-3;
    const double area = kPi * radius_um * radius_um;
    CrossSections out;
    if (n_host.imag() == 0.0) {
        const double x = 2.0 * kPi * radius_um * n_host.real() / wavelength_um;
        const MieEfficiencies q = SphereEfficiencies(n_particle / n_host.real(), x);
        out.ext_um2 = q.qext * area;
        out.sca_um2 = q.qsca * area;
        out.abs_um2 = q.qabs * area;
        out.g = q.g;
        return out;
    }
    const cd m = n_particle / n_host;
    const cd x = 2.0 * kPi * radius_um * n_host / wavelength_um;
    CheckIndex(cd(m.real(), std::abs(m.imag())));
    CheckSize(x, m);
    if (x.imag() > 50.0) {
        throw InvalidArgument(
            fmt::format("mie: the host absorbs too strongly for a sphere of radius {} µm at {} nm "
                        "(Im x = {:g} > 50)",
                        radius_um, wavelength_nm, x.imag()));
    }
    const int terms = WiscombeTermCount(std::abs(x));
    std::vector<cd> a(static_cast<std::size_t>(terms)), b(a.size());
    internal::MieScratch<cd> scratch;
    // The general algorithm needs Im m >= 0 for the continued fraction only
    // through mx; m itself may be any passive ratio here.
    internal::ComputeCoefficientsGeneral(m, x, terms, scratch, a.data(), b.data());
    double sca = 0.0, gsum = 0.0;
    cd ext = 0.0;
    for (int k = 0; k < terms; ++k) {
        const double n = k + 1;
        const auto uk = static_cast<std::size_t>(k);
        ext += (2.0 * n + 1.0) * (a[uk] + b[uk]);
        sca += (2.0 * n + 1.0) * (Norm(a[uk]) + Norm(b[uk]));
        gsum += (2.0 * n + 1.0) / (n * (n + 1.0)) * (a[uk] * std::conj(b[uk])).real();
        if (k + 1 < terms) {
            gsum += n * (n + 2.0) / (n + 1.0) *
                    (a[uk] * std::conj(a[uk + 1]) + b[uk] * std::conj(b[uk + 1])).real();
        }
    }
    const double alpha = 4.0 * kPi * radius_um * n_host.imag() / wavelength_um;
    // α²/(2(1 + (α − 1)e^α)) → 1 as α → 0; its series avoids the cancellation.
    const double factor = alpha < 1e-3
                              ? 1.0 / (1.0 + 2.0 * alpha / 3.0 + alpha * alpha / 4.0)
                              : alpha * alpha / (2.0 * (1.0 + (alpha - 1.0) * std::exp(alpha)));
    const double wl2 = wavelength_um * wavelength_um;
    out.sca_um2 = wl2 * std::exp(-alpha) * factor / (2.0 * kPi * std::norm(n_host)) * sca;
    out.ext_um2 = wl2 / (2.0 * kPi) * (ext / (n_host * n_host)).real();
    out.abs_um2 = std::max(0.0, out.ext_um2 - out.sca_um2);  // below zero is rounding
    out.g = sca > 0.0 ? 2.0 * gsum / sca : 0.0;
    return out;
}

}  // namespace microscatter::mie
