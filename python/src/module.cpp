// The extension module _microscatter: one submodule per library, and the
// translation of the libraries' errors into Python exceptions with the same
// messages (core/error.h):
//   InvalidArgument  -> ValueError
//   DataError        -> microscatter.DataError (a ValueError: malformed data)
//   IoError          -> OSError
//   RuntimeFailure   -> microscatter.BackendError (a RuntimeError)
//   any other Error  -> microscatter.BackendError
#include <pybind11/pybind11.h>

#include "bindings.h"
#include "microscatter/core/error.h"

namespace py = pybind11;

PYBIND11_MODULE(_microscatter, m) {
    m.doc() =
        "Compiled core of the microscatter package: bindings of the microscatter libraries.\n"
        "Import `microscatter` rather than this module.";
    m.attr("__version__") = MICROSCATTER_VERSION;

    static py::exception<microscatter::Error> backend_error(m, "BackendError", PyExc_RuntimeError);
    backend_error.doc() =
        "A failure reported by a backend or dependency (OpenCL, Embree, ...) at its call site.";
    static py::exception<microscatter::DataError> data_error(m, "DataError", PyExc_ValueError);
    data_error.doc() = "Malformed or inconsistent data read from a file or stream.";
    backend_error.attr("__module__") = "microscatter";  // where users import them from
    data_error.attr("__module__") = "microscatter";
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const microscatter::InvalidArgument& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        } catch (const microscatter::DataError& e) {
            data_error(e.what());
        } catch (const microscatter::IoError& e) {
            PyErr_SetString(PyExc_OSError, e.what());
        } catch (const microscatter::Error& e) {
            backend_error(e.what());
        }
    });

    auto spectral = m.def_submodule("spectral", "Spectra, colour, Fresnel equations, IOR models.");
    microscatter::python::BindSpectral(spectral);
    auto mie = m.def_submodule("mie", "Lorenz–Mie spheres, size distributions, inverse fits.");
    microscatter::python::BindMie(mie);
    auto microgeom = m.def_submodule("microgeom", "Microgeometry meshes and heightmaps.");
    microscatter::python::BindMicrogeom(microgeom);
    auto brdf = m.def_submodule("brdf", "Analytic BRDFs: ridged, sinusoid, microfacet.");
    microscatter::python::BindBrdf(brdf);
    auto bsdf = m.def_submodule("bsdf", "Tabulated BSDFs: files, evaluation, simulation.");
    microscatter::python::BindBsdf(bsdf);
}
