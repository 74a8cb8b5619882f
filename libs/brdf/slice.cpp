#include "microscatter/brdf/slice.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <random>
#include <sstream>

#include "microscatter/brdf/model.h"
#include "microscatter/core/error.h"

namespace microscatter::brdf {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

}  // namespace

Vec3 SliceGrid::Centre(std::size_t bin) const {
    const int i = static_cast<int>(bin % static_cast<std::size_t>(width));
    const int j = static_cast<int>(bin / static_cast<std::size_t>(width));
    double x = CentreX(i), y = CentreY(j);
    const double r2 = x * x + y * y;
    if (r2 >= 1.0) {
        const double r = std::sqrt(r2);
        return {x / r, y / r, 0.0};
    }
    return {x, y, std::sqrt(1.0 - r2)};
}

bool SliceGrid::CentreInside(std::size_t bin) const {
    const int i = static_cast<int>(bin % static_cast<std::size_t>(width));
    const int j = static_cast<int>(bin / static_cast<std::size_t>(width));
    const double x = CentreX(i), y = CentreY(j);
    return x * x + y * y < 1.0;
}

void SliceGrid::Validate() const {
    if (width < 1 || height < 1 || width > 8192 || height > 8192) {
        throw InvalidArgument(
            fmt::format("slice resolution {}x{} is outside 1..8192 bins per side", width, height));
    }
}

void ValidateSliceSpec(const SliceSpec& spec) {
    if (!std::isfinite(spec.theta_i_deg) || spec.theta_i_deg < 0.0 || spec.theta_i_deg >= 90.0) {
        throw InvalidArgument(
            fmt::format("theta_i = {} deg is outside the allowed range [0, 90)", spec.theta_i_deg));
    }
    if (!std::isfinite(spec.phi_i_deg)) {
        throw InvalidArgument(fmt::format("phi_i = {} deg is not finite", spec.phi_i_deg));
    }
    if (!std::isfinite(spec.phi_s_deg)) {
        throw InvalidArgument(fmt::format("phi_s = {} deg is not finite", spec.phi_s_deg));
    }
    if (!std::isfinite(spec.wavelength_nm) || spec.wavelength_nm <= 0.0) {
        throw InvalidArgument(fmt::format(
            "wavelength = {} nm is outside the allowed range (0, inf)", spec.wavelength_nm));
    }
    if (spec.supersample < 1 || spec.supersample > 256) {
        throw InvalidArgument(fmt::format("supersample = {} is outside the allowed range [1, 256]",
                                          spec.supersample));
    }
}

std::vector<double> EvaluateSlice(const Brdf& brdf, const SliceSpec& spec, const SliceGrid& grid) {
    grid.Validate();
    ValidateSliceSpec(spec);
    const double theta = spec.theta_i_deg * kPi / 180.0, phi = spec.phi_i_deg * kPi / 180.0;
    const Vec3 wi_world{std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                        std::cos(theta)};
    const Vec3 wi = WorldToLocal(wi_world, spec.phi_s_deg);
    const int n = spec.supersample;
    const double dx = 2.0 / grid.width, dy = 2.0 / grid.height;
    // The rotation is linear: rotate the bin's corner and the sub-cell steps once.
    const double c = std::cos(spec.phi_s_deg * kPi / 180.0);
    const double s = std::sin(spec.phi_s_deg * kPi / 180.0);
    std::vector<double> out(grid.bin_count(), 0.0);
    for (int j = 0; j < grid.height; ++j) {
        const double y_top = 1.0 - j * dy;
        for (int i = 0; i < grid.width; ++i) {
            const double x_left = -1.0 + i * dx;
            double sum = 0.0;
            for (int b = 0; b < n; ++b) {
                const double y = y_top - (b + 0.5) * dy / n;
                for (int a = 0; a < n; ++a) {
                    const double x = x_left + (a + 0.5) * dx / n;
                    const double r2 = x * x + y * y;
                    if (r2 >= 1.0) continue;
                    const Vec3 wo{c * x + s * y, -s * x + c * y, std::sqrt(1.0 - r2)};
                    sum += brdf.Eval(wi, wo, spec.wavelength_nm);
                }
            }
            out[static_cast<std::size_t>(j) * static_cast<std::size_t>(grid.width) +
                static_cast<std::size_t>(i)] = sum / (double(n) * double(n));
        }
    }
    return out;
}

