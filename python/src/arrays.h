// Shared by the binding files: checked conversions from Python values to the
// libraries' types. Every failure is a ValueError naming the argument, so a
// wrong shape, dtype or a NaN is reported before any work.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <complex>
#include <memory>
#include <string>
#include <vector>

namespace microscatter::spectral {
class IorModel;
}

namespace microscatter::python {

namespace py = pybind11;

using DoubleArray = py::array_t<double, py::array::c_style>;
using ComplexArray = py::array_t<std::complex<double>, py::array::c_style>;

// A real array (any integer or floating dtype, or a scalar) as contiguous
// float64. ValueError naming `name` for complex, object or string data, and
// for NaN or infinity unless allow_nonfinite.
DoubleArray RealArray(py::handle value, const char* name, bool allow_nonfinite = false);

// A real or complex array as contiguous complex128; the same checks.
ComplexArray ComplexArrayOf(py::handle value, const char* name);

// Directions: shape (3,) or (N, 3), float64, finite. `vector` says whether a
// single (3,) was given (the result is then one row).
struct Directions {
    DoubleArray array;  // (N, 3)
    bool vector = false;
    std::size_t count() const { return static_cast<std::size_t>(array.shape(0)); }
    const double* row(std::size_t i) const { return array.data() + 3 * i; }
};
Directions DirectionsOf(py::handle value, const char* name);

// A 1-D list of numbers (a scalar counts as one).
std::vector<double> RealVector(py::handle value, const char* name);

// The common broadcast shape of arrays; ValueError naming them otherwise.
std::vector<py::ssize_t> BroadcastShape(const std::vector<py::array>& arrays,
                                        const std::string& names);
// The array broadcast to `shape`, as a contiguous copy.
DoubleArray BroadcastTo(const DoubleArray& array, const std::vector<py::ssize_t>& shape);
ComplexArray BroadcastTo(const ComplexArray& array, const std::vector<py::ssize_t>& shape);

// A refractive index from Python: a spectral.Ior, a number (real or
// complex n + ik), or a spec string for spectral::ParseIorSpec.
std::shared_ptr<const spectral::IorModel> IorOf(py::handle value, const char* name,
                                                bool extrapolate = false);

// ValueError "name: message".
[[noreturn]] void ThrowValue(const std::string& name, const std::string& message);

}  // namespace microscatter::python

namespace microscatter::python {

// The number of rows two direction-like arguments broadcast to (equal
// counts, or one of them a single row); ValueError naming them otherwise.
std::size_t PairCount(std::size_t a, std::size_t b, const char* name_a, const char* name_b);

// Wavelengths for N rows: a scalar or an (N,) array, finite and > 0.
struct Wavelengths {
    DoubleArray array;
    double at(std::size_t i) const { return array.size() == 1 ? array.data()[0] : array.data()[i]; }
};
Wavelengths WavelengthsOf(py::handle value, std::size_t rows, const char* name);

// Random numbers for N rows: shape (N, k) or (k,), each in [0, 1).
DoubleArray UniformOf(py::handle value, std::size_t k, const char* name);

// Vectorised sampling shared by the BRDF and BSDF bindings: draw(i, u, λ)
// returns the library's optional sample (wo, pdf, weight) for row i; the
// result is a dict of wo (N×3), pdf, weight and valid, zeros where invalid.
// Runs without the GIL: draw must not touch Python objects.
template <typename Draw>
py::dict SampleRows(const Directions& wi, py::handle u_in, py::handle wl_in, Draw draw) {
    const DoubleArray u = UniformOf(u_in, 3, "u");
    const std::size_t n = PairCount(wi.count(), std::size_t(u.shape(0)), "wi", "u");
    const Wavelengths wl = WavelengthsOf(wl_in, n, "wavelength_nm");
    const auto rows = static_cast<py::ssize_t>(n);
    DoubleArray wo({rows, py::ssize_t(3)}), pdf(rows), weight(rows);
    py::array_t<bool> valid(rows);
    {
        py::gil_scoped_release release;
        for (std::size_t i = 0; i < n; ++i) {
            const double* ui = u.data() + 3 * (u.shape(0) == 1 ? 0 : i);
            const auto s = draw(i, std::array<double, 3>{ui[0], ui[1], ui[2]}, wl.at(i));
            double* w = wo.mutable_data() + 3 * i;
            w[0] = s ? s->wo.x : 0.0;
            w[1] = s ? s->wo.y : 0.0;
            w[2] = s ? s->wo.z : 0.0;
            pdf.mutable_data()[i] = s ? s->pdf : 0.0;
            weight.mutable_data()[i] = s ? s->weight : 0.0;
            valid.mutable_data()[i] = s.has_value();
        }
    }
    py::dict d;
    d["wo"] = wo;
    d["pdf"] = pdf;
    d["weight"] = weight;
    d["valid"] = valid;
    return d;
}

}  // namespace microscatter::python
