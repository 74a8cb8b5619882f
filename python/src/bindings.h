// One function per submodule of _microscatter, each in its own file.
#pragma once

#include <pybind11/pybind11.h>

namespace microscatter::python {

void BindSpectral(pybind11::module_& m);
void BindMie(pybind11::module_& m);
void BindMicrogeom(pybind11::module_& m);
void BindBrdf(pybind11::module_& m);
void BindBsdf(pybind11::module_& m);

}  // namespace microscatter::python
