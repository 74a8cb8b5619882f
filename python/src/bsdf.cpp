// microscatter.bsdf: BSDF tables (bsdf/table.h, file.h) with their slices as
// numpy views, the renderer's eval / sample / pdf (bsdf/tabulated.h)
// vectorised over N×3 directions with the GIL released, and the generator
// (bsdf/simulate.h) with a progress callback into Python and Ctrl-C.
#include <fmt/format.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <cmath>
#include <sstream>
#if defined(__SSE2__)
#include <xmmintrin.h>
#endif

#include "arrays.h"
#include "bindings.h"
#include "microgeom.h"
#include "microscatter/bsdf/directions.h"
#include "microscatter/bsdf/file.h"
#include "microscatter/bsdf/material.h"
#include "microscatter/bsdf/simulate.h"
#include "microscatter/bsdf/table.h"
#include "microscatter/bsdf/tabulated.h"
#include "microscatter/core/error.h"
#include "microscatter/spectral/spectrum.h"

namespace microscatter::python {

namespace bs = microscatter::bsdf;

namespace {

// A table shared by its Python object and the numpy views of its slices (the
// views hold the Python object, which holds this). The TabulatedBsdf that
// evaluates it is built on first use (a copy of the table: it keeps its own).
class Table {
  public:
    explicit Table(bs::BsdfTable table) : table_(std::move(table)) {}
    const bs::BsdfTable& table() const { return table_; }
    const bs::TabulatedBsdf& tabulated() {
        if (!tabulated_) tabulated_ = std::make_unique<bs::TabulatedBsdf>(table_);
        return *tabulated_;
    }

