// Calibration images and the cure-curve fit (calibrate.h).
#include "microscatter/dlp/calibrate.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include "microscatter/core/error.h"
#include "text.h"

namespace microscatter::dlp {

CalibrationKind ParseCalibrationKind(std::string_view text) {
    if (text == "gradient") return CalibrationKind::kGradient;
    if (text == "log-gradient") return CalibrationKind::kLogGradient;
    if (text == "checker") return CalibrationKind::kChecker;
    throw InvalidArgument(
        fmt::format("--pattern '{}': expected gradient, log-gradient or checker", text));
}

std::vector<std::uint8_t> CalibrationImage(CalibrationKind kind, const PrinterProfile& p,
                                           const CureCurve& curve, int band_px) {
    CheckPrinterProfile(p);
    CheckCureCurve(curve);
    if (band_px < 1) throw InvalidArgument(fmt::format("band width {} px must be >= 1", band_px));
    const int w = p.resolution_x, h = p.resolution_y;
    std::vector<std::uint8_t> image(static_cast<std::size_t>(w) * h, 0);
    if (kind != CalibrationKind::kChecker) {
        for (int i = 0; i < w; ++i) {
            const int level = (i / band_px) % 256;
            std::uint8_t v = static_cast<std::uint8_t>(level);
            if (kind == CalibrationKind::kLogGradient) {
                // Eq 2 of a linear height ramp: level/255 of the layer.
                v = static_cast<std::uint8_t>(
                    std::lround(255 * CureIntensity(curve, level / 255.0, p.layer_um)));
            }
            for (int j = 0; j < h; ++j) image[static_cast<std::size_t>(j) * w + i] = v;
        }
        return image;
    }
    const int cell = static_cast<int>(std::lround(1920.0 / p.pixel_pitch_um));
    if (6 * cell > w || 6 * cell > h) {
        throw InvalidArgument(fmt::format(
            "the checker calibration needs 6 × 1920 µm = {} pixels of {} µm each way; '{}' has "
            "{}×{}",
            6 * cell, p.pixel_pitch_um, p.name, w, h));
    }
    const int x0 = (w - 6 * cell) / 2, y0 = (h - 6 * cell) / 2;
    const int half = cell / 2;
    const int squares[4] = {2, 4, 8, 16};
    for (int r = 0; r < 36; ++r) {
        const auto value = static_cast<std::uint8_t>(std::lround(255.0 * (r + 1) / 36));
        const int cx = x0 + (r % 6) * cell, cy = y0 + (r / 6) * cell;
        for (int j = 0; j < cell; ++j) {
            for (int i = 0; i < cell; ++i) {
                const int s = squares[(j >= half ? 2 : 0) + (i >= half ? 1 : 0)];
                if (((i % half) / s + (j % half) / s) % 2 == 0) {
                    image[static_cast<std::size_t>(cy + j) * w + cx + i] = value;
                }
            }
        }
    }
    return image;
}

std::vector<CureSample> ReadCureSamples(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw IoError(fmt::format("cannot open '{}'", path));
    std::vector<CureSample> samples;
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
        ++line_no;
        const std::string_view text = detail::Trim(line);
        if (text.empty() || text.front() == '#') continue;
        const auto parts = detail::Split(text, ',');
        const auto i = parts.size() == 2 ? detail::ParseDouble(parts[0]) : std::nullopt;
        const auto z = parts.size() == 2 ? detail::ParseDouble(parts[1]) : std::nullopt;
        if (!i || !z) {
            if (samples.empty() && line_no == 1) continue;  // a header
            throw DataError(fmt::format("{}:{}: expected 'intensity,height_um', got '{}'", path,
                                        line_no, text));
        }
        if (!(*i >= 0 && *i <= 255 && std::isfinite(*z))) {
            throw DataError(
                fmt::format("{}:{}: intensity {} outside [0, 255] or height {} not "
                            "finite",
                            path, line_no, *i, *z));
        }
        samples.push_back({*i, *z});
    }
    bool bytes = false;
    for (const CureSample& s : samples) bytes = bytes || s.intensity > 1;
    if (bytes) {
        for (CureSample& s : samples) s.intensity /= 255;
    }
    return samples;
}

