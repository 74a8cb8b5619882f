// microscatter.brdf: the analytic BRDFs (brdf/model.h: ridged, sinusoid,
// beckmann, ggx) with eval, sample and pdf vectorised over N×3 direction
// arrays in the model's local frame (z the normal, x = u, y = v). Each row
// is one call of the library's Eval / Sample / Pdf, with the GIL released.
#include "microscatter/brdf/brdf.h"

#include <pybind11/stl.h>

#include "arrays.h"
#include "bindings.h"
#include "microscatter/brdf/model.h"

namespace microscatter::python {

namespace mb = microscatter::brdf;

namespace {

using BrdfPtr = std::shared_ptr<mb::Brdf>;

mb::Vec3 Row(const Directions& d, std::size_t i) {
    const double* p = d.row(d.count() == 1 ? 0 : i);
    return {p[0], p[1], p[2]};
}

py::array Result(DoubleArray a, bool scalar) {
    if (scalar) return a.reshape(std::vector<py::ssize_t>{});
    return std::move(a);
}

BrdfPtr MakeModel(const std::string& model, double theta_r_deg, double alpha_u, double alpha_v,
                  double eta, double rho_d, const std::string& profile, double amplitude_um,
                  double wavelength_u_um, double wavelength_v_um, py::handle ior) {
    mb::ModelOptions o;
    o.model = model;
    o.theta_r_deg = theta_r_deg;
    o.alpha_u = alpha_u;
    o.alpha_v = alpha_v;
    o.eta = eta;
    o.rho_d = rho_d;
    o.profile = profile;
    o.amplitude_um = amplitude_um;
    o.wavelength_u_um = wavelength_u_um;
    o.wavelength_v_um = wavelength_v_um;
    if (!ior.is_none()) o.ior = IorOf(ior, "ior");
    return mb::MakeModel(o);
}

py::array Eval(const mb::Brdf& brdf, py::handle wi_in, py::handle wo_in, py::handle wl_in,
               bool pdf) {
    const Directions wi = DirectionsOf(wi_in, "wi");
    const Directions wo = DirectionsOf(wo_in, "wo");
    const std::size_t n = PairCount(wi.count(), wo.count(), "wi", "wo");
    const Wavelengths wl = WavelengthsOf(wl_in, n, "wavelength_nm");
    DoubleArray out(static_cast<py::ssize_t>(n));
    {
        py::gil_scoped_release release;
        double* o = out.mutable_data();
        for (std::size_t i = 0; i < n; ++i) {
            o[i] = pdf ? brdf.Pdf(Row(wi, i), Row(wo, i), wl.at(i))
                       : brdf.Eval(Row(wi, i), Row(wo, i), wl.at(i));
        }
    }
    return Result(out, wi.vector && wo.vector);
}

py::dict Sample(const mb::Brdf& brdf, py::handle wi_in, py::handle u_in, py::handle wl_in) {
    const Directions wi = DirectionsOf(wi_in, "wi");
    return SampleRows(wi, u_in, wl_in,
                      [&](std::size_t i, const std::array<double, 3>& u, double wavelength_nm) {
                          return brdf.Sample(Row(wi, i), u, wavelength_nm);
                      });
}

}  // namespace

void BindBrdf(py::module_& m) {
    py::class_<mb::Brdf, BrdfPtr>(m, "Model", R"doc(
An analytic BRDF in the surface's local frame: z the macro normal, x = u
(along the ridges / first anisotropy axis), y = v. Directions point away from
the surface, unit, upper hemisphere (else f = 0).

Model(model="ridged", *, theta_r_deg=10, alpha_u=0.1, alpha_v=0.1, eta=1.5,
      rho_d=0.2, profile="product", amplitude_um=9, wavelength_u_um=150,
      wavelength_v_um=50, ior=None)
  model            "ridged" (C3), "sinusoid" (C4 App. B), "beckmann", "ggx"
                   (Torrance–Sparrow, height-correlated Smith, dielectric Fresnel)
  theta_r_deg      ridged: ridge angle, (0, 90)
  alpha_u, alpha_v roughness along u and v (> 0; sinusoid >= 0)
  eta              relative refractive index
  rho_d            ridged, sinusoid: diffuse reflectance of C3 Eq 6
  profile, amplitude_um, wavelength_u_um, wavelength_v_um   sinusoid only
  ior              a dispersive index instead of eta (spectral.Ior or spec)
ValueError naming the parameter and its range.)doc")
        .def(py::init(&MakeModel), py::arg("model") = "ridged", py::kw_only(),
             py::arg("theta_r_deg") = 10.0, py::arg("alpha_u") = 0.1, py::arg("alpha_v") = 0.1,
             py::arg("eta") = 1.5, py::arg("rho_d") = 0.2, py::arg("profile") = "product",
             py::arg("amplitude_um") = 9.0, py::arg("wavelength_u_um") = 150.0,
             py::arg("wavelength_v_um") = 50.0, py::arg("ior") = py::none())
        .def("describe", &mb::Brdf::Describe, "One line with the parameters.")
        .def("__repr__", [](const mb::Brdf& b) { return "<brdf.Model " + b.Describe() + ">"; })
        .def(
            "eval",
            [](const mb::Brdf& b, py::handle wi, py::handle wo, py::handle wl) {
                return Eval(b, wi, wo, wl, false);
            },
            py::arg("wi"), py::arg("wo"), py::arg("wavelength_nm") = 550.0,
            "f_r(wi, wo) in 1/sr WITHOUT the cosine; wi, wo (3,) or (N, 3) (one may be a "
            "single row), wavelength_nm scalar or (N,). Returns (N,) (a scalar for two (3,)).")
        .def(
            "pdf",
            [](const mb::Brdf& b, py::handle wi, py::handle wo, py::handle wl) {
                return Eval(b, wi, wo, wl, true);
            },
            py::arg("wi"), py::arg("wo"), py::arg("wavelength_nm") = 550.0,
            "Density of `sample` per unit solid angle; arguments as `eval`.")
        .def("sample", &Sample, py::arg("wi"), py::arg("u"), py::arg("wavelength_nm") = 550.0,
             R"doc(
Draw wo for wi with u in [0, 1)³ ((3,) or (N, 3); the third number picks a
lobe). Returns a dict: wo (N, 3), pdf (N,) per sr, weight (N,) =
f·cos θo / pdf, valid (N,) bool (False where the sample was lost below the
horizon; wo, pdf, weight are 0 there).)doc");
    m.def("model_names", &mb::ModelNames, "The names Model accepts.");
}

}  // namespace microscatter::python
