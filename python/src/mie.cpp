// microscatter.mie: Lorenz–Mie spheres (mie/sphere.h), lognormal size
// distributions and bulk properties (mie/distribution.h), presets and the
// inverse fit of µ′s spectra (mie/fit.h, mie/presets.h). The sphere functions
// are vectorised: each element is one call of the library function, so the
// numbers are those of the C++ API and of `mie-fit sphere`.
#include <fmt/format.h>
#include <pybind11/complex.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "arrays.h"
#include "bindings.h"
#include "microscatter/core/error.h"
#include "microscatter/core/text_table.h"
#include "microscatter/mie/distribution.h"
#include "microscatter/mie/fit.h"
#include "microscatter/mie/presets.h"
#include "microscatter/mie/sphere.h"
#include "microscatter/spectral/ior.h"

namespace microscatter::python {

namespace mie = microscatter::mie;
namespace sp = microscatter::spectral;

namespace {

std::vector<py::ssize_t> ShapeOf(const py::array& a) {
    return std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim());
}

// m and x broadcast together.
struct SphereArgs {
    ComplexArray m;
    DoubleArray x;
    std::vector<py::ssize_t> shape;
    py::ssize_t size() const { return x.size(); }
};
SphereArgs BroadcastSphere(py::handle m, py::handle x) {
    SphereArgs a;
    a.m = ComplexArrayOf(m, "m");
    a.x = RealArray(x, "x");
    a.shape = BroadcastShape({a.m, a.x}, "m, x");
    a.m = BroadcastTo(a.m, a.shape);
    a.x = BroadcastTo(a.x, a.shape);
    return a;
}

py::dict Efficiencies(py::handle m_in, py::handle x_in) {
    const SphereArgs a = BroadcastSphere(m_in, x_in);
    DoubleArray qext(a.shape), qsca(a.shape), qabs(a.shape), qback(a.shape), g(a.shape);
    py::array_t<int> terms(a.shape);
    {
        py::gil_scoped_release release;
        for (py::ssize_t i = 0; i < a.size(); ++i) {
            const mie::MieEfficiencies q = mie::SphereEfficiencies(a.m.data()[i], a.x.data()[i]);
            qext.mutable_data()[i] = q.qext;
            qsca.mutable_data()[i] = q.qsca;
            qabs.mutable_data()[i] = q.qabs;
            qback.mutable_data()[i] = q.qback;
            g.mutable_data()[i] = q.g;
            terms.mutable_data()[i] = q.terms;
        }
    }
    py::dict d;
    d["qext"] = qext;
    d["qsca"] = qsca;
    d["qabs"] = qabs;
    d["qback"] = qback;
    d["g"] = g;
    d["terms"] = terms;
    return d;
}

std::vector<double> MuOf(py::handle mu) {
    std::vector<double> v = RealVector(mu, "mu");
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (v[i] < -1.0 || v[i] > 1.0) {
            ThrowValue("mu", fmt::format("element {} is {} (cos θ must lie in [-1, 1])", i, v[i]));
        }
    }
    return v;
}

py::dict Amplitudes(py::handle m_in, py::handle x_in, py::handle mu_in) {
    const SphereArgs a = BroadcastSphere(m_in, x_in);
    const std::vector<double> mu = MuOf(mu_in);
    std::vector<py::ssize_t> shape = a.shape;
    shape.push_back(static_cast<py::ssize_t>(mu.size()));
    ComplexArray s1(shape), s2(shape);
    {
        py::gil_scoped_release release;
        for (py::ssize_t i = 0; i < a.size(); ++i) {
            const auto s = mie::SphereAmplitudes(a.m.data()[i], a.x.data()[i], mu);
            for (std::size_t k = 0; k < mu.size(); ++k) {
                s1.mutable_data()[std::size_t(i) * mu.size() + k] = s[k].s1;
                s2.mutable_data()[std::size_t(i) * mu.size() + k] = s[k].s2;
            }
        }
    }
    py::dict d;
    d["S1"] = s1;
    d["S2"] = s2;
    return d;
}

DoubleArray Phase(py::handle m_in, py::handle x_in, py::handle mu_in) {
    const SphereArgs a = BroadcastSphere(m_in, x_in);
    const std::vector<double> mu = MuOf(mu_in);
    std::vector<py::ssize_t> shape = a.shape;
    shape.push_back(static_cast<py::ssize_t>(mu.size()));
    DoubleArray p(shape);
    {
        py::gil_scoped_release release;
        for (py::ssize_t i = 0; i < a.size(); ++i) {
            const auto v = mie::PhaseFunction(a.m.data()[i], a.x.data()[i], mu);
            std::copy(v.begin(), v.end(), p.mutable_data() + std::size_t(i) * mu.size());
        }
    }
    return p;
}

