// The Python Mesh is a microgeom::Mesh held by shared_ptr, so numpy views of
// its vertices and faces keep it alive; bsdf.simulate takes one.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>

#include "microscatter/microgeom/mesh.h"

namespace microscatter::python {

// A Mesh from a Python value: a microgeom.Mesh, or a generator spec
// "KIND[:key=value,...]" (keys as microgeom.generate's keywords).
std::shared_ptr<const microgeom::Mesh> MeshOf(pybind11::handle value, const char* name);

}  // namespace microscatter::python
