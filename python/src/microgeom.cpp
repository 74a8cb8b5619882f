// microscatter.microgeom: meshes as numpy arrays both ways (vertices N×3
// float32 in µm, faces M×3 uint32), the procedural surfaces, heightmaps from
// numpy arrays, mesh files and metrics (microgeom/*.h).
#include "microgeom.h"

#include <fmt/format.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>
#include <map>
#include <sstream>

#include "arrays.h"
#include "bindings.h"
#include "microscatter/core/error.h"
#include "microscatter/microgeom/heightmap.h"
#include "microscatter/microgeom/io.h"
#include "microscatter/microgeom/metrics.h"
#include "microscatter/microgeom/procedural.h"

namespace microscatter::python {

namespace mg = microscatter::microgeom;

namespace {

using MeshPtr = std::shared_ptr<mg::Mesh>;

// A read-only (rows, 3) view of a mesh array, kept alive by `owner`.
template <typename T, typename Element>
py::array View(const std::vector<Element>& v, py::handle owner) {
    static_assert(sizeof(Element) == 3 * sizeof(T));
    py::array a(py::dtype::of<T>(), {static_cast<py::ssize_t>(v.size()), py::ssize_t(3)},
                {py::ssize_t(sizeof(Element)), py::ssize_t(sizeof(T))},
                reinterpret_cast<const T*>(v.data()), owner);
    a.attr("flags").attr("writeable") = false;
    return a;
}

MeshPtr MeshFromArrays(py::handle vertices, py::handle faces, py::handle tile_um, bool periodic,
                       const std::string& source) {
    const DoubleArray v = RealArray(vertices, "vertices");
    if (v.ndim() != 2 || v.shape(1) != 3) ThrowValue("vertices", "expected shape (N, 3)");
    if (!py::isinstance<py::array>(faces) && !py::isinstance<py::sequence>(faces)) {
        ThrowValue("faces", "expected an (M, 3) array of vertex indices");
    }
    const py::array fa = py::array::ensure(faces);
    if (!fa) ThrowValue("faces", "expected an (M, 3) array of vertex indices");
    const char kind = fa.dtype().kind();
    if (kind != 'i' && kind != 'u') ThrowValue("faces", "expected integer vertex indices");
    const auto f = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(fa);
    if (f.ndim() != 2 || f.shape(1) != 3) ThrowValue("faces", "expected shape (M, 3)");
    auto mesh = std::make_shared<mg::Mesh>();
    mesh->source = source;
    mesh->positions.resize(std::size_t(v.shape(0)));
    for (std::size_t i = 0; i < mesh->positions.size(); ++i) {
        const double* p = v.data() + 3 * i;
        mesh->positions[i] = {float(p[0]), float(p[1]), float(p[2])};
    }
    mesh->triangles.resize(std::size_t(f.shape(0)));
    for (std::size_t i = 0; i < mesh->triangles.size(); ++i) {
        for (std::size_t k = 0; k < 3; ++k) {
            const std::int64_t index = f.data()[3 * i + k];
            if (index < 0 || std::size_t(index) >= mesh->positions.size()) {
                ThrowValue("faces", fmt::format("face {} refers to vertex {} of {}", i, index,
                                                mesh->positions.size()));
            }
            mesh->triangles[i][k] = static_cast<std::uint32_t>(index);
        }
    }
    if (tile_um.is_none()) {
        const mg::Box3 b = mg::Bounds(*mesh);
        mesh->tiling.tile = {b.min.x, b.min.y, b.max.x, b.max.y};
    } else {
        const std::vector<double> t = RealVector(tile_um, "tile_um");
        if (t.size() != 4 || !(t[2] > t[0]) || !(t[3] > t[1])) {
            ThrowValue("tile_um", "expected (min_x, min_y, max_x, max_y) with max > min");
        }
        mesh->tiling.tile = {t[0], t[1], t[2], t[3]};
    }
    mesh->tiling.periodic = periodic;
    return mesh;
}

// Sets the fields of one kind's parameters from keywords; the names are the
// structs' fields (procedural.h), the patch size as width_um and height_um.
class ParamSetter {
  public:
    ParamSetter(std::string kind, std::map<std::string, py::object> values)
        : kind_(std::move(kind)), values_(std::move(values)) {}

