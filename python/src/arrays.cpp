#include "arrays.h"

#include <fmt/format.h>
#include <pybind11/stl.h>

#include <cmath>

#include "microscatter/core/error.h"
#include "microscatter/spectral/ior.h"

namespace microscatter::python {

void ThrowValue(const std::string& name, const std::string& message) {
    throw py::value_error(name + ": " + message);
}

namespace {

// numpy's kind letter: b bool, i/u integers, f float, c complex, O object, ...
char KindOf(py::handle value) {
    if (py::isinstance<py::array>(value))
        return py::reinterpret_borrow<py::array>(value).dtype().kind();
    const py::array probe = py::array::ensure(value);
    if (!probe) return 'O';
    return probe.dtype().kind();
}

std::string ShapeText(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) {
        s += fmt::format("{}{}", d ? ", " : "", a.shape(d));
    }
    return s + (a.ndim() == 1 ? ",)" : ")");
}

}  // namespace

DoubleArray RealArray(py::handle value, const char* name, bool allow_nonfinite) {
    if (value.is_none()) ThrowValue(name, "is None; expected a number or an array of numbers");
    const char kind = KindOf(value);
    if (kind != 'b' && kind != 'i' && kind != 'u' && kind != 'f') {
        ThrowValue(name, kind == 'c' ? "expected real numbers, got complex ones"
                                     : "expected a number or an array of real numbers");
    }
    DoubleArray a = DoubleArray::ensure(value);
    if (!a) {
        PyErr_Clear();
        ThrowValue(name, "cannot be read as an array of float64");
    }
    if (!allow_nonfinite) {
        const double* p = a.data();
        for (py::ssize_t i = 0; i < a.size(); ++i) {
            if (!std::isfinite(p[i])) {
                ThrowValue(name,
                           fmt::format("element {} is {} (expected finite numbers)", i, p[i]));
            }
        }
    }
    return a;
}

ComplexArray ComplexArrayOf(py::handle value, const char* name) {
    if (value.is_none()) ThrowValue(name, "is None; expected a number or an array of numbers");
    const char kind = KindOf(value);
    if (kind != 'b' && kind != 'i' && kind != 'u' && kind != 'f' && kind != 'c') {
        ThrowValue(name, "expected a number or an array of real or complex numbers");
    }
    ComplexArray a = ComplexArray::ensure(value);
    if (!a) {
        PyErr_Clear();
        ThrowValue(name, "cannot be read as an array of complex128");
    }
    const std::complex<double>* p = a.data();
    for (py::ssize_t i = 0; i < a.size(); ++i) {
        if (!std::isfinite(p[i].real()) || !std::isfinite(p[i].imag())) {
            ThrowValue(name, fmt::format("element {} is not finite", i));
        }
    }
    return a;
}

Directions DirectionsOf(py::handle value, const char* name) {
    DoubleArray a = RealArray(value, name);
    Directions d;
    if (a.ndim() == 1 && a.shape(0) == 3) {
        d.vector = true;
        a = a.reshape({py::ssize_t(1), py::ssize_t(3)});
    } else if (a.ndim() != 2 || a.shape(1) != 3) {
        ThrowValue(name, "expected shape (3,) or (N, 3), got " + ShapeText(a));
    }
    d.array = DoubleArray::ensure(a);
    return d;
}

std::vector<double> RealVector(py::handle value, const char* name) {
    const DoubleArray a = RealArray(value, name);
    if (a.ndim() > 1) ThrowValue(name, "expected a 1-D sequence, got shape " + ShapeText(a));
    return std::vector<double>(a.data(), a.data() + a.size());
}

std::vector<py::ssize_t> BroadcastShape(const std::vector<py::array>& arrays,
                                        const std::string& names) {
    py::ssize_t ndim = 0;
    for (const auto& a : arrays) ndim = std::max(ndim, a.ndim());
    std::vector<py::ssize_t> shape(static_cast<std::size_t>(ndim), 1);
    for (const auto& a : arrays) {
        for (py::ssize_t k = 0; k < a.ndim(); ++k) {
            const auto axis = static_cast<std::size_t>(ndim - a.ndim() + k);
            const py::ssize_t n = a.shape(k);
            if (n == shape[axis] || n == 1) continue;
            if (shape[axis] != 1) {
                ThrowValue(names, "shapes cannot be broadcast together (" + ShapeText(a) + ")");
            }
            shape[axis] = n;
        }
    }
    return shape;
}