py::dict CrossSections(py::handle n_particle, py::handle n_host, py::handle radius_um,
                       py::handle wavelength_nm) {
    ComplexArray np = ComplexArrayOf(n_particle, "n_particle");
    ComplexArray nh = ComplexArrayOf(n_host, "n_host");
    DoubleArray r = RealArray(radius_um, "radius_um");
    DoubleArray wl = RealArray(wavelength_nm, "wavelength_nm");
    const auto shape =
        BroadcastShape({np, nh, r, wl}, "n_particle, n_host, radius_um, wavelength_nm");
    np = BroadcastTo(np, shape);
    nh = BroadcastTo(nh, shape);
    r = BroadcastTo(r, shape);
    wl = BroadcastTo(wl, shape);
    DoubleArray ext(shape), sca(shape), abs(shape), g(shape);
    {
        py::gil_scoped_release release;
        for (py::ssize_t i = 0; i < r.size(); ++i) {
            const mie::CrossSections c =
                mie::SphereCrossSections(np.data()[i], nh.data()[i], r.data()[i], wl.data()[i]);
            ext.mutable_data()[i] = c.ext_um2;
            sca.mutable_data()[i] = c.sca_um2;
            abs.mutable_data()[i] = c.abs_um2;
            g.mutable_data()[i] = c.g;
        }
    }
    py::dict d;
    d["ext_um2"] = ext;
    d["sca_um2"] = sca;
    d["abs_um2"] = abs;
    d["g"] = g;
    return d;
}

mie::LognormalMode MakeMode(const std::string& name, double v, double mean_um, double std_um,
                            py::handle index) {
    mie::LognormalMode m;
    m.name = name;
    m.index = index.is_none() ? mie::DefaultIndexForMode(name) : IorOf(index, "index");
    m.volume_fraction = v;
    m.mean_um = mean_um;
    m.std_um = std_um;
    mie::ValidateMode(m);
    return m;
}

// f(mode, r) over an array of radii.
template <typename F>
DoubleArray OverRadii(const mie::LognormalMode& mode, py::handle radius_um, F f) {
    const DoubleArray r = RealArray(radius_um, "radius_um");
    DoubleArray out(ShapeOf(r));
    for (py::ssize_t i = 0; i < r.size(); ++i) out.mutable_data()[i] = f(mode, r.data()[i]);
    return out;
}

// The host as mie-fit chooses it: water by default, extrapolated beyond Quan
// & Fry's 400–700 nm as C2 does (with a note); a given host is strict unless
// extrapolate.
struct Host {
    std::shared_ptr<const sp::IorModel> model;
    std::string note;
};
Host MakeHost(py::handle host, bool extrapolate, const std::vector<double>& wavelengths_nm) {
    Host h;
    if (!host.is_none()) {
        h.model = IorOf(host, "host", extrapolate);
        return h;
    }
    sp::IorParseOptions options;
    options.allow_extrapolation = extrapolate;
    std::shared_ptr<sp::IorModel> water = sp::ParseIorSpec("water", options);
    bool outside = false;
    for (double w : wavelengths_nm) outside = outside || !water->InDomain(w);
    if (outside && !extrapolate) {
        water->set_extrapolation_allowed(true);
        h.note = fmt::format(
            "host {} is extrapolated outside its fitted range {}–{} nm (as in C2); give host= "
            "to choose another model",
            water->name(), water->min_nm(), water->max_nm());
    }
    h.model = water;
    return h;
}

struct BulkOutput {
    DoubleArray wavelength_nm, mus_per_cm, mua_per_cm, g, mus_prime_per_cm, quadrature_error;
    DoubleArray mode_mus_prime_per_cm;  // wavelengths × modes
    std::vector<int> radius_points;
    bool converged = true;
    double truncated_volume_fraction = 0.0;
    std::string host;
    std::vector<std::string> notes;
};