  private:
    bs::BsdfTable table_;
    std::unique_ptr<bs::TabulatedBsdf> tabulated_;
};
using TablePtr = std::shared_ptr<Table>;

const std::vector<float>& Term(const bs::Slice& s, const std::string& term) {
    if (term == "direct") return s.direct;
    if (term == "indirect") return s.indirect;
    if (term == "standard_error") return s.standard_error;
    if (term == "coherent") {
        if (s.coherent.empty()) {
            ThrowValue("term", "'coherent' exists only in tables of modes WS and WM");
        }
        return s.coherent;
    }
    ThrowValue("term", fmt::format("'{}': expected value, direct, indirect, standard_error or "
                                   "coherent",
                                   term));
}

std::size_t CheckIndex(long long index, std::size_t count, const char* name) {
    if (index < 0 || std::size_t(index) >= count) {
        ThrowValue(name, fmt::format("{} is outside [0, {})", index, count));
    }
    return std::size_t(index);
}

// (hemisphere, H, W, wavelength) of one incident direction: a read-only view
// of the slice's own memory when it is one wavelength of one stored term,
// else a copy.
py::array SliceArray(py::object self, long long incident_index, std::optional<long long> wl_index,
                     const std::string& term, bool normalised) {
    Table& t = self.cast<Table&>();
    const bs::BsdfTable& table = t.table();
    const std::size_t i = CheckIndex(incident_index, table.incident.size(), "incident_index");
    std::vector<std::size_t> lambdas;
    if (wl_index) {
        lambdas.push_back(CheckIndex(*wl_index, table.wavelengths_nm.size(), "wavelength_index"));
    } else {
        for (std::size_t l = 0; l < table.wavelengths_nm.size(); ++l) lambdas.push_back(l);
    }
    const auto h = py::ssize_t(table.grid.height), w = py::ssize_t(table.grid.width);
    const auto nl = py::ssize_t(lambdas.size());
    const std::vector<py::ssize_t> shape{2, h, w, nl};
    const bs::Slice& first = table.At(i, lambdas[0]);
    if (first.direct.empty()) {
        ThrowValue("slice", "the table was opened with summary=True: it holds no bins");
    }
    if (term != "value" && lambdas.size() == 1 && !normalised) {
        const std::vector<float>& v = Term(first, term);
        const auto f = py::ssize_t(sizeof(float));
        py::array a(py::dtype::of<float>(), shape, {h * w * f, w * f, f, f}, v.data(), self);
        a.attr("flags").attr("writeable") = false;
        return a;
    }
    py::array_t<float> out(shape);
    float* o = out.mutable_data();
    const std::size_t bins = table.grid.bin_count();
    for (std::size_t k = 0; k < lambdas.size(); ++k) {
        const bs::Slice& s = table.At(i, lambdas[k]);
        const double scale = normalised ? s.normalisation_factor : 1.0;
        const std::vector<float>* v = term == "value" ? nullptr : &Term(s, term);
        for (std::size_t b = 0; b < bins; ++b) {
            const double value = v ? double((*v)[b]) : s.Value(b);
            o[b * lambdas.size() + k] = static_cast<float>(value * scale);
        }
    }
    return std::move(out);
}

py::dict EnergyDict(const bs::BsdfTable& table, bool standard_error) {
    py::dict d;
    const auto ni = py::ssize_t(table.incident.size());
    const auto nl = py::ssize_t(table.wavelengths_nm.size());
    for (const auto& field : bs::kEnergyTermFields) {
        DoubleArray a({ni, nl});
        for (std::size_t s = 0; s < table.slices.size(); ++s) {
            const bs::EnergyTerms& e =
                standard_error ? table.slices[s].energy_standard_error : table.slices[s].energy;
            a.mutable_data()[s] = e.*field.member;
        }
        d[field.name] = a;
    }
    return d;
}

py::dict SliceInfo(const bs::Slice& s) {
    py::dict d;
    d["theta_deg"] = s.incident.theta_deg;
    d["phi_deg"] = s.incident.phi_deg;
    d["from_below"] = s.incident.from_below;
    d["wavelength_nm"] = s.wavelength_nm;
    d["samples"] = s.samples;
    d["rays"] = s.rays;
    d["seconds"] = s.seconds;
    d["relative_error_dssf"] = s.relative_error_dssf;
    d["relative_error_peak"] = s.relative_error_peak;
    d["normalisation_factor"] = s.normalisation_factor;
    d["coherent_reflected"] = s.wave.coherent_reflected;
    d["coherent_transmitted"] = s.wave.coherent_transmitted;
    d["masked_wave"] = s.wave.masked_wave;
    d["masked_geometric"] = s.wave.masked_geometric;
    return d;
}

py::dict MetadataDict(const bs::BsdfMetadata& m) {
    py::dict d;
    d["generator"] = m.generator;
    d["created"] = m.created;
    d["command_line"] = m.command_line;
    d["geometry_source"] = m.geometry_source;
    d["geometry_hash"] = m.geometry_hash;
    d["triangle_count"] = m.triangle_count;
    d["tile_width_um"] = m.tile_width_um;
    d["tile_height_um"] = m.tile_height_um;
    d["height_um"] = m.height_um;
    d["material"] = m.material;
    d["material_description"] = m.material_description;
    d["mode"] = std::string(bs::ModeName(m.mode));
    d["boundary"] = std::string(bs::BoundaryName(m.boundary));
    d["backend"] = m.backend;
    d["seed"] = m.seed;
    d["max_depth"] = m.max_depth;
    d["normalisation"] = std::string(bs::NormalisationName(m.normalisation));
    d["achromatic"] = m.achromatic;
    return d;
}

std::vector<std::string> Lines(const std::string& text) {
    std::vector<std::string> out;
    std::stringstream ss(text);
    std::string line;
    while (std::getline(ss, line)) {
        if (!line.empty()) out.push_back(line);
    }
    return out;
}

bs::Direction Row(const Directions& d, std::size_t i) {
    const double* p = d.row(d.count() == 1 ? 0 : i);
    return {p[0], p[1], p[2]};
}

py::array Evaluate(Table& t, py::handle wi_in, py::handle wo_in, py::handle wl_in, bool pdf) {
    const Directions wi = DirectionsOf(wi_in, "wi");
    const Directions wo = DirectionsOf(wo_in, "wo");
    const std::size_t n = PairCount(wi.count(), wo.count(), "wi", "wo");
    const Wavelengths wl = WavelengthsOf(wl_in, n, "wavelength_nm");
    const bs::TabulatedBsdf& bsdf = t.tabulated();
    DoubleArray out(static_cast<py::ssize_t>(n));
    {
        py::gil_scoped_release release;
        double* o = out.mutable_data();
        for (std::size_t i = 0; i < n; ++i) {
            o[i] = pdf ? bsdf.Pdf(Row(wi, i), Row(wo, i), wl.at(i))
                       : bsdf.Eval(Row(wi, i), Row(wo, i), wl.at(i));
        }
    }
    if (wi.vector && wo.vector) return out.reshape(std::vector<py::ssize_t>{});
    return std::move(out);
}

py::dict Sample(Table& t, py::handle wi_in, py::handle u_in, py::handle wl_in) {
    const Directions wi = DirectionsOf(wi_in, "wi");
    const bs::TabulatedBsdf& bsdf = t.tabulated();
    return SampleRows(wi, u_in, wl_in,
                      [&](std::size_t i, const std::array<double, 3>& u, double wavelength_nm) {
                          return bsdf.Sample(Row(wi, i), wavelength_nm, u);
                      });
}

std::vector<bs::IncidentDirection> IncidentOf(py::handle incident, py::handle theta_deg,
                                              py::handle phi_deg, const std::string& side) {
    std::vector<bool> sides;
    if (side == "above") {
        sides = {false};
    } else if (side == "below") {
        sides = {true};
    } else if (side == "both") {
        sides = {false, true};
    } else {
        ThrowValue("side", fmt::format("'{}': allowed above, below, both", side));
    }
    std::vector<bs::IncidentDirection> out;
    if (!incident.is_none()) {
        if (py::isinstance<py::str>(incident)) {  // an angle basis
            for (bool below : sides) {
                const auto b = bs::KlemsBasis(incident.cast<std::string>(), below);
                out.insert(out.end(), b.begin(), b.end());
            }
        } else {
            out = incident.cast<std::vector<bs::IncidentDirection>>();
        }
    } else {
        const std::vector<double> thetas = RealVector(theta_deg, "theta_deg");
        const std::vector<double> phis = RealVector(phi_deg, "phi_deg");
        for (bool below : sides) {
            for (double t : thetas) {
                for (double p : phis) out.push_back(bs::IncidentDirection{t, p, below});
            }
        }
    }
    for (const auto& d : out) d.Validate();
    return out;
}

bs::OutgoingGrid GridOf(py::handle resolution) {
    const std::vector<double> r = RealVector(resolution, "resolution");
    if (r.empty() || r.size() > 2) ThrowValue("resolution", "expected N or (W, H)");
    const double w = r[0], h = r.size() == 2 ? r[1] : r[0];
    if (w < 1 || h < 1 || w != std::floor(w) || h != std::floor(h) || w > 8192 || h > 8192) {
        ThrowValue("resolution", "bins per side must be whole, 1..8192");
    }
    return bs::OutgoingGrid{int(w), int(h)};
}

bs::Material MaterialOf(py::handle material) {
    if (py::isinstance<bs::Material>(material)) return material.cast<bs::Material>();
    if (py::isinstance<py::str>(material)) return bs::Material::Parse(material.cast<std::string>());
    ThrowValue("material", "expected a spec such as 'dielectric:1.5' or a bsdf.Material");
}

// Embree's set-up turns on flush-to-zero and denormals-are-zero in every
// thread that traces (DEPS.md pitfall 2), the calling one included; Python
// code after simulate() must get IEEE arithmetic back, so the calling
// thread's floating-point mode is restored when the run ends.
class FloatModeGuard {
  public:
#if defined(__SSE2__)
    FloatModeGuard() : csr_(_mm_getcsr()) {}
    ~FloatModeGuard() { _mm_setcsr(csr_); }