// C4 Eq 1 by Levenberg–Marquardt.
CureFit FitCureCurve(const std::vector<CureSample>& all) {
    std::vector<CureSample> s;
    std::set<double> distinct;
    for (const CureSample& x : all) {
        if (x.height_um > 0 && x.intensity > 0) {
            s.push_back(x);
            distinct.insert(x.intensity);
        }
    }
    if (s.size() < 4 || distinct.size() < 3) {
        throw InvalidArgument(fmt::format(
            "fit-cure: {} samples with a height > 0 at {} distinct intensities; Eq 1 has three "
            "parameters: at least 4 samples at 3 intensities are needed",
            s.size(), distinct.size()));
    }
    const double i_min = *distinct.begin();
    const auto n = static_cast<int>(s.size());
    auto cost = [&](const Eigen::Vector3d& q) {
        double c = 0;
        for (const CureSample& x : s) {
            const double r = q[0] + q[1] * std::log(x.intensity - q[2]) - x.height_um;
            c += r * r;
        }
        return c;
    };
    auto linear_start = [&](double gamma) {
        Eigen::MatrixXd a(n, 2);
        Eigen::VectorXd b(n);
        for (int k = 0; k < n; ++k) {
            a(k, 0) = 1;
            a(k, 1) = std::log(s[k].intensity - gamma);
            b[k] = s[k].height_um;
        }
        const Eigen::Vector2d ab = a.colPivHouseholderQr().solve(b);
        return Eigen::Vector3d(ab[0], ab[1], gamma);
    };
    Eigen::Vector3d q = linear_start(std::min(-0.01, i_min - 0.01));
    double c = cost(q), lambda = 1e-3;
    CureFit fit;
    Eigen::Matrix3d jtj;
    for (int iter = 0; iter < 200; ++iter) {
        fit.iterations = iter + 1;
        jtj.setZero();
        Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
        for (const CureSample& x : s) {
            const double d = x.intensity - q[2];
            const Eigen::Vector3d j(1.0, std::log(d), -q[1] / d);
            const double r = q[0] + q[1] * std::log(d) - x.height_um;
            jtj += j * j.transpose();
            jtr += j * r;
        }
        bool improved = false;
        for (int tries = 0; tries < 30 && !improved; ++tries) {
            Eigen::Matrix3d damped = jtj;
            damped.diagonal() *= 1 + lambda;
            const Eigen::Vector3d step = damped.ldlt().solve(-jtr);
            const Eigen::Vector3d next = q + step;
            if (next[2] < i_min && std::isfinite(cost(next)) && cost(next) < c) {
                const double gain = c - cost(next);
                q = next;
                c = cost(next);
                lambda = std::max(lambda / 10, 1e-12);
                improved = true;
                if (gain < 1e-14 * (1 + c)) iter = 1 << 20;  // converged
            } else {
                lambda *= 10;
            }
        }
        if (!improved) break;
    }
    jtj.setZero();  // at the solution, for the covariance
    for (const CureSample& x : s) {
        const double d = x.intensity - q[2];
        const Eigen::Vector3d j(1.0, std::log(d), -q[1] / d);
        jtj += j * j.transpose();
    }
    fit.curve = {q[0], q[1], q[2]};
    fit.samples_used = n;
    const int dof = n - 3;
    const double variance = dof > 0 ? c / dof : 0.0;
    fit.rms_residual_um = std::sqrt(c / n);
    const Eigen::Matrix3d cov = jtj.inverse() * variance;
    fit.alpha_se_um = std::sqrt(std::max(0.0, cov(0, 0)));
    fit.beta_se_um = std::sqrt(std::max(0.0, cov(1, 1)));
    fit.gamma_se = std::sqrt(std::max(0.0, cov(2, 2)));
    return fit;
}

}  // namespace microscatter::dlp