BulkOutput Bulk(const std::vector<mie::LognormalMode>& modes, py::handle wavelengths_nm,
                py::handle host_in, bool extrapolate, double relative_tolerance, int min_points,
                int max_points, double min_radius_um, double max_radius_um) {
    if (modes.empty()) ThrowValue("modes", "give at least one mie.Mode");
    const std::vector<double> wl = RealVector(wavelengths_nm, "wavelengths_nm");
    const Host host = MakeHost(host_in, extrapolate, wl);
    mie::BulkOptions options;
    options.relative_tolerance = relative_tolerance;
    options.min_points = min_points;
    options.max_points = max_points;
    options.min_radius_um = min_radius_um;
    options.max_radius_um = max_radius_um;
    mie::BulkResult r;
    {
        py::gil_scoped_release release;
        r = mie::ComputeBulkProperties(modes, *host.model, wl, options);
    }
    const auto n = static_cast<py::ssize_t>(r.spectrum.size());
    BulkOutput out;
    out.wavelength_nm = DoubleArray(n);
    out.mus_per_cm = DoubleArray(n);
    out.mua_per_cm = DoubleArray(n);
    out.g = DoubleArray(n);
    out.mus_prime_per_cm = DoubleArray(n);
    out.quadrature_error = DoubleArray(n);
    out.mode_mus_prime_per_cm = DoubleArray({n, static_cast<py::ssize_t>(modes.size())});
    for (py::ssize_t i = 0; i < n; ++i) {
        const mie::BulkProperties& b = r.spectrum[std::size_t(i)];
        out.wavelength_nm.mutable_data()[i] = b.wavelength_nm;
        out.mus_per_cm.mutable_data()[i] = b.mus_per_cm;
        out.mua_per_cm.mutable_data()[i] = b.mua_per_cm;
        out.g.mutable_data()[i] = b.g;
        out.mus_prime_per_cm.mutable_data()[i] = b.mus_prime_per_cm;
        out.quadrature_error.mutable_data()[i] = b.quadrature_error;
        std::copy(b.mode_mus_prime_per_cm.begin(), b.mode_mus_prime_per_cm.end(),
                  out.mode_mus_prime_per_cm.mutable_data() + std::size_t(i) * modes.size());
    }
    out.radius_points = r.radius_points;
    out.converged = r.converged;
    out.truncated_volume_fraction = r.truncated_volume_fraction;
    out.host = host.model->name();
    if (!host.note.empty()) out.notes.push_back(host.note);
    if (!r.converged) {
        const std::string w =
            fmt::format("the radius quadrature did not reach {} everywhere", relative_tolerance);
        out.notes.push_back(w);
        if (PyErr_WarnEx(PyExc_RuntimeWarning, w.c_str(), 1) != 0) throw py::error_already_set();
    }
    return out;
}

// A spectrum from arrays goes through the same checks as a CSV file
// (MeasuredSpectrum::FromTable), row by row.
mie::MeasuredSpectrum SpectrumFromArrays(py::handle wavelength_nm, py::handle mus_prime_per_cm,
                                         py::handle sigma_per_cm, bool per_mm,
                                         const std::string& source) {
    const std::vector<double> wl = RealVector(wavelength_nm, "wavelength_nm");
    const std::vector<double> mus = RealVector(mus_prime_per_cm, "mus_prime_per_cm");
    std::vector<double> sigma;
    if (!sigma_per_cm.is_none()) sigma = RealVector(sigma_per_cm, "sigma_per_cm");
    if (mus.size() != wl.size()) {
        ThrowValue("mus_prime_per_cm",
                   fmt::format("{} values for {} wavelengths", mus.size(), wl.size()));
    }
    if (!sigma.empty() && sigma.size() != wl.size()) {
        ThrowValue("sigma_per_cm",
                   fmt::format("{} values for {} wavelengths", sigma.size(), wl.size()));
    }
    TextTable table;
    table.source = source;
    for (std::size_t i = 0; i < wl.size(); ++i) {
        std::vector<double> row{wl[i], mus[i]};
        if (!sigma.empty()) row.push_back(sigma[i]);
        table.rows.push_back(std::move(row));
        table.line_numbers.push_back(i + 1);
    }
    try {
        return mie::MeasuredSpectrum::FromTable(table, per_mm);
    } catch (const DataError& e) {
        throw InvalidArgument(e.what());  // bad values given by the caller, not a bad file
    }
}

mie::FitMethod ParseMethod(const std::string& method) {
    if (method == "ceres") return mie::FitMethod::kCeres;
    if (method == "nelder-mead") return mie::FitMethod::kNelderMead;
    ThrowValue("method", fmt::format("'{}': expected ceres or nelder-mead", method));
}

mie::RobustLoss ParseLoss(const std::string& loss) {
    if (loss == "none") return mie::RobustLoss::kNone;
    if (loss == "huber") return mie::RobustLoss::kHuber;
    if (loss == "cauchy") return mie::RobustLoss::kCauchy;
    if (loss == "soft-l1") return mie::RobustLoss::kSoftL1;
    ThrowValue("loss", fmt::format("'{}': expected none, huber, cauchy or soft-l1", loss));
}

struct FitOutput : mie::FitResult {
    std::vector<mie::LognormalMode> fitted;  // the chosen minimum as modes
    std::vector<std::string> notes;
    std::string host;
};

