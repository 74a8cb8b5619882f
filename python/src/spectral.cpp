// microscatter.spectral: refractive-index models, Fresnel equations and
// colour (spectral/ior.h, fresnel.h, colour.h). Vectorised over numpy arrays;
// each element is one call of the library function.
#include <pybind11/complex.h>
#include <pybind11/stl.h>

#include "arrays.h"
#include "bindings.h"
#include "microscatter/spectral/colour.h"
#include "microscatter/spectral/fresnel.h"
#include "microscatter/spectral/ior.h"
#include "microscatter/spectral/spectrum.h"

namespace microscatter::python {

namespace sp = microscatter::spectral;

namespace {

py::array_t<std::complex<double>> EvaluateIor(const sp::IorModel& model, py::handle wavelength_nm) {
    const DoubleArray wl = RealArray(wavelength_nm, "wavelength_nm");
    py::array_t<std::complex<double>> out(
        std::vector<py::ssize_t>(wl.shape(), wl.shape() + wl.ndim()));
    auto* o = out.mutable_data();
    for (py::ssize_t i = 0; i < wl.size(); ++i) o[i] = model.Evaluate(wl.data()[i]);
    return out;
}

// The arguments of a Fresnel function broadcast together.
struct FresnelArgs {
    DoubleArray cos_i;
    ComplexArray n1, n2;
    std::vector<py::ssize_t> shape;
};
FresnelArgs BroadcastFresnel(py::handle cos_i, py::handle n1, py::handle n2) {
    FresnelArgs a;
    a.cos_i = RealArray(cos_i, "cos_i");
    a.n1 = ComplexArrayOf(n1, "n1");
    a.n2 = ComplexArrayOf(n2, "n2");
    a.shape = BroadcastShape({a.cos_i, a.n1, a.n2}, "cos_i, n1, n2");
    a.cos_i = BroadcastTo(a.cos_i, a.shape);
    a.n1 = BroadcastTo(a.n1, a.shape);
    a.n2 = BroadcastTo(a.n2, a.shape);
    return a;
}

sp::SampledSpectrum SpectrumOf(py::handle wavelengths_nm, py::handle values) {
    return sp::SampledSpectrum(RealVector(wavelengths_nm, "wavelengths_nm"),
                               RealVector(values, "values"));
}

py::array_t<double> Triple(double a, double b, double c) {
    py::array_t<double> out(3);
    auto* o = out.mutable_data();
    o[0] = a;
    o[1] = b;
    o[2] = c;
    return out;
}

}  // namespace

void BindSpectral(py::module_& m) {
    py::class_<sp::IorModel, std::shared_ptr<sp::IorModel>>(m, "Ior", R"doc(
A refractive-index model n + ik of the vacuum wavelength (k >= 0 absorbs).

Every model has a domain [min_nm, max_nm]; evaluating outside it raises
ValueError unless `extrapolation_allowed` is set. Make one with `ior(spec)`,
`constant`, `cauchy`, `sellmeier`, `tabulated` or `water`.)doc")
        .def("__call__", &EvaluateIor, py::arg("wavelength_nm"),
             "n + ik (complex128, the shape of wavelength_nm) at vacuum wavelengths in nm.")
        .def_property_readonly("name", &sp::IorModel::name, "The model and its source.")
        .def_property_readonly("min_nm", &sp::IorModel::min_nm, "Start of the domain (nm).")
        .def_property_readonly("max_nm", &sp::IorModel::max_nm, "End of the domain (nm).")
        .def("in_domain", &sp::IorModel::InDomain, py::arg("wavelength_nm"))
        .def_property_readonly("wavelength_independent", &sp::IorModel::wavelength_independent)
        .def_property_readonly("real_valued", &sp::IorModel::real_valued)
        .def_property("extrapolation_allowed", &sp::IorModel::extrapolation_allowed,
                      &sp::IorModel::set_extrapolation_allowed,
                      "Evaluate outside the domain (formulas as they stand, tables' end values).")
        .def("__repr__", [](const sp::IorModel& model) { return "<Ior " + model.name() + ">"; });

    m.def(
        "ior",
        [](const std::string& spec, bool extrapolate) -> std::shared_ptr<sp::IorModel> {
            sp::IorParseOptions options;
            options.allow_extrapolation = extrapolate;
            return sp::ParseIorSpec(spec, options);
        },
        py::arg("spec"), py::arg("extrapolate") = false, R"doc(
A model from a spec string (as the CLIs' --ior / --index; case-insensitive):
  "1.5" or "constant:1.5"        real constant n
  "constant:0.2,3.1"             constant n,k
  "cauchy:A,B[,C]"               Cauchy (B in µm², C in µm⁴), visible domain
  "sellmeier:B1,B2,B3,C1,C2,C3"  Sellmeier (C in µm²), visible domain
  "table:FILE"                   CSV wavelength_nm,n[,k]
  "water" or "water:T[,S]"       Quan & Fry 1995 (°C, ‰), 400-700 nm
  presets: bk7, vacuum, air, oil, milk-fat, casein, gold, silver, copper,
  aluminium. ValueError naming the field for a malformed spec.)doc");
    m.def("ior_names", &sp::IorSpecNames, "The names `ior` accepts before ':'.");
    m.def(
        "constant",
        [](double n, double k) -> std::shared_ptr<sp::IorModel> {
            return std::make_shared<sp::ConstantIor>(n, k);
        },
        py::arg("n"), py::arg("k") = 0.0, "Constant n + ik (n > 0, k >= 0).");
    m.def(
        "cauchy",
        [](double a, double b_um2, double c_um4, double min_nm,
           double max_nm) -> std::shared_ptr<sp::IorModel> {
            return std::make_shared<sp::CauchyIor>(a, b_um2, c_um4, min_nm, max_nm);
        },
        py::arg("a"), py::arg("b_um2"), py::arg("c_um4") = 0.0, py::arg("min_nm") = 380.0,
        py::arg("max_nm") = 780.0, "Cauchy n = A + B/λ² + C/λ⁴ with λ in µm.");
    m.def(
        "sellmeier",
        [](std::array<double, 3> b, std::array<double, 3> c_um2, double min_nm,
           double max_nm) -> std::shared_ptr<sp::IorModel> {
            return std::make_shared<sp::SellmeierIor>(b, c_um2, min_nm, max_nm);
        },
        py::arg("b"), py::arg("c_um2"), py::arg("min_nm") = 380.0, py::arg("max_nm") = 780.0,
        "Sellmeier (Schott form) n² = 1 + Σ B_i λ²/(λ² − C_i), λ in µm, C in µm².");
    m.def(
        "tabulated",
        [](py::handle wavelengths_nm, py::handle n, py::handle k,
           const std::string& name) -> std::shared_ptr<sp::IorModel> {
            return std::make_shared<sp::TabulatedIor>(
                RealVector(wavelengths_nm, "wavelengths_nm"), RealVector(n, "n"),
                k.is_none() ? std::vector<double>{} : RealVector(k, "k"), name);
        },
        py::arg("wavelengths_nm"), py::arg("n"), py::arg("k") = py::none(),
        py::arg("name") = "table",
        "n (and k) at strictly increasing wavelengths (nm), linear in between.");
    m.def(
        "water",
        [](double temperature_c, double salinity_permille) -> std::shared_ptr<sp::IorModel> {
            return std::make_shared<sp::WaterIor>(temperature_c, salinity_permille);
        },
        py::arg("temperature_c") = 20.0, py::arg("salinity_permille") = 0.0,
        "Water after Quan & Fry (1995), 400-700 nm, 0-30 °C, 0-35 ‰.");

    m.def(
        "fresnel_amplitudes",
        [](py::handle cos_i, py::handle n1, py::handle n2) {
            const FresnelArgs a = BroadcastFresnel(cos_i, n1, n2);
            ComplexArray rs(a.shape), rp(a.shape), ts(a.shape), tp(a.shape), ct(a.shape);
            for (py::ssize_t i = 0; i < a.cos_i.size(); ++i) {
                const auto f =
                    sp::FresnelAmplitude(a.cos_i.data()[i], a.n1.data()[i], a.n2.data()[i]);
                rs.mutable_data()[i] = f.r_s;
                rp.mutable_data()[i] = f.r_p;
                ts.mutable_data()[i] = f.t_s;
                tp.mutable_data()[i] = f.t_p;
                ct.mutable_data()[i] = f.cos_t;
            }
            py::dict d;
            d["r_s"] = rs;
            d["r_p"] = rp;
            d["t_s"] = ts;
            d["t_p"] = tp;
            d["cos_t"] = ct;
            return d;
        },
        py::arg("cos_i"), py::arg("n1"), py::arg("n2"), R"doc(
Complex Fresnel amplitude ratios (Hecht §4.6.2), broadcast over the arguments.

cos_i in [0, 1]; n1 (incident side) and n2 are n + ik with k >= 0.
Returns a dict of complex arrays: r_s, r_p, t_s, t_p, cos_t.)doc");
    m.def(
        "fresnel_power",
        [](py::handle cos_i, py::handle n1, py::handle n2) {
            const FresnelArgs a = BroadcastFresnel(cos_i, n1, n2);
            DoubleArray rs(a.shape), rp(a.shape), ts(a.shape), tp(a.shape), r(a.shape), t(a.shape);
            for (py::ssize_t i = 0; i < a.cos_i.size(); ++i) {
                const auto f = sp::FresnelReflectanceTransmittance(a.cos_i.data()[i],
                                                                   a.n1.data()[i], a.n2.data()[i]);
                rs.mutable_data()[i] = f.reflectance_s;
                rp.mutable_data()[i] = f.reflectance_p;
                ts.mutable_data()[i] = f.transmittance_s;
                tp.mutable_data()[i] = f.transmittance_p;
                r.mutable_data()[i] = f.Reflectance();
                t.mutable_data()[i] = f.Transmittance();
            }
            py::dict d;
            d["reflectance_s"] = rs;
            d["reflectance_p"] = rp;
            d["transmittance_s"] = ts;
            d["transmittance_p"] = tp;
            d["reflectance"] = r;
            d["transmittance"] = t;
            return d;
        },
        py::arg("cos_i"), py::arg("n1"), py::arg("n2"), R"doc(
Fresnel power reflectance and transmittance (Born & Wolf §1.5.3).

Returns a dict of float arrays: reflectance_s, reflectance_p, transmittance_s,
transmittance_p, and the unpolarised means reflectance, transmittance.)doc");
    m.def(
        "fresnel_dielectric",
        [](py::handle cos_i, double eta) {
            const DoubleArray c = RealArray(cos_i, "cos_i");
            DoubleArray out(std::vector<py::ssize_t>(c.shape(), c.shape() + c.ndim()));
            for (py::ssize_t i = 0; i < c.size(); ++i) {
                out.mutable_data()[i] = sp::FresnelDielectric(c.data()[i], eta);
            }
            return out;
        },
        py::arg("cos_i"), py::arg("eta"),
        "Unpolarised dielectric reflectance for a signed cos_i and eta = n_t / n_i (path "
        "tracing's fast path: cos_i < 0 inverts eta).");

    m.def(
        "spectrum_to_xyz",
        [](py::handle wavelengths_nm, py::handle values, const std::string& illuminant,
           const std::string& observer) {
            const sp::Xyz xyz =
                sp::SpectrumToXyz(SpectrumOf(wavelengths_nm, values),
                                  sp::ParseIlluminant(illuminant), sp::ParseObserver(observer));
            return Triple(xyz.x, xyz.y, xyz.z);
        },
        py::arg("wavelengths_nm"), py::arg("values"), py::arg("illuminant") = "D65",
        py::arg("observer") = "cie1931", R"doc(
CIE XYZ (Y = 1 for the perfect white) of a reflectance or transmittance
spectrum sampled at strictly increasing wavelengths (nm), ISO/CIE 11664-3.
illuminant "D65" or "E"; observer "cie1931" (2°) or "cie1964" (10°).)doc");
    m.def(
        "spectrum_to_linear_srgb",
        [](py::handle wavelengths_nm, py::handle values, const std::string& illuminant,
           const std::string& observer) {
            const sp::Rgb rgb = sp::SpectrumToLinearSrgb(SpectrumOf(wavelengths_nm, values),
                                                         sp::ParseIlluminant(illuminant),
                                                         sp::ParseObserver(observer));
            return Triple(rgb.r, rgb.g, rgb.b);
        },
        py::arg("wavelengths_nm"), py::arg("values"), py::arg("illuminant") = "D65",
        py::arg("observer") = "cie1931",
        "Linear sRGB (D65 white = (1, 1, 1)) of a reflectance spectrum; no clamping.");
    m.def(
        "spectrum_to_srgb8",
        [](py::handle wavelengths_nm, py::handle values, const std::string& illuminant,
           const std::string& observer) {
            const sp::Srgb8 c = sp::LinearSrgbToSrgb8(sp::SpectrumToLinearSrgb(
                SpectrumOf(wavelengths_nm, values), sp::ParseIlluminant(illuminant),
                sp::ParseObserver(observer)));
            py::array_t<std::uint8_t> out(3);
            out.mutable_data()[0] = c.r;
            out.mutable_data()[1] = c.g;
            out.mutable_data()[2] = c.b;
            return out;
        },
        py::arg("wavelengths_nm"), py::arg("values"), py::arg("illuminant") = "D65",
        py::arg("observer") = "cie1931",
        "8-bit encoded sRGB (uint8, clipped per channel) of a reflectance spectrum.");
    m.def(
        "xyz_to_linear_srgb",
        [](py::handle xyz) {
            const std::vector<double> v = RealVector(xyz, "xyz");
            if (v.size() != 3) ThrowValue("xyz", "expected 3 values");
            const sp::Rgb rgb = sp::XyzToLinearSrgb({v[0], v[1], v[2]});
            return Triple(rgb.r, rgb.g, rgb.b);
        },
        py::arg("xyz"), "IEC 61966-2-1 XYZ → linear sRGB; no clamping.");
    m.def(
        "srgb_encode",
        [](py::handle linear) {
            const DoubleArray l = RealArray(linear, "linear", true);
            DoubleArray out(std::vector<py::ssize_t>(l.shape(), l.shape() + l.ndim()));
            for (py::ssize_t i = 0; i < l.size(); ++i) {
                out.mutable_data()[i] = sp::SrgbEncode(l.data()[i]);
            }
            return out;
        },
        py::arg("linear"), "The sRGB transfer function (linear → encoded), extended range.");
}

}  // namespace microscatter::python
