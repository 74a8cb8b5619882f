#include "microscatter/bsdf/material.h"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <string>

#include "microscatter/core/error.h"
#include "microscatter/core/strings.h"

namespace microscatter::bsdf {
namespace {

bool ParseDouble(const std::string& text, double& value) {
    char* end = nullptr;
    value = std::strtod(text.c_str(), &end);
    return !text.empty() && end != text.c_str() && *end == '\0' && std::isfinite(value);
}

// "1.2+7.1i" or "1.2-0i" → ConstantIor; nullptr when `text` is not of that form.
std::shared_ptr<const spectral::IorModel> ParseComplexIndex(const std::string& text,
                                                            std::string_view spec) {
    if (text.empty() || (text.back() != 'i' && text.back() != 'j')) return nullptr;
    const std::string body = text.substr(0, text.size() - 1);
    const std::size_t sign = body.find_first_of("+-", 1);
    if (sign == std::string::npos) return nullptr;
    double n = 0.0, k = 0.0;
    if (!ParseDouble(body.substr(0, sign), n) || !ParseDouble(body.substr(sign), k)) {
        throw InvalidArgument(fmt::format(
            "material '{}': '{}' is not a complex index n+ki (e.g. 1.2+7.1i)", spec, text));
    }
    if (n <= 0.0 || k < 0.0) {
        throw InvalidArgument(fmt::format(
            "material '{}': index {}{:+}i needs n > 0 and k >= 0 (k > 0 absorbs)", spec, n, k));
    }
    return std::make_shared<spectral::ConstantIor>(n, k);
}

std::shared_ptr<const spectral::IorModel> ParseIndex(const std::string& text, std::string_view spec,
                                                     std::string_view part) {
    if (text.empty()) {
        throw InvalidArgument(fmt::format("material '{}': the {} index is missing", spec, part));
    }
    if (auto complex = ParseComplexIndex(text, spec)) return complex;
    double n = 0.0;
    if (ParseDouble(text, n) && n <= 0.0) {
        throw InvalidArgument(fmt::format("material '{}': {} index {} must be > 0", spec, part, n));
    }
    try {
        return std::shared_ptr<const spectral::IorModel>(spectral::ParseIorSpec(text));
    } catch (const InvalidArgument& e) {
        throw InvalidArgument(fmt::format("material '{}' ({} index): {}", spec, part, e.what()));
    }
}

}  // namespace

Material Material::Parse(std::string_view spec_view) {
    const std::string spec(spec_view);
    const std::size_t colon = spec.find(':');
    const std::string kind = ToLower(spec.substr(0, colon));
    std::string rest = colon == std::string::npos ? std::string() : spec.substr(colon + 1);
    std::shared_ptr<const spectral::IorModel> outside;
    const std::size_t at = rest.rfind('@');
    if (at != std::string::npos) {
        outside = ParseIndex(rest.substr(at + 1), spec, "outside");
        rest = rest.substr(0, at);
    }
    Material m;
    if (kind == "dielectric") {
        m = Dielectric(ParseIndex(rest, spec, "inside"), outside);
    } else if (kind == "conductor") {
        m = Conductor(ParseIndex(rest, spec, "inside"), outside);
    } else if (kind == "mirror") {
        double r = 0.0;
        if (!ParseDouble(rest, r) || r < 0.0 || r > 1.0) {
            throw InvalidArgument(fmt::format(
                "material '{}': mirror reflectance '{}' must be a number in [0, 1]", spec, rest));
        }
        if (outside) {
            throw InvalidArgument(fmt::format(
                "material '{}': a mirror has a fixed reflectance; an outside index (@) does not "
                "apply",
                spec));
        }
        m = Mirror(r);
    } else {
        throw InvalidArgument(fmt::format(
            "unknown material '{}': allowed dielectric:N (e.g. dielectric:1.5, dielectric:bk7), "
            "conductor:N+Ki (e.g. conductor:1.2+7.1i, conductor:gold), mirror:R (R in [0, 1]), "
            "each optionally followed by @N for the outside medium",
            spec));
    }
    m.spec_ = spec;
    return m;
}

Material Material::Dielectric(std::shared_ptr<const spectral::IorModel> inside,
                              std::shared_ptr<const spectral::IorModel> outside) {
    if (!inside) throw InvalidArgument("dielectric material: no index given");
    if (!inside->real_valued()) {
        throw InvalidArgument(fmt::format(
            "dielectric material: index '{}' absorbs (k > 0); use conductor: for an absorbing "
            "material",
            inside->name()));
    }
    Material m;
    m.kind_ = MaterialKind::kDielectric;
    m.inside_ = std::move(inside);
    m.outside_ = outside ? std::move(outside) : std::make_shared<spectral::ConstantIor>(1.0);
    if (!m.outside_->real_valued()) {
        throw InvalidArgument("material: the outside medium must not absorb (k = 0)");
    }
    m.spec_ = "dielectric:" + m.inside_->name();
    return m;
}

Material Material::Conductor(std::shared_ptr<const spectral::IorModel> inside,
                             std::shared_ptr<const spectral::IorModel> outside) {
    if (!inside) throw InvalidArgument("conductor material: no index given");
    Material m;
    m.kind_ = MaterialKind::kConductor;
    m.inside_ = std::move(inside);
    m.outside_ = outside ? std::move(outside) : std::make_shared<spectral::ConstantIor>(1.0);
    if (!m.outside_->real_valued()) {
        throw InvalidArgument("material: the outside medium must not absorb (k = 0)");
    }
    m.spec_ = "conductor:" + m.inside_->name();
    return m;
}

Material Material::Mirror(double reflectance) {
    if (!(reflectance >= 0.0 && reflectance <= 1.0)) {
        throw InvalidArgument(fmt::format("mirror reflectance {} is outside [0, 1]", reflectance));
    }
    Material m;
    m.kind_ = MaterialKind::kMirror;
    m.mirror_reflectance_ = reflectance;
    m.spec_ = fmt::format("mirror:{}", reflectance);
    return m;
}

bool Material::wavelength_independent() const {
    if (kind_ == MaterialKind::kMirror) return true;
    return inside_->wavelength_independent() && outside_->wavelength_independent();
}

std::complex<double> Material::InsideIndex(double wavelength_nm) const {
    if (!inside_) return {1.0, 0.0};
    return inside_->Evaluate(wavelength_nm);
}

double Material::OutsideIndex(double wavelength_nm) const {
    if (!outside_) return 1.0;
    return outside_->RealIndex(wavelength_nm);
}

void Material::CheckWavelengths(double min_nm, double max_nm) const {
    for (const auto* model : {inside_.get(), outside_.get()}) {
        if (model == nullptr || model->extrapolation_allowed()) continue;
        if (!model->InDomain(min_nm) || !model->InDomain(max_nm)) {
            throw InvalidArgument(fmt::format(
                "material '{}': index '{}' is defined over [{}, {}] nm, but the wavelengths span "
                "[{}, {}] nm",
                spec_, model->name(), model->min_nm(), model->max_nm(), min_nm, max_nm));
        }
    }
}

std::string Material::Describe() const {
    switch (kind_) {
        case MaterialKind::kMirror:
            return fmt::format("mirror with constant reflectance {}", mirror_reflectance_);
        case MaterialKind::kDielectric:
            return fmt::format("dielectric {} in {}", inside_->name(), outside_->name());
        case MaterialKind::kConductor:
            return fmt::format("conductor {} in {}", inside_->name(), outside_->name());
    }
    return "?";
}

}  // namespace microscatter::bsdf