  private:
    unsigned csr_;
#endif
};

// Bridges the library's callbacks into Python: Ctrl-C (and any exception
// the Python callback raises) is thrown from the callback, which the library
// calls from this thread between passes, so the run unwinds cleanly.
struct Callbacks {
    py::object progress, note;
    void Progress(const bs::Progress& p) const {
        py::gil_scoped_acquire acquire;
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        if (progress.is_none()) return;
        py::dict d;
        d["slice"] = p.slice;
        d["slices"] = p.slices;
        d["samples"] = p.samples;
        d["samples_max"] = p.samples_max;
        d["relative_error"] = p.relative_error;
        d["seconds"] = p.seconds;
        d["wave"] = p.wave;
        d["fraction"] =
            std::min(1.0, (double(p.slice) +
                           double(p.samples) / double(std::max<std::uint64_t>(p.samples_max, 1))) /
                              double(std::max<std::size_t>(p.slices, 1)));
        progress(d);
    }
    void Note(const std::string& line) const {
        if (note.is_none()) return;
        py::gil_scoped_acquire acquire;
        note(line);
    }
};

TablePtr Simulate(py::handle geometry, py::handle material, const std::string& mode,
                  py::handle theta_deg, py::handle phi_deg, py::handle incident,
                  const std::string& side, py::handle resolution, py::handle wavelengths_nm,
                  double samples, double target_error, double time_budget_s, std::uint64_t seed,
                  int max_depth, double crease_deg, std::optional<std::string> boundary,
                  const std::string& normalise, const std::string& backend,
                  const std::string& device, int threads, const std::string& coherence,
                  double coherence_sigma_um, const std::string& integrator, int subsamples,
                  bool share_visibility, py::object progress, py::object note) {
    bs::SimulationOptions o;
    o.mode = bs::ParseMode(mode);
    o.incident = IncidentOf(incident, theta_deg, phi_deg, side);
    o.grid = GridOf(resolution);
    if (!(samples >= 1.0) || samples > 1e13 || !std::isfinite(samples)) {
        ThrowValue("samples", fmt::format("{}: allowed 1..1e13", samples));
    }
    o.samples = static_cast<std::uint64_t>(std::llround(samples));
    o.target_error = target_error;
    o.time_budget_s = time_budget_s;
    o.seed = seed;
    o.max_depth = max_depth;
    o.crease_deg = crease_deg;
    if (boundary) o.boundary = bs::ParseBoundary(*boundary);
    o.normalisation = bs::ParseNormalisation(normalise);
    o.backend = bs::ParseBackend(backend);
    o.opencl_device = device;
    o.threads = threads;
    if (!wavelengths_nm.is_none()) {
        if (PyLong_Check(wavelengths_nm.ptr())) {  // N equal bands over 380-780 nm
            const long n = wavelengths_nm.cast<long>();
            if (n < 1 || n > 1000) ThrowValue("wavelengths_nm", "a band count must be 1..1000");
            o.wavelengths_nm = spectral::SpectralSampling::Uniform(std::size_t(n)).wavelengths_nm();
        } else {
            o.wavelengths_nm = RealVector(wavelengths_nm, "wavelengths_nm");
        }
    }
    o.wave.coherence_sigma_um =
        coherence_sigma_um >= 0.0 ? coherence_sigma_um : bs::ParseCoherence(coherence);
    o.wave.integrator = bs::ParseWaveIntegrator(integrator);
    o.wave.direction_subsamples = subsamples;
    o.wave.share_visibility = share_visibility;
    if (target_error > 0.0) o.wave.target_error = target_error;
    if (time_budget_s > 0.0) o.wave.time_budget_s = time_budget_s;
    o.command_line = "microscatter.bsdf.simulate (Python)";
    bs::ValidateOptions(o);
    const bs::Material mat = MaterialOf(material);
    const std::shared_ptr<const microgeom::Mesh> mesh = MeshOf(geometry, "geometry");

    const auto callbacks = std::make_shared<Callbacks>(Callbacks{progress, note});
    o.progress = [callbacks](const bs::Progress& p) { callbacks->Progress(p); };
    o.note = [callbacks](const std::string& line) { callbacks->Note(line); };
    bs::BsdfTable table;
    {
        py::gil_scoped_release release;
        const FloatModeGuard float_mode;
        table = bs::Simulate(*mesh, mat, o);
    }
    return std::make_shared<Table>(std::move(table));
}

}  // namespace

void BindBsdf(py::module_& m) {
    py::class_<bs::IncidentDirection>(m, "IncidentDirection", R"doc(
An incident direction wi (toward the light): theta_deg in [0, 90) from the
normal of the side the light is on, phi_deg the azimuth from +x toward +y,
from_below: the light comes from z < 0 (inside a dielectric sheet).)doc")
        .def(py::init([](double theta_deg, double phi_deg, bool from_below) {
                 bs::IncidentDirection d{theta_deg, phi_deg, from_below};
                 d.Validate();
                 return d;
             }),
             py::arg("theta_deg"), py::arg("phi_deg") = 0.0, py::arg("from_below") = false)
        .def_readonly("theta_deg", &bs::IncidentDirection::theta_deg)
        .def_readonly("phi_deg", &bs::IncidentDirection::phi_deg)
        .def_readonly("from_below", &bs::IncidentDirection::from_below)
        .def(
            "direction",
            [](const bs::IncidentDirection& d) {
                const bs::Direction v = d.ToDirection();
                DoubleArray a(3);
                a.mutable_data()[0] = v.x;
                a.mutable_data()[1] = v.y;
                a.mutable_data()[2] = v.z;
                return a;
            },
            "The unit vector wi.")
        .def("__repr__", [](const bs::IncidentDirection& d) {
            return fmt::format("IncidentDirection(theta_deg={}, phi_deg={}, from_below={})",
                               d.theta_deg, d.phi_deg, d.from_below ? "True" : "False");
        });

    py::class_<bs::Material>(m, "Material", R"doc(
The material below the microgeometry surface. Material(spec):
  dielectric:1.5, dielectric:bk7, dielectric:water, dielectric:sellmeier:...
  conductor:1.2+7.1i, conductor:gold
  mirror:0.7 (R in [0, 1])
optionally "@N" for the outside medium ("dielectric:1.5@1.33").)doc")
        .def(py::init(&bs::Material::Parse), py::arg("spec"))
        .def_property_readonly("spec", &bs::Material::spec)
        .def("describe", &bs::Material::Describe)
        .def("__repr__",
             [](const bs::Material& mat) { return "<Material " + mat.Describe() + ">"; });

    py::class_<Table, TablePtr>(m, "Table", R"doc(
A tabulated BSDF: slices per incident direction and wavelength, each with
both hemispheres of W×H outgoing bins (C5 Eq 11: pixel (i, j) covers
direction cosines x in [-1 + 2i/W, -1 + 2(i+1)/W], y from +1 at row 0;
projected solid angle 4/(WH)), values in 1/sr. Read-only.)doc")
        .def_property_readonly(
            "incident", [](Table& t) { return t.table().incident; },
            "The incident directions (list of IncidentDirection).")
        .def_property_readonly("wavelengths_nm",
                               [](Table& t) {
                                   DoubleArray a(py::ssize_t(t.table().wavelengths_nm.size()));
                                   std::copy(t.table().wavelengths_nm.begin(),
                                             t.table().wavelengths_nm.end(), a.mutable_data());
                                   return a;
                               })
        .def_property_readonly("width", [](Table& t) { return t.table().grid.width; })
        .def_property_readonly("height", [](Table& t) { return t.table().grid.height; })
        .def_property_readonly(
            "shape",
            [](Table& t) {
                const bs::BsdfTable& b = t.table();
                return py::make_tuple(b.incident.size(), 2, b.grid.height, b.grid.width,
                                      b.wavelengths_nm.size());
            },
            "(incident, hemisphere, H, W, wavelength).")
        .def_property_readonly(
            "energy", [](Table& t) { return EnergyDict(t.table(), false); },
            "Where the incident flux went, per term: dict name -> (incident, wavelength) "
            "fractions (reflected_direct, reflected_indirect, transmitted_direct, "
            "transmitted_indirect, absorbed, lost_sideways, lost_depth, missed, not_traced).")
        .def_property_readonly(
            "energy_standard_error", [](Table& t) { return EnergyDict(t.table(), true); },
            "Standard errors of `energy`, same layout.")
        .def_property_readonly("metadata",
                               [](Table& t) { return MetadataDict(t.table().metadata); })
        .def_property_readonly(
            "notes", [](Table& t) { return Lines(t.table().metadata.notes); },
            "The generator's choices and warnings, one line each.")
        .def("slice", &SliceArray, py::arg("incident_index"), py::kw_only(),
             py::arg("wavelength_index") = py::none(), py::arg("term") = "direct",
             py::arg("normalised") = false, R"doc(
The slices of one incident direction as float32 of shape (hemisphere, H, W,
wavelength): hemisphere 0 the upper (BRDF), 1 the lower (BTDF).
term: "direct", "indirect", "standard_error", "coherent" (WS/WM) or "value"
(direct + indirect). A read-only VIEW of the table's memory (no copy) when it
is one stored term at one wavelength (wavelength_index given, or the table
has one) and not normalised; otherwise a copy. normalised: times each
slice's normalisation factor (the table's normalisation).)doc")
        .def(
            "slice_info",
            [](Table& t, long long i, long long l) {
                const bs::BsdfTable& b = t.table();
                return SliceInfo(b.At(CheckIndex(i, b.incident.size(), "incident_index"),
                                      CheckIndex(l, b.wavelengths_nm.size(), "wavelength_index")));
            },
            py::arg("incident_index"), py::arg("wavelength_index") = 0,
            "Samples, rays, seconds, relative errors, normalisation and wave terms of a slice.")
        .def(
            "eval",
            [](Table& t, py::handle wi, py::handle wo, py::handle wl) {
                return Evaluate(t, wi, wo, wl, false);
            },
            py::arg("wi"), py::arg("wo"), py::arg("wavelength_nm") = 550.0, R"doc(
f_s(wi, wo, λ) in 1/sr (bilinear over the bins, interpolated between incident
directions, linear in wavelength). wi, wo: unit vectors (3,) or (N, 3) (one
may be a single row); wavelength_nm scalar or (N,). Returns (N,) float64 (a
scalar for two (3,)). The GIL is released.)doc")
        .def(
            "pdf",
            [](Table& t, py::handle wi, py::handle wo, py::handle wl) {
                return Evaluate(t, wi, wo, wl, true);
            },
            py::arg("wi"), py::arg("wo"), py::arg("wavelength_nm") = 550.0,
            "Density of `sample` per unit solid angle; arguments as `eval`.")
        .def("sample", &Sample, py::arg("wi"), py::arg("u"), py::arg("wavelength_nm") = 550.0,
             R"doc(
Draw wo ∝ f·|cos θo| of the slice nearest wi and λ; u in [0, 1)³, (3,) or
(N, 3). Returns a dict: wo (N, 3), pdf (N,) per sr, weight (N,) =
f·|cos θo| / pdf, valid (N,) bool (False where the slice holds no energy).)doc")
        .def(
            "save", [](Table& t, const std::string& path) { bs::WriteBsdfFile(path, t.table()); },
            py::arg("path"), "Write the table as a .bsdf file (atomically).")
        .def("__repr__", [](Table& t) {
            const bs::BsdfTable& b = t.table();
            return fmt::format("<bsdf.Table {} incident x {} wavelengths, {}x{} bins, mode {}>",
                               b.incident.size(), b.wavelengths_nm.size(), b.grid.width,
                               b.grid.height, bs::ModeName(b.metadata.mode));
        });