std::vector<double> SampleSlice(const Brdf& brdf, const SliceSpec& spec, const SliceGrid& grid,
                                std::uint64_t samples, std::uint64_t seed,
                                std::vector<double>* standard_error) {
    grid.Validate();
    ValidateSliceSpec(spec);
    if (samples < 1 || samples > 10'000'000'000ull) {
        throw InvalidArgument(
            fmt::format("samples = {} is outside the allowed range [1, 1e10]", samples));
    }
    const double theta = spec.theta_i_deg * kPi / 180.0, phi = spec.phi_i_deg * kPi / 180.0;
    const Vec3 wi = WorldToLocal(
        {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)},
        spec.phi_s_deg);
    std::vector<double> sum(grid.bin_count(), 0.0), sum2(grid.bin_count(), 0.0);
    std::mt19937_64 rng(seed);
    // 53 random bits: a double in [0, 1), never 1.
    auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
    for (std::uint64_t n = 0; n < samples; ++n) {
        const std::array<double, 3> u{uniform(), uniform(), uniform()};
        const auto s = brdf.Sample(wi, u, spec.wavelength_nm);
        if (!s || !(s->weight > 0.0) || !std::isfinite(s->weight)) continue;
        const Vec3 wo = LocalToWorld(s->wo, spec.phi_s_deg);
        int i = static_cast<int>(std::floor((wo.x + 1.0) * 0.5 * grid.width));
        int j = static_cast<int>(std::floor((1.0 - wo.y) * 0.5 * grid.height));
        i = std::clamp(i, 0, grid.width - 1);
        j = std::clamp(j, 0, grid.height - 1);
        const std::size_t bin = static_cast<std::size_t>(j) * static_cast<std::size_t>(grid.width) +
                                static_cast<std::size_t>(i);
        sum[bin] += s->weight;
        sum2[bin] += s->weight * s->weight;
    }
    const double n = static_cast<double>(samples);
    const double scale = 1.0 / grid.projected_solid_angle();
    std::vector<double> out(grid.bin_count());
    if (standard_error != nullptr) standard_error->assign(grid.bin_count(), 0.0);
    for (std::size_t k = 0; k < out.size(); ++k) {
        const double mean = sum[k] / n;
        out[k] = scale * mean;
        if (standard_error != nullptr && samples > 1) {
            const double var = std::max(0.0, sum2[k] / n - mean * mean) / (n - 1.0);
            (*standard_error)[k] = scale * std::sqrt(var);
        }
    }
    return out;
}

SliceComparison CompareSlices(const SliceData& a, const SliceData& b) {
    if (a.grid.width != b.grid.width || a.grid.height != b.grid.height) {
        throw DataError(fmt::format(
            "{} has {}x{} bins, {} has {}x{}: slices compare only on the "
            "same grid",
            a.source, a.grid.width, a.grid.height, b.source, b.grid.width, b.grid.height));
    }
    const std::size_t n = a.grid.bin_count();
    for (const SliceData* d : {&a, &b}) {
        if (d->values.size() != n) {
            throw DataError(fmt::format("{}: {} values for a {}x{} grid", d->source,
                                        d->values.size(), d->grid.width, d->grid.height));
        }
        for (std::size_t k = 0; k < n; ++k) {
            if (!std::isfinite(d->values[k])) {
                throw DataError(fmt::format("{}: bin {} is not finite", d->source, k));
            }
        }
    }
    SliceComparison r;
    double l1 = 0.0, norm_b = 0.0, sq = 0.0, sq_b = 0.0, sigma = 0.0;
    std::size_t inside = 0, peak_a = 0, peak_b = 0;
    const bool have_error = b.standard_error.size() == n;
    for (std::size_t k = 0; k < n; ++k) {
        const double va = a.values[k], vb = b.values[k];
        l1 += std::abs(va - vb);
        norm_b += std::abs(vb);
        r.energy_a += va;
        r.energy_b += vb;
        if (have_error) sigma += b.standard_error[k];
        if (a.grid.CentreInside(k)) {
            sq += (va - vb) * (va - vb);
            sq_b += vb * vb;
            ++inside;
        }
        if (va > a.values[peak_a]) peak_a = k;
        if (vb > b.values[peak_b]) peak_b = k;
    }
    const double omega = a.grid.projected_solid_angle();
    r.energy_a *= omega;
    r.energy_b *= omega;
    r.energy_difference = r.energy_a - r.energy_b;
    r.relative_energy_difference = r.energy_b > 0.0 ? r.energy_difference / r.energy_b : 0.0;
    r.relative_l1 = norm_b > 0.0 ? l1 / norm_b : 0.0;
    r.rms = inside > 0 ? std::sqrt(sq / double(inside)) : 0.0;
    r.relative_rms = sq_b > 0.0 ? std::sqrt(sq / sq_b) : 0.0;
    r.noise_l1 = norm_b > 0.0 ? std::sqrt(2.0 / kPi) * sigma / norm_b : 0.0;
    r.peak_a = a.values[peak_a];
    r.peak_b = b.values[peak_b];
    r.peak_direction_a = a.grid.Centre(peak_a);
    r.peak_direction_b = a.grid.Centre(peak_b);
    const double cos_shift = std::clamp(Dot(r.peak_direction_a, r.peak_direction_b), -1.0, 1.0);
    r.peak_shift_deg = std::acos(cos_shift) * 180.0 / kPi;
    return r;
}

