#include "microscatter/bsdf/directions.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <string>

#include "microscatter/bsdf/klems.h"
#include "microscatter/core/error.h"
#include "microscatter/core/strings.h"

namespace microscatter::bsdf {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

std::string_view ModeName(Mode mode) {
    switch (mode) {
        case Mode::kGS:
            return "GS";
        case Mode::kGM:
            return "GM";
        case Mode::kWS:
            return "WS";
        case Mode::kWM:
            return "WM";
        case Mode::kAuto:
            return "auto";
    }
    return "?";
}

Mode ParseMode(std::string_view name) {
    const std::string lower = ToLower(name);
    for (Mode m : {Mode::kGS, Mode::kGM, Mode::kWS, Mode::kWM, Mode::kAuto}) {
        if (lower == ToLower(ModeName(m))) return m;
    }
    throw InvalidArgument(fmt::format(
        "unknown mode '{}': allowed GS (geometric, first interaction), GM (geometric, all "
        "interactions), WS, WM (wave optics), auto (the cheapest adequate one)",
        name));
}

std::string_view BoundaryName(Boundary boundary) {
    return boundary == Boundary::kPeriodic ? "periodic" : "open";
}

Boundary ParseBoundary(std::string_view name) {
    const std::string lower = ToLower(name);
    if (lower == "periodic") return Boundary::kPeriodic;
    if (lower == "open") return Boundary::kOpen;
    throw InvalidArgument(fmt::format("unknown boundary '{}': allowed periodic, open", name));
}

Direction IncidentDirection::ToDirection() const {
    const double theta = theta_deg * kPi / 180.0;
    const double phi = phi_deg * kPi / 180.0;
    const double s = std::sin(theta);
    return Direction{s * std::cos(phi), s * std::sin(phi),
                     from_below ? -std::cos(theta) : std::cos(theta)};
}

void IncidentDirection::Validate() const {
    if (!std::isfinite(theta_deg) || theta_deg < 0.0 || theta_deg >= 90.0) {
        throw InvalidArgument(fmt::format(
            "incident theta {} deg is outside [0, 90): light must arrive from one side of the "
            "patch (use --from-below for the lower side)",
            theta_deg));
    }
    if (!std::isfinite(phi_deg)) {
        throw InvalidArgument(fmt::format("incident phi {} deg is not finite", phi_deg));
    }
}

std::size_t OutgoingGrid::Bin(const Direction& d) const {
    int i = static_cast<int>(std::floor((d.x + 1.0) * 0.5 * width));
    int j = static_cast<int>(std::floor((1.0 - d.y) * 0.5 * height));
    i = std::clamp(i, 0, width - 1);
    j = std::clamp(j, 0, height - 1);
    const std::size_t hemisphere = d.z < 0.0 ? bins_per_hemisphere() : 0;
    return hemisphere + static_cast<std::size_t>(j) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(i);
}

Direction OutgoingGrid::Centre(std::size_t bin) const {
    const bool lower = bin >= bins_per_hemisphere();
    const std::size_t local = bin % bins_per_hemisphere();
    const auto i = static_cast<double>(local % static_cast<std::size_t>(width));
    const auto j = static_cast<double>(local / static_cast<std::size_t>(width));
    double x = -1.0 + (2.0 * i + 1.0) / width;
    double y = 1.0 - (2.0 * j + 1.0) / height;
    const double r2 = x * x + y * y;
    double z = 0.0;
    if (r2 >= 1.0) {
        const double r = std::sqrt(r2);
        x /= r;
        y /= r;
    } else {
        z = std::sqrt(1.0 - r2);
    }
    return Direction{x, y, lower ? -z : z};
}

bool OutgoingGrid::CentreInside(std::size_t bin) const {
    const std::size_t local = bin % bins_per_hemisphere();
    const auto i = static_cast<double>(local % static_cast<std::size_t>(width));
    const auto j = static_cast<double>(local / static_cast<std::size_t>(width));
    const double x = -1.0 + (2.0 * i + 1.0) / width;
    const double y = 1.0 - (2.0 * j + 1.0) / height;
    return x * x + y * y < 1.0;
}

void OutgoingGrid::Validate() const {
    if (width < 1 || height < 1 || width > 8192 || height > 8192) {
        throw InvalidArgument(fmt::format(
            "outgoing resolution {}x{} is outside 1..8192 bins per side", width, height));
    }
}

std::vector<IncidentDirection> IncidentGrid(int n_theta, int n_phi, bool from_below) {
    if (n_theta < 1 || n_phi < 1 || n_theta > 10000 || n_phi > 10000) {
        throw InvalidArgument(fmt::format(
            "incident grid {}x{} (theta x phi) is outside 1..10000 per axis", n_theta, n_phi));
    }
    std::vector<IncidentDirection> out;
    out.reserve(static_cast<std::size_t>(n_theta) * static_cast<std::size_t>(n_phi));
    for (int t = 0; t < n_theta; ++t) {
        for (int p = 0; p < n_phi; ++p) {
            out.push_back(
                IncidentDirection{(t + 0.5) * 90.0 / n_theta, p * 360.0 / n_phi, from_below});
        }
    }
    return out;
}

std::vector<IncidentDirection> KlemsBasis(std::string_view name, bool from_below) {
    const std::string lower = ToLower(name);
    if (lower.rfind("klems-", 0) != 0) {
        throw InvalidArgument(fmt::format(
            "unknown angle basis '{}': allowed klems-full (145 directions), klems-half (73), "
            "klems-quarter (41)",
            name));
    }
    const KlemsAngleBasis& basis = FindKlemsBasis(lower);
    std::vector<IncidentDirection> out;
    for (std::size_t p = 0; p < basis.size(); ++p) {
        out.push_back(IncidentDirection{basis.CentreTheta(p), basis.CentrePhi(p), from_below});
    }
    return out;
}

std::vector<double> ParseAngleList(std::string_view text, std::string_view field) {
    std::vector<double> out;
    std::size_t pos = 0;
    const std::string s(text);
    while (pos <= s.size()) {
        const std::size_t comma = s.find(',', pos);
        const std::string item =
            s.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
        char* end = nullptr;
        const double value = std::strtod(item.c_str(), &end);
        if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(value)) {
            throw InvalidArgument(fmt::format(
                "{}: '{}' is not a number (expected a comma-separated list such as 0,30,60)", field,
                item));
        }
        out.push_back(value);
        if (comma == std::string::npos) break;
        pos = comma + 1;
    }
    return out;
}

}  // namespace microscatter::bsdf