// The guesses as mie-fit builds them: the preset's modes, each replaced by the
// given mode of the same name (index kept) or followed by it.
std::vector<mie::LognormalMode> Guesses(const std::optional<std::string>& preset,
                                        const std::vector<mie::LognormalMode>& modes) {
    std::vector<mie::LognormalMode> guess;
    if (preset) guess = mie::FindPreset(*preset).modes;
    for (const auto& m : modes) {
        bool replaced = false;
        for (auto& g : guess) {
            if (g.name == m.name) {
                g.volume_fraction = m.volume_fraction;
                g.mean_um = m.mean_um;
                g.std_um = m.std_um;
                replaced = true;
            }
        }
        if (!replaced) guess.push_back(m);
    }
    if (guess.empty()) ThrowValue("guess", "give preset= or at least one mie.Mode");
    return guess;
}

FitOutput Fit(py::object spectrum_in, const std::vector<mie::LognormalMode>& modes,
              const std::optional<std::string>& preset, py::handle host_in, bool extrapolate,
              const std::string& method, int starts, std::uint64_t seed, double min_cv,
              double max_cv, double mean_range, bool fix_v, const std::string& loss,
              double loss_scale, double quadrature_tolerance, int max_iterations, bool per_mm) {
    mie::FitOptions options;
    options.method = ParseMethod(method);
    options.starts = starts;
    options.seed = seed;
    options.min_cv = min_cv;
    options.max_cv = max_cv;
    options.mean_range = mean_range;
    options.fix_volume_fractions = fix_v;
    options.loss = ParseLoss(loss);
    options.loss_scale = loss_scale;
    options.quadrature_tolerance = quadrature_tolerance;
    options.max_iterations = max_iterations;
    const std::vector<mie::LognormalMode> guess = Guesses(preset, modes);

    mie::MeasuredSpectrum spectrum;
    if (py::isinstance<py::str>(spectrum_in) || py::hasattr(spectrum_in, "__fspath__")) {
        const std::string path = py::str(py::module_::import("os").attr("fspath")(spectrum_in));
        spectrum = mie::MeasuredSpectrum::ReadCsv(path, per_mm);
    } else if (py::isinstance<mie::MeasuredSpectrum>(spectrum_in)) {
        spectrum = spectrum_in.cast<mie::MeasuredSpectrum>();
    } else {
        ThrowValue("spectrum", "expected a path to a CSV file or a mie.Spectrum");
    }
    const Host host = MakeHost(host_in, extrapolate, spectrum.wavelength_nm);

    FitOutput out;
    {
        py::gil_scoped_release release;
        static_cast<mie::FitResult&>(out) = mie::FitSpectrum(spectrum, guess, *host.model, options);
    }
    for (std::size_t k = 0; k < out.modes.size(); ++k) {
        mie::LognormalMode m = guess[k];
        m.volume_fraction = out.modes[k].v;
        m.mean_um = out.modes[k].mean_um;
        m.std_um = out.modes[k].std_um;
        out.fitted.push_back(m);
    }
    out.host = host.model->name();
    if (!host.note.empty()) out.notes.push_back(host.note);
    const py::object category = py::module_::import("microscatter._errors").attr("FitWarning");
    std::vector<std::string> warnings = out.warnings;
    if (!out.converged) {
        warnings.push_back("the fit did not converge (" + out.solver_message +
                           "); the results so far are reported");
    }
    for (const auto& w : warnings) {
        if (PyErr_WarnEx(category.ptr(), w.c_str(), 1) != 0) throw py::error_already_set();
    }
    return out;
}

DoubleArray VectorArray(const std::vector<double>& v) {
    DoubleArray a(static_cast<py::ssize_t>(v.size()));
    std::copy(v.begin(), v.end(), a.mutable_data());
    return a;
}

}  // namespace