std::string SliceToCsv(const std::vector<double>& values, const SliceGrid& grid,
                       const std::string& description) {
    grid.Validate();
    if (values.size() != grid.bin_count()) {
        throw InvalidArgument(fmt::format("SliceToCsv: {} values for a {}x{} grid", values.size(),
                                          grid.width, grid.height));
    }
    std::string out = fmt::format("# microscatter brdf slice, grid {}x{}, {}\n", grid.width,
                                  grid.height, description);
    out += "bin,i,j,x,y,z,theta_o_deg,phi_o_deg,inside,f_per_sr\n";
    for (std::size_t k = 0; k < values.size(); ++k) {
        const Vec3 d = grid.Centre(k);
        const double theta = std::acos(std::clamp(d.z, -1.0, 1.0)) * 180.0 / kPi;
        double phi = std::atan2(d.y, d.x) * 180.0 / kPi;
        if (phi < 0.0) phi += 360.0;
        out += fmt::format("{},{},{},{:.9g},{:.9g},{:.9g},{:.6f},{:.6f},{},{:.9g}\n", k,
                           k % static_cast<std::size_t>(grid.width),
                           k / static_cast<std::size_t>(grid.width), d.x, d.y, d.z, theta, phi,
                           grid.CentreInside(k) ? 1 : 0, values[k]);
    }
    return out;
}

SliceData ParseSliceCsv(const std::string& text, const std::string& source) {
    std::istringstream in(text);
    std::string line;
    int line_no = 0;
    SliceData d;
    d.source = source;
    auto fail = [&](const std::string& what) {
        throw DataError(fmt::format("{}:{}: {}", source, line_no, what));
    };
    ++line_no;
    if (!std::getline(in, line) || line.rfind("# microscatter brdf slice, grid ", 0) != 0) {
        fail("not a brdf slice CSV (expected '# microscatter brdf slice, grid WxH, ...')");
    }
    const char* p = line.c_str() + std::string("# microscatter brdf slice, grid ").size();
    char* end = nullptr;
    const long w = std::strtol(p, &end, 10);
    if (end == p || *end != 'x') fail("grid is not WxH");
    p = end + 1;
    const long h = std::strtol(p, &end, 10);
    if (end == p || w < 1 || h < 1 || w > 8192 || h > 8192) fail("grid is not WxH in 1..8192");
    d.grid = SliceGrid{static_cast<int>(w), static_cast<int>(h)};
    ++line_no;
    if (!std::getline(in, line) || line.rfind("bin,", 0) != 0) fail("missing the header line");
    d.values.assign(d.grid.bin_count(), 0.0);
    std::vector<bool> seen(d.grid.bin_count(), false);
    std::size_t rows = 0;
    while (std::getline(in, line)) {
        ++line_no;
        if (line.empty()) continue;
        const char* q = line.c_str();
        const unsigned long long bin = std::strtoull(q, &end, 10);
        if (end == q || *end != ',') fail("the bin index is not a number");
        if (bin >= d.grid.bin_count()) fail(fmt::format("bin {} is outside the grid", bin));
        const std::size_t comma = line.rfind(',');
        const char* v = line.c_str() + comma + 1;
        const double value = std::strtod(v, &end);
        if (end == v || *end != '\0' || !std::isfinite(value)) fail("f_per_sr is not a number");
        if (seen[bin]) fail(fmt::format("bin {} appears twice", bin));
        seen[bin] = true;
        d.values[bin] = value;
        ++rows;
    }
    if (rows != d.grid.bin_count()) {
        throw DataError(fmt::format("{}: {} rows for a {}x{} grid (expected {})", source, rows, w,
                                    h, d.grid.bin_count()));
    }
    return d;
}

}  // namespace microscatter::brdf