namespace {
template <typename T>
py::array_t<T, py::array::c_style> Broadcast(const py::array_t<T, py::array::c_style>& a,
                                             const std::vector<py::ssize_t>& shape) {
    const py::module_ np = py::module_::import("numpy");
    py::object b = np.attr("broadcast_to")(a, py::tuple(py::cast(shape)));
    return np.attr("ascontiguousarray")(b).template cast<py::array_t<T, py::array::c_style>>();
}
}  // namespace

DoubleArray BroadcastTo(const DoubleArray& array, const std::vector<py::ssize_t>& shape) {
    return Broadcast(array, shape);
}
ComplexArray BroadcastTo(const ComplexArray& array, const std::vector<py::ssize_t>& shape) {
    return Broadcast(array, shape);
}

std::shared_ptr<const spectral::IorModel> IorOf(py::handle value, const char* name,
                                                bool extrapolate) {
    if (py::isinstance<spectral::IorModel>(value)) {
        return value.cast<std::shared_ptr<spectral::IorModel>>();
    }
    spectral::IorParseOptions options;
    options.allow_extrapolation = extrapolate;
    if (py::isinstance<py::str>(value)) {
        return spectral::ParseIorSpec(value.cast<std::string>(), options);
    }
    const char kind = value.is_none() ? 'O' : KindOf(value);
    if (kind == 'b' || kind == 'i' || kind == 'u' || kind == 'f' || kind == 'c') {
        // a number: Python's or numpy's, real or complex
        const ComplexArray c = ComplexArrayOf(value, name);
        if (c.size() != 1) ThrowValue(name, "expected one refractive index, got an array");
        const std::complex<double> n = c.data()[0];
        auto model = std::make_shared<spectral::ConstantIor>(n.real(), std::abs(n.imag()));
        model->set_extrapolation_allowed(true);  // a constant is valid everywhere
        return model;
    }
    ThrowValue(name, "expected a spectral.Ior, a number n or n+ik, or a spec string like 'water'");
}

}  // namespace microscatter::python

namespace microscatter::python {

std::size_t PairCount(std::size_t a, std::size_t b, const char* name_a, const char* name_b) {
    if (a == b || b == 1) return a;
    if (a == 1) return b;
    ThrowValue(
        std::string(name_a) + ", " + name_b,
        fmt::format("{} and {} rows: give equal counts, or one of them a single direction", a, b));
}

Wavelengths WavelengthsOf(py::handle value, std::size_t rows, const char* name) {
    Wavelengths w{RealArray(value, name)};
    if (w.array.size() != 1 && (w.array.ndim() != 1 || std::size_t(w.array.size()) != rows)) {
        ThrowValue(name, fmt::format("expected a scalar or {} values", rows));
    }
    for (py::ssize_t i = 0; i < w.array.size(); ++i) {
        if (!(w.array.data()[i] > 0.0)) {
            ThrowValue(name, fmt::format("element {} is {} (wavelengths are > 0 nm)", i,
                                         w.array.data()[i]));
        }
    }
    return w;
}

DoubleArray UniformOf(py::handle value, std::size_t k, const char* name) {
    DoubleArray u = RealArray(value, name);
    if (u.ndim() == 1 && std::size_t(u.shape(0)) == k) {
        u = DoubleArray::ensure(u.reshape({py::ssize_t(1), py::ssize_t(k)}));
    } else if (u.ndim() != 2 || std::size_t(u.shape(1)) != k) {
        ThrowValue(name, fmt::format("expected shape ({},) or (N, {})", k, k));
    }
    for (py::ssize_t i = 0; i < u.size(); ++i) {
        if (!(u.data()[i] >= 0.0 && u.data()[i] < 1.0)) {
            ThrowValue(
                name, fmt::format("element {} is {} (expected numbers in [0, 1))", i, u.data()[i]));
        }
    }
    return u;
}

}  // namespace microscatter::python