    void Number(const char* key, double& field) {
        if (py::object v = Take(key)) {
            const DoubleArray a = RealArray(v, Name(key).c_str());
            if (a.size() != 1) ThrowValue(Name(key), "expected one number");
            field = a.data()[0];
        }
    }
    void Count(const char* key, int& field) {
        double d = field;
        Number(key, d);
        if (d != std::floor(d) || std::abs(d) > 1e9) {
            ThrowValue(Name(key), fmt::format("{} is not a whole number", d));
        }
        field = static_cast<int>(d);
    }
    template <typename Parse, typename Field>
    void Text(const char* key, Field& field, Parse parse) {
        if (py::object v = Take(key)) field = parse(py::str(v).cast<std::string>());
    }
    void Size(mg::PatchSize& size) {
        Number("width_um", size.width_um);
        Number("height_um", size.height_um);
    }
    bool Has(const char* key) const { return values_.count(key) > 0; }
    void Finish() const {
        if (!values_.empty()) {
            ThrowValue("generate " + kind_,
                       fmt::format("unknown parameter '{}'", values_.begin()->first));
        }
    }

  private:
    std::string Name(const char* key) const { return "generate " + kind_ + ": " + key; }
    py::object Take(const char* key) {
        auto it = values_.find(key);
        if (it == values_.end()) return py::object();
        py::object v = it->second;
        values_.erase(it);
        return v;
    }
    std::string kind_;
    std::map<std::string, py::object> values_;
};

mg::ProceduralParams ParamsOf(const std::string& kind_name,
                              std::map<std::string, py::object> values) {
    mg::ProceduralParams params = mg::DefaultProceduralParams(mg::ParseProceduralKind(kind_name));
    ParamSetter s(kind_name, std::move(values));
    std::visit(
        [&](auto& p) {
            using P = std::decay_t<decltype(p)>;
            s.Size(p.size);
            s.Number("resolution_um", p.resolution_um);
            if constexpr (std::is_same_v<P, mg::RidgedParams>) {
                s.Number("ridge_angle_deg", p.ridge_angle_deg);
                s.Number("pitch_um", p.pitch_um);
                s.Number("back_wall_angle_deg", p.back_wall_angle_deg);
                s.Text("ridge_axis", p.ridge_axis, [](const std::string& t) {
                    if (t == "x") return mg::RidgeAxis::kX;
                    if (t == "y") return mg::RidgeAxis::kY;
                    ThrowValue("generate ridged: ridge_axis", "'" + t + "': expected 'x' or 'y'");
                });
            } else if constexpr (std::is_same_v<P, mg::SinusoidParams>) {
                s.Number("amplitude_um", p.amplitude_um);
                s.Number("wavelength_u_um", p.wavelength_u_um);
                s.Number("wavelength_v_um", p.wavelength_v_um);
            } else if constexpr (std::is_same_v<P, mg::HemispheresParams>) {
                s.Number("radius_um", p.radius_um);
                s.Number("spacing_um", p.spacing_um);
            } else if constexpr (std::is_same_v<P, mg::OverhangParams>) {
                s.Number("radius_um", p.radius_um);
                s.Number("center_height_um", p.center_height_um);
                s.Number("spacing_um", p.spacing_um);
            } else if constexpr (std::is_same_v<P, mg::GratingParams>) {
                if (s.Has("depth_um") && s.Has("blaze_deg")) {
                    ThrowValue("generate grating",
                               "give depth_um or blaze_deg, not both (a blazed grating's depth "
                               "is period * tan(blaze))");
                }
                s.Text("profile", p.profile,
                       [](const std::string& t) { return mg::ParseGratingProfile(t); });
                s.Number("period_um", p.period_um);
                s.Number("depth_um", p.depth_um);
                s.Number("duty", p.duty);
                s.Number("blaze_deg", p.blaze_deg);
                s.Count("chords_per_period", p.chords_per_period);
                s.Count("rows", p.rows);
            } else if constexpr (std::is_same_v<P, mg::AxiconParams>) {
                s.Number("radius_x_um", p.radius_x_um);
                s.Number("radius_y_um", p.radius_y_um);
                s.Number("height_um", p.height_um);
                s.Number("spacing_x_um", p.spacing_x_um);
                s.Number("spacing_y_um", p.spacing_y_um);
            }
        },
        params);
    s.Finish();
    return params;
}

MeshPtr Generate(const std::string& kind, const py::kwargs& kwargs) {
    std::map<std::string, py::object> values;
    for (const auto& item : kwargs) {
        values[item.first.cast<std::string>()] = py::reinterpret_borrow<py::object>(item.second);
    }
    const mg::ProceduralParams params = ParamsOf(kind, std::move(values));
    py::gil_scoped_release release;
    return std::make_shared<mg::Mesh>(mg::Generate(params));
}

// "KIND[:key=value,...]" with generate's keywords.
MeshPtr GenerateFromSpec(const std::string& spec) {
    const std::size_t colon = spec.find(':');
    py::kwargs kwargs;
    if (colon != std::string::npos) {
        std::stringstream ss(spec.substr(colon + 1));
        std::string item;
        while (std::getline(ss, item, ',')) {
            const std::size_t eq = item.find('=');
            if (eq == std::string::npos || eq == 0) {
                ThrowValue("geometry", fmt::format("'{}': '{}' is not key=value (e.g. "
                                                   "sinusoid:amplitude_um=1,wavelength_u_um=10)",
                                                   spec, item));
            }
            const std::string value = item.substr(eq + 1);
            char* end = nullptr;
            const double number = std::strtod(value.c_str(), &end);
            if (!value.empty() && end == value.c_str() + value.size()) {
                kwargs[py::str(item.substr(0, eq))] = py::float_(number);
            } else {
                kwargs[py::str(item.substr(0, eq))] = py::str(value);
            }
        }
    }
    return Generate(spec.substr(0, colon), kwargs);
}

MeshPtr FromHeightmap(py::handle heights_um, double pitch_um, std::optional<double> pitch_y_um,
                      bool periodic, const std::string& source) {
    const DoubleArray h = RealArray(heights_um, "heights_um");
    if (h.ndim() != 2) ThrowValue("heights_um", "expected a 2-D array (rows, columns)");
    mg::Heightmap map;
    map.height = static_cast<int>(h.shape(0));
    map.width = static_cast<int>(h.shape(1));
    map.pitch_x_um = pitch_um;
    map.pitch_y_um = pitch_y_um.value_or(pitch_um);
    map.source = source;
    map.heights_um.resize(std::size_t(h.size()));
    for (py::ssize_t i = 0; i < h.size(); ++i) map.heights_um[std::size_t(i)] = float(h.data()[i]);
    mg::CheckHeightmap(map);
    mg::HeightmapMeshOptions options;
    options.periodic = periodic;
    return std::make_shared<mg::Mesh>(mg::HeightmapToMesh(map, options));
}

py::dict StatsDict(const mg::HeightStats& s) {
    py::dict d;
    d["mean_um"] = s.mean_um;
    d["sa_um"] = s.sa_um;
    d["sq_um"] = s.sq_um;
    d["min_um"] = s.min_um;
    d["max_um"] = s.max_um;
    d["area_um2"] = s.area_um2;
    return d;
}

py::dict Metrics(const mg::Mesh& mesh) {
    mg::MeshMetrics r;
    {
        py::gil_scoped_release release;
        r = mg::ComputeMeshMetrics(mesh);
    }
    py::dict d;
    d["vertices"] = r.vertices;
    d["triangles"] = r.triangles;
    d["area_um2"] = r.area_um2;
    d["projected_area_um2"] = r.projected_area_um2;
    d["upward_projected_area_um2"] = r.upward_projected_area_um2;
    d["bounds_um"] = py::make_tuple(py::make_tuple(r.bounds.min.x, r.bounds.min.y, r.bounds.min.z),
                                    py::make_tuple(r.bounds.max.x, r.bounds.max.y, r.bounds.max.z));
    d["bounding_sphere_radius_um"] = r.sphere.radius_um;
    d["heights"] = StatsDict(r.heights);
    d["is_heightfield"] = r.heightfield.is_heightfield;
    d["downward_triangles"] = r.heightfield.downward_triangles;
    d["smallest_feature_um"] = r.smallest_feature_um;
    d["min_edge_um"] = r.min_edge_um;
    d["max_edge_um"] = r.max_edge_um;
    return d;
}

}  // namespace

std::shared_ptr<const mg::Mesh> MeshOf(py::handle value, const char* name) {
    if (py::isinstance<mg::Mesh>(value)) return value.cast<MeshPtr>();
    if (py::isinstance<py::str>(value)) return GenerateFromSpec(value.cast<std::string>());
    ThrowValue(name,
               "expected a microgeom.Mesh or a generator spec like 'sinusoid:amplitude_um=1'");
}

void BindMicrogeom(py::module_& m) {
    py::class_<mg::Mesh, MeshPtr>(m, "Mesh", R"doc(
A microgeometry triangle mesh in µm, z the macro-surface normal.

Mesh(vertices, faces, tile_um=None, periodic=False, source="array"):
vertices (N, 3) positions in µm (stored as float32), faces (M, 3) vertex
indices (stored as uint32, counter-clockwise seen from outside), tile_um the
patch (min_x, min_y, max_x, max_y) (default: the lateral bounds), periodic
whether copies of the tile join without seams.)doc")
        .def(py::init(&MeshFromArrays), py::arg("vertices"), py::arg("faces"),
             py::arg("tile_um") = py::none(), py::arg("periodic") = false,
             py::arg("source") = "array")
        .def_property_readonly(
            "vertices",
            [](py::object self) { return View<float>(self.cast<mg::Mesh&>().positions, self); },
            "(N, 3) float32 positions in µm: a read-only view of the mesh's memory.")
        .def_property_readonly(
            "faces",
            [](py::object self) {
                return View<std::uint32_t>(self.cast<mg::Mesh&>().triangles, self);
            },
            "(M, 3) uint32 vertex indices: a read-only view of the mesh's memory.")
        .def_property_readonly("tile_um",
                               [](const mg::Mesh& mesh) {
                                   const mg::Box2& t = mesh.tiling.tile;
                                   return py::make_tuple(t.min_x, t.min_y, t.max_x, t.max_y);
                               })
        .def_property_readonly("periodic",
                               [](const mg::Mesh& mesh) { return mesh.tiling.periodic; })
        .def_readonly("source", &mg::Mesh::source)
        .def_property_readonly("vertex_count", &mg::Mesh::vertex_count)
        .def_property_readonly("triangle_count", &mg::Mesh::triangle_count)
        .def("__repr__", [](const mg::Mesh& mesh) {
            return fmt::format("<Mesh {}: {} vertices, {} triangles, tile {:.4g} x {:.4g} um{}>",
                               mesh.source, mesh.vertex_count(), mesh.triangle_count(),
                               mesh.tiling.tile.width(), mesh.tiling.tile.height(),
                               mesh.tiling.periodic ? ", periodic" : "");
        });

    m.def("generate", &Generate, py::arg("kind"), R"doc(
A procedural microgeometry (microgeom/procedural.h); lengths in µm, angles in
degrees. Keywords (defaults are the thesis' values) for every kind:
width_um, height_um (patch size), resolution_um (longest edge, 0: default).
  flat
  ridged       ridge_angle_deg, pitch_um, back_wall_angle_deg, ridge_axis 'x'|'y'
  sinusoid     amplitude_um, wavelength_u_um, wavelength_v_um
  hemispheres  radius_um, spacing_um
  overhang     radius_um, center_height_um, spacing_um
  axicon       radius_x_um, radius_y_um, height_um, spacing_x_um, spacing_y_um
  grating      profile 'sinusoidal'|'binary'|'blazed', period_um, depth_um, duty,
               blaze_deg, chords_per_period, rows
ValueError naming the parameter for an unknown one or a value out of range.)doc");
    m.def(
        "kinds",
        [] {
            std::vector<std::string> names;
            for (auto k : {mg::ProceduralKind::kFlat, mg::ProceduralKind::kRidged,
                           mg::ProceduralKind::kSinusoid, mg::ProceduralKind::kHemispheres,
                           mg::ProceduralKind::kOverhang, mg::ProceduralKind::kAxicon,
                           mg::ProceduralKind::kGrating}) {
                names.emplace_back(mg::ToString(k));
            }
            return names;
        },
        "The kinds `generate` accepts.");
    m.def("from_heightmap", &FromHeightmap, py::arg("heights_um"), py::arg("pitch_um"),
          py::arg("pitch_y_um") = py::none(), py::arg("periodic") = false,
          py::arg("source") = "heightmap", R"doc(
A mesh from a 2-D array of heights (µm), row 0 at the top of the picture
(largest y), column i at x = i·pitch_um, pitch_y_um (default pitch_um) between
rows. periodic: the map is one period (wrap-around quads are added), else
the mesh is periodic only when opposite borders match (microgeom/heightmap.h).)doc");
    m.def(
        "read_mesh",
        [](const std::string& path, bool repair) {
            mg::ReadOptions options;
            options.repair = repair;
            return std::make_shared<mg::Mesh>(mg::ReadMesh(path, options));
        },
        py::arg("path"), py::arg("repair") = false,
        "Read OBJ, PLY, STL or OFF (by extension); OSError if unreadable, DataError (a "
        "ValueError) with the validation report if invalid.");
    m.def(
        "write_mesh",
        [](const std::string& path, const mg::Mesh& mesh, bool binary) {
            mg::WriteOptions options;
            options.binary = binary;
            mg::WriteMesh(path, mesh, options);
        },
        py::arg("path"), py::arg("mesh"), py::arg("binary") = true,
        "Write a mesh atomically (format by extension).");
    m.def("metrics", &Metrics, py::arg("mesh"), R"doc(
Roughness and size metrics of a mesh (microgeom/metrics.h) as a dict: areas
(µm²), bounds, bounding sphere, heights (mean, Sa, Sq, min, max over the
up-facing area), heightfield check, smallest feature and edge lengths (µm).)doc");
}

}  // namespace microscatter::python