void BindMie(py::module_& m) {
    m.def("term_count", py::vectorize(&mie::WiscombeTermCount), py::arg("x"),
          "Wiscombe's (1980) number of series terms for size parameter x.");
    m.def("efficiencies", &Efficiencies, py::arg("m"), py::arg("x"), R"doc(
Efficiencies of a homogeneous sphere (Bohren & Huffman Eqs 4.61, 4.62, 4.74).

m: relative refractive index n + ik (k >= 0 absorbs; n - ik is read as the
   same sphere), complex scalar or array.
x: size parameter 2π r n_host / λ, in (0, 2e5], scalar or array.
m and x broadcast together. Returns a dict of arrays of that shape: qext,
qsca, qabs, qback (efficiencies, cross section over π r²), g (asymmetry
parameter <cos θ>) and terms (int, the series length N). The GIL is released.)doc");
    m.def("amplitudes", &Amplitudes, py::arg("m"), py::arg("x"), py::arg("mu"), R"doc(
Scattering amplitudes S1 (perpendicular) and S2 (parallel) at cos θ = mu.

m, x broadcast as in `efficiencies`; mu is 1-D in [-1, 1]. Returns a dict
{"S1", "S2"} of complex arrays of shape broadcast(m, x).shape + (len(mu),),
in the exp(-iωt) convention (MIEV0 and miepython print their conjugates),
normalised so that Qext = 4 Re S(0) / x².)doc");
    m.def("phase_function", &Phase, py::arg("m"), py::arg("x"), py::arg("mu"),
          "Phase function p(cos θ) per sr, (|S1|² + |S2|²)/(2π x² Qsca); shape as "
          "`amplitudes`.");
    m.def(
        "coefficients",
        [](std::complex<double> mm, double x) {
            const mie::MieCoefficients c = mie::ComputeMieCoefficients(mm, x);
            py::dict d;
            ComplexArray a(static_cast<py::ssize_t>(c.a.size())),
                b(static_cast<py::ssize_t>(c.b.size()));
            std::copy(c.a.begin(), c.a.end(), a.mutable_data());
            std::copy(c.b.begin(), c.b.end(), b.mutable_data());
            d["a"] = a;
            d["b"] = b;
            d["small_particle_series"] = c.small_particle_series;
            return d;
        },
        py::arg("m"), py::arg("x"),
        "Mie coefficients a_n, b_n for n = 1..N (a[0] is a_1), Bohren & Huffman Eq 4.88.");
    m.def("cross_sections", &CrossSections, py::arg("n_particle"), py::arg("n_host"),
          py::arg("radius_um"), py::arg("wavelength_nm"), R"doc(
Cross sections (µm²) of one sphere of radius_um in a host n_host at a vacuum
wavelength_nm; an absorbing host follows Frisvad et al. (2007) Eqs 21-24.
Arguments broadcast together; returns a dict of arrays ext_um2, sca_um2,
abs_um2, g.)doc");

    py::class_<mie::LognormalMode>(m, "Mode", R"doc(
One lognormal mode of a particle type by volume frequency (C2 Eqs 3-4).

Mode(name, v, mean_um, std_um, index=None): v the volume fraction in [0, 1),
mean_um and std_um the volume-weighted mean and standard deviation of the
radius (µm). index: the particles' refractive index (spectral.Ior, number or
spec string); None gives the default for the name (casein 1.503, fat 1.462,
oilN 1.50, else the name as a spec).)doc")
        .def(py::init(&MakeMode), py::arg("name"), py::arg("v"), py::arg("mean_um"),
             py::arg("std_um"), py::arg("index") = py::none())
        .def_static(
            "from_number",
            [](const std::string& name, double number_per_um3, double number_mean_um,
               double number_std_um, py::handle index) {
                return mie::ModeFromNumberDistribution(
                    name, index.is_none() ? mie::DefaultIndexForMode(name) : IorOf(index, "index"),
                    number_per_um3, number_mean_um, number_std_um);
            },
            py::arg("name"), py::arg("number_per_um3"), py::arg("number_mean_um"),
            py::arg("number_std_um"), py::arg("index") = py::none(),
            "A mode from its number distribution: density (µm⁻³), mean and std (µm).")
        .def_readonly("name", &mie::LognormalMode::name)
        .def_property_readonly("index",
                               [](const mie::LognormalMode& mode) {
                                   return std::const_pointer_cast<sp::IorModel>(mode.index);
                               })
        .def_readonly("v", &mie::LognormalMode::volume_fraction, "Volume fraction.")
        .def_readonly("mean_um", &mie::LognormalMode::mean_um)
        .def_readonly("std_um", &mie::LognormalMode::std_um)
        .def(
            "volume_frequency",
            [](const mie::LognormalMode& mode, py::handle r) {
                return OverRadii(mode, r, &mie::VolumeFrequency);
            },
            py::arg("radius_um"), "(4π/3) r³ N(r): volume fraction per µm of radius.")
        .def(
            "number_density",
            [](const mie::LognormalMode& mode, py::handle r) {
                return OverRadii(mode, r, &mie::NumberDensity);
            },
            py::arg("radius_um"), "N(r): particles per µm³ per µm of radius.")
        .def_property_readonly("total_number_density", &mie::TotalNumberDensity,
                               "∫ N(r) dr, particles per µm³.")
        .def_property_readonly(
            "number_mean_um",
            [](const mie::LognormalMode& mode) { return mie::NumberMeanStd(mode).mean_um; })
        .def_property_readonly(
            "number_std_um",
            [](const mie::LognormalMode& mode) { return mie::NumberMeanStd(mode).std_um; })
        .def("__repr__", [](const mie::LognormalMode& mode) {
            return fmt::format("Mode('{}', v={:.6g}, mean_um={:.6g}, std_um={:.6g}, index='{}')",
                               mode.name, mode.volume_fraction, mode.mean_um, mode.std_um,
                               mode.index ? mode.index->name() : "");
        });

    m.def(
        "shape_from_mean_std",
        [](double mean_um, double std_um) {
            const auto s = mie::ShapeFromMeanStd(mean_um, std_um);
            return py::make_tuple(s.alpha, s.beta);
        },
        py::arg("mean_um"), py::arg("std_um"),
        "(α, β) of C2 Eq 4: β² = ln(1 + σ²/µ²), α = ln µ − β²/2.");
    m.def("preset_names", &mie::PresetNames, "Names of the C2 material presets.");
    m.def(
        "preset",
        [](const std::string& name) {
            const mie::MaterialPreset p = mie::FindPreset(name);
            py::dict d;
            d["name"] = p.name;
            d["description"] = p.description;
            d["modes"] = p.modes;
            return d;
        },
        py::arg("name"),
        "A C2 preset: dict with name, description and modes (the Table 2 guesses).");
    m.def(
        "default_index",
        [](const std::string& name) {
            return std::const_pointer_cast<sp::IorModel>(mie::DefaultIndexForMode(name));
        },
        py::arg("name"), "The refractive index a mode of this name gets by default.");

    py::class_<BulkOutput>(m, "BulkResult",
                           "Bulk optical properties per wavelength (coefficients in cm⁻¹).")
        .def_readonly("wavelength_nm", &BulkOutput::wavelength_nm)
        .def_readonly("mus_per_cm", &BulkOutput::mus_per_cm, "Scattering coefficient µs.")
        .def_readonly("mua_per_cm", &BulkOutput::mua_per_cm, "Absorption coefficient µa.")
        .def_readonly("g", &BulkOutput::g, "Asymmetry parameter.")
        .def_readonly("mus_prime_per_cm", &BulkOutput::mus_prime_per_cm, "µ′s = (1 − g) µs.")
        .def_readonly("mode_mus_prime_per_cm", &BulkOutput::mode_mus_prime_per_cm,
                      "Each mode's part of µ′s, shape (wavelengths, modes).")
        .def_readonly("quadrature_error", &BulkOutput::quadrature_error)
        .def_readonly("radius_points", &BulkOutput::radius_points)
        .def_readonly("converged", &BulkOutput::converged)
        .def_readonly("truncated_volume_fraction", &BulkOutput::truncated_volume_fraction)
        .def_readonly("host", &BulkOutput::host)
        .def_readonly("notes", &BulkOutput::notes);
    m.def("bulk", &Bulk, py::arg("modes"), py::arg("wavelengths_nm"), py::kw_only(),
          py::arg("host") = py::none(), py::arg("extrapolate") = false,
          py::arg("relative_tolerance") = 1e-5, py::arg("min_points") = 33,
          py::arg("max_points") = 8193, py::arg("min_radius_um") = 1e-4,
          py::arg("max_radius_um") = 200.0, R"doc(
The µ′s, µs, µa, g spectrum of independent lognormal modes (C2 Eq 1), as
`mie-fit forward`.

modes            list of mie.Mode
wavelengths_nm   vacuum wavelengths (nm)
host             host index (spectral.Ior, number or spec); default water
                 (Quan & Fry 1995, 20 °C), extrapolated beyond 400-700 nm as
                 C2 does (said in .notes)
extrapolate      evaluate every index model outside its domain
relative_tolerance, min_points, max_points
                 the radius quadrature's stopping rule (trapezoid in ln r,
                 doubled until two levels agree)
