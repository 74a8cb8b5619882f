#include "displaced.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace microscatter::bsdf {
namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

DisplacedEval::DisplacedEval(const TabulatedBsdf& bsdf, bool from_below)
    : bsdf_(bsdf), from_below_(from_below) {
    for (const IncidentDirection& d : bsdf.table().incident) {
        if (d.from_below == from_below) thetas_.push_back(d.theta_deg);
    }
    std::sort(thetas_.begin(), thetas_.end());
    thetas_.erase(std::unique(thetas_.begin(), thetas_.end()), thetas_.end());
}

double DisplacedEval::operator()(const Direction& wi, const Direction& wo,
                                 double wavelength_nm) const {
    if (thetas_.empty()) return 0.0;
    if ((wo.z < 0.0) != (wi.z < 0.0)) return bsdf_.Eval(wi, wo, wavelength_nm);
    const double theta = std::acos(std::clamp(std::abs(wi.z), 0.0, 1.0)) * 180.0 / kPi;
    const double phi = std::atan2(wi.y, wi.x);
    std::size_t hi =
        std::size_t(std::lower_bound(thetas_.begin(), thetas_.end(), theta) - thetas_.begin());
    std::size_t lo = hi == 0 ? 0 : hi - 1;
    if (hi >= thetas_.size()) hi = lo = thetas_.size() - 1;
    const double span = thetas_[hi] - thetas_[lo];
    const double t = span > 0.0 ? std::clamp((theta - thetas_[lo]) / span, 0.0, 1.0) : 0.0;
    const double side = from_below_ ? -1.0 : 1.0;
    double value = 0.0;
    for (const auto& [k, weight] : {std::pair{lo, 1.0 - t}, std::pair{hi, t}}) {
        if (weight == 0.0) continue;
        const double tk = thetas_[k] * kPi / 180.0;
        const Direction wk{std::sin(tk) * std::cos(phi), std::sin(tk) * std::sin(phi),
                           side * std::cos(tk)};
        const double x = wo.x + (wi.x - wk.x), y = wo.y + (wi.y - wk.y);
        const double z2 = 1.0 - x * x - y * y;
        if (z2 <= 0.0) continue;
        value += weight * bsdf_.Eval(wk, {x, y, std::copysign(std::sqrt(z2), wo.z)}, wavelength_nm);
    }
    return value;
}

}  // namespace microscatter::bsdf