    m.def(
        "open",
        [](const std::string& path, bool summary) {
            bs::BsdfTable table;
            {
                py::gil_scoped_release release;
                table = summary ? bs::ReadBsdfSummary(path) : bs::ReadBsdfFile(path);
            }
            return std::make_shared<Table>(std::move(table));
        },
        py::arg("path"), py::arg("summary") = false, R"doc(
Read a .bsdf file (docs/formats/bsdf.md) as a Table. summary=True reads the
metadata, directions and energy terms only (no bins: no slices, eval).
OSError if it cannot be read; microscatter.DataError (a ValueError) naming
the file and what is wrong if it is not a BSDF file of a supported version.)doc");

    m.def("simulate", &Simulate, py::arg("geometry"), py::arg("material") = "dielectric:1.5",
          py::kw_only(), py::arg("mode") = "auto", py::arg("theta_deg") = 0.0,
          py::arg("phi_deg") = 0.0, py::arg("incident") = py::none(), py::arg("side") = "above",
          py::arg("resolution") = 128, py::arg("wavelengths_nm") = py::none(),
          py::arg("samples") = 5e6, py::arg("target_error") = 0.0, py::arg("time_budget_s") = 0.0,
          py::arg("seed") = 1, py::arg("max_depth") = 100, py::arg("crease_deg") = 30.0,
          py::arg("boundary") = py::none(), py::arg("normalise") = "none",
          py::arg("backend") = "auto", py::arg("device") = "", py::arg("threads") = 0,
          py::arg("coherence") = "sun", py::arg("coherence_sigma_um") = -1.0,
          py::arg("integrator") = "auto", py::arg("subsamples") = 0,
          py::arg("share_visibility") = false, py::arg("progress") = py::none(),
          py::arg("note") = py::none(), R"doc(
Tabulate the BSDF of a microgeometry (as `bsdfgen run`); returns a Table.

geometry        microgeom.Mesh, or a procedural spec KIND[:key=value,...] with
                microgeom.generate's keywords, e.g. "sinusoid:amplitude_um=1"
material        dielectric:N (1.5, bk7, water, ...), conductor:N+Ki (1.2+7.1i,
                gold, ...), mirror:R; @N sets the outside medium
                (default dielectric:1.5), or a bsdf.Material
mode            auto: the cheapest adequate mode; GS or GM: geometric optics,
                first interaction only or all; WS: the first bounce by scalar
                diffraction (Kirchhoff, ray-traced shadowing and masking); WM:
                WS plus GM's multiple scattering (the thesis' model)
                (default auto)
theta_deg       incident polar angles (deg), scalar or list, [0, 90) (default 0)
phi_deg         incident azimuths (deg), scalar or list (default 0); every
                theta x phi pair is one incident direction
incident        instead: a list of IncidentDirection, or an angle basis name
                klems-full (145), klems-half (73), klems-quarter (41)
side            light from above, below (inside the material) or both
                (default above)
resolution      outgoing bins per hemisphere: N or (W, H) (C5 Eq 11)
                (default 128)
wavelengths_nm  list of wavelengths (nm), or an int N for N equal bands over
                380-780 nm; default: 550 nm for a wavelength-independent
                material, else the default spectral bands
samples         paths per slice, at most (default 5e6)
target_error    stop a slice once the relative standard error of its DSSF and
                of its peak bins is below this (0: off); WS/WM: the relative L2
                error the first bounce's integrator must meet (0: 0.01)
time_budget_s   seconds per slice at most (0: off; WS/WM: 600)
seed            random seed (default 1)
max_depth       interactions before a path counts as lost (default 100)
crease_deg      shading normals: smooth across edges whose faces meet within
                this angle (deg), sharp elsewhere; 0: flat facets (default 30)
boundary        periodic or open; default: periodic when the patch tiles
normalise       none (raw) or dssf (scale each slice so reflected +
                transmitted = 1, as the thesis does) (default none)
backend         auto, embree or opencl (default auto)
device          OpenCL device: P:D or part of its name
threads         Embree threads (0: all)
coherence       WS/WM: Gaussian coherence window: sun (sigma = 50/6 um), none,
                or a sigma such as 8.3um (default sun)
coherence_sigma_um  WS/WM: the window's sigma in um instead (-1: unset)
integrator      WS/WM: facet, orders, mc or auto (default auto)
subsamples      WS/WM: directions per bin axis (0: automatic)
share_visibility  WS/WM: trace visibility for every other bin (about 3x fewer
                rays, errors of a few 1e-3 at silhouettes)
progress        callable(dict) after every pass: slice, slices, samples,
                samples_max, relative_error, seconds, wave, fraction (0..1)
note            callable(str) with each of the run's choices and warnings
Ctrl-C (KeyboardInterrupt) or an exception raised by a callback stops the run
between passes and propagates; nothing is returned. ValueError naming the
option for a bad value; microscatter.BackendError if the backend fails.)doc");
}

}  // namespace microscatter::python