min_radius_um, max_radius_um   radius range; the volume outside is reported
Returns a BulkResult. A RuntimeWarning when the quadrature did not converge.)doc");

    py::class_<mie::ReducedScatteringKernel>(m, "Kernel", R"doc(
The precomputed kernel of a fit: K(λ_i, r_j) = (1 − g) Cs (µm²) of one particle
type on `points` log-uniform radii in [min_radius_um, max_radius_um], so that
a mode's µ′s spectrum is one matrix–vector product (C2 Eq 1 in ln r).)doc")
        .def(py::init([](py::handle particle, py::handle host, py::handle wavelengths_nm,
                         double min_radius_um, double max_radius_um, int points) {
                 const auto p = IorOf(particle, "particle");
                 const auto h = IorOf(host, "host");
                 const std::vector<double> wl = RealVector(wavelengths_nm, "wavelengths_nm");
                 py::gil_scoped_release release;
                 return mie::ReducedScatteringKernel(*p, *h, wl, min_radius_um, max_radius_um,
                                                     points);
             }),
             py::arg("particle"), py::arg("host"), py::arg("wavelengths_nm"),
             py::arg("min_radius_um"), py::arg("max_radius_um"), py::arg("points"))
        .def_property_readonly(
            "radii_um",
            [](const mie::ReducedScatteringKernel& k) { return VectorArray(k.radii_um()); })
        .def_property_readonly(
            "wavelengths_nm",
            [](const mie::ReducedScatteringKernel& k) { return VectorArray(k.wavelengths_nm()); })
        .def_property_readonly(
            "K_um2",
            [](const mie::ReducedScatteringKernel& k) {
                DoubleArray a({static_cast<py::ssize_t>(k.wavelengths()),
                               static_cast<py::ssize_t>(k.points())});
                for (std::size_t i = 0; i < k.wavelengths(); ++i) {
                    for (std::size_t j = 0; j < std::size_t(k.points()); ++j) {
                        a.mutable_data()[i * std::size_t(k.points()) + j] = k.K(i, j);
                    }
                }
                return a;
            },
            "K(λ_i, r_j) = (1 − g) Cs in µm², shape (wavelengths, points).")
        .def(
            "mus_prime",
            [](const mie::ReducedScatteringKernel& k, double v, double mean_um, double std_um) {
                DoubleArray out(static_cast<py::ssize_t>(k.wavelengths()));
                k.MusPrime(v, mean_um, std_um, out.mutable_data());
                return out;
            },
            py::arg("v"), py::arg("mean_um"), py::arg("std_um"),
            "µ′s (cm⁻¹) of a mode (v, µ, σ) at the kernel's wavelengths.")
        .def("quadrature_error", &mie::ReducedScatteringKernel::QuadratureError, py::arg("v"),
             py::arg("mean_um"), py::arg("std_um"))
        .def("truncated_volume", &mie::ReducedScatteringKernel::TruncatedVolume, py::arg("mean_um"),
             py::arg("std_um"));

    py::class_<mie::MeasuredSpectrum>(m, "Spectrum", R"doc(
A measured µ′s spectrum: strictly increasing wavelengths (nm), µ′s > 0
(cm⁻¹, or mm⁻¹ with per_mm=True), optional standard deviations σ.)doc")
        .def(py::init(&SpectrumFromArrays), py::arg("wavelength_nm"), py::arg("mus_prime_per_cm"),
             py::arg("sigma_per_cm") = py::none(), py::arg("per_mm") = false,
             py::arg("source") = "array")
        .def_static("read_csv", &mie::MeasuredSpectrum::ReadCsv, py::arg("path"),
                    py::arg("per_mm") = false,
                    "CSV wavelength_nm,mus_prime_per_cm[,sigma] (header optional).")
        .def_readonly("source", &mie::MeasuredSpectrum::source)
        .def_property_readonly(
            "wavelength_nm",
            [](const mie::MeasuredSpectrum& s) { return VectorArray(s.wavelength_nm); })
        .def_property_readonly(
            "mus_prime_per_cm",
            [](const mie::MeasuredSpectrum& s) { return VectorArray(s.mus_prime_per_cm); })
        .def_property_readonly("sigma_per_cm",
                               [](const mie::MeasuredSpectrum& s) -> py::object {
                                   if (s.sigma_per_cm.empty()) return py::none();
                                   return VectorArray(s.sigma_per_cm);
                               })
        .def("__len__", &mie::MeasuredSpectrum::size);

    py::class_<mie::FittedMode>(m, "FittedMode",
                                "A fitted mode with standard errors (NaN when unavailable).")
        .def_readonly("name", &mie::FittedMode::name)
        .def_readonly("v", &mie::FittedMode::v)
        .def_readonly("mean_um", &mie::FittedMode::mean_um)
        .def_readonly("std_um", &mie::FittedMode::std_um)
        .def_readonly("v_se", &mie::FittedMode::v_se)
        .def_readonly("mean_se_um", &mie::FittedMode::mean_se)
        .def_readonly("std_se_um", &mie::FittedMode::std_se)
        .def("__repr__", [](const mie::FittedMode& f) {
            return fmt::format(
                "FittedMode('{}', v={:.4g}±{:.2g}, mean_um={:.4g}±{:.2g}, "
                "std_um={:.4g}±{:.2g})",
                f.name, f.v, f.v_se, f.mean_um, f.mean_se, f.std_um, f.std_se);
        });
    py::class_<mie::FitMinimum>(m, "FitMinimum", "A distinct local minimum reached from starts.")
        .def_readonly("modes", &mie::FitMinimum::modes)
        .def_readonly("cost", &mie::FitMinimum::cost, "½ Σ ρ(r_i²).")
        .def_readonly("starts", &mie::FitMinimum::starts, "How many starts ended here.")
        .def_readonly("converged", &mie::FitMinimum::converged);
    py::class_<FitOutput>(m, "FitResult", "The result of `fit` (as `mie-fit fit --json`).")
        .def_readonly("modes", &FitOutput::modes, "The chosen (lowest-cost) minimum.")
        .def_readonly("fitted_modes", &FitOutput::fitted,
                      "The chosen minimum as mie.Mode objects (with their indices).")
        .def_readonly("cost", &FitOutput::cost)
        .def_readonly("rms_relative", &FitOutput::rms_relative)
        .def_readonly("reduced_chi2", &FitOutput::reduced_chi2)
        .def_readonly("converged", &FitOutput::converged)
        .def_readonly("solver_message", &FitOutput::solver_message)
        .def_readonly("minima", &FitOutput::minima, "Sorted by cost; minima[0] is chosen.")
        .def_readonly("covariance_available", &FitOutput::covariance_available)
        .def_readonly("parameter_names", &FitOutput::parameter_names)
        .def_property_readonly(
            "correlation",
            [](const FitOutput& r) -> py::object {
                if (!r.covariance_available) return py::none();
                const auto p = static_cast<py::ssize_t>(r.parameter_names.size());
                DoubleArray a({p, p});
                std::copy(r.correlation.begin(), r.correlation.end(), a.mutable_data());
                return a;
            },
            "Correlation of the parameters (p × p), None without covariance.")
        .def_readonly("condition_number", &FitOutput::condition_number)
        .def_readonly("ill_conditioned", &FitOutput::ill_conditioned)
        .def_readonly("warnings", &FitOutput::warnings)
        .def_readonly("notes", &FitOutput::notes)
        .def_readonly("host", &FitOutput::host)
        .def_property_readonly(
            "fitted_per_cm", [](const FitOutput& r) { return VectorArray(r.fitted_per_cm); },
            "The model µ′s at the measured wavelengths.")
        .def_property_readonly(
            "mode_fitted_per_cm",
            [](const FitOutput& r) {
                const auto k = static_cast<py::ssize_t>(r.mode_fitted_per_cm.size());
                const auto n = static_cast<py::ssize_t>(r.fitted_per_cm.size());
                DoubleArray a({k, n});
                for (std::size_t i = 0; i < r.mode_fitted_per_cm.size(); ++i) {
                    std::copy(r.mode_fitted_per_cm[i].begin(), r.mode_fitted_per_cm[i].end(),
                              a.mutable_data() + i * std::size_t(n));
                }
                return a;
            },
            "Each mode's part, shape (modes, wavelengths).")
        .def_readonly("quadrature_error", &FitOutput::quadrature_error)
        .def_readonly("kernel_points", &FitOutput::kernel_points)
        .def_readonly("iterations", &FitOutput::iterations)
        .def_readonly("evaluations", &FitOutput::evaluations)
        .def_readonly("seconds", &FitOutput::seconds)
        .def_readonly("kernel_seconds", &FitOutput::kernel_seconds);

    m.def("fit", &Fit, py::arg("spectrum"), py::arg("guess") = std::vector<mie::LognormalMode>{},
          py::kw_only(), py::arg("preset") = py::none(), py::arg("host") = py::none(),
          py::arg("extrapolate") = false, py::arg("method") = "ceres", py::arg("starts") = 32,
          py::arg("seed") = 1, py::arg("min_cv") = 0.1, py::arg("max_cv") = 2.0,
          py::arg("mean_range") = 10.0, py::arg("fix_v") = false, py::arg("loss") = "none",
          py::arg("loss_scale") = 1.0, py::arg("quadrature_tolerance") = 1e-3,
          py::arg("max_iterations") = 200, py::arg("per_mm") = false, R"doc(
Fit lognormal size distributions to a µ′s spectrum (thesis C2), as
`mie-fit fit`.

spectrum         a mie.Spectrum, or the path of a CSV
                 wavelength_nm,mus_prime_per_cm[,sigma]
guess            list of mie.Mode initial guesses; each replaces the preset's
                 mode of the same name (keeping its index) or adds one
preset           C2 material (preset_names()): Table 2 guesses and indices
host             host index; default water, extrapolated beyond 400-700 nm
extrapolate      evaluate index models outside their domains
method           "ceres" (trust region) or "nelder-mead" (C2's)
starts, seed     the guess and starts - 1 seeded points spread around it
min_cv, max_cv   bounds of σ/µ (C2 §4 suggests min_cv 0.3)
mean_range       µ may move this factor from its guess
fix_v            hold the volume fractions at their initial values
loss, loss_scale robust loss: none, huber, cauchy, soft-l1 (scale in units of
                 the weighted residual)
quadrature_tolerance  relative error allowed from the radius quadrature
max_iterations   per start (Nelder-Mead: x parameters)
per_mm           the CSV's µ′s and sigma are in mm⁻¹
Returns a FitResult; its warnings (and non-convergence) are also issued as
microscatter.mie.FitWarning. The GIL is released during the fit.)doc");
}

}  // namespace microscatter::python
