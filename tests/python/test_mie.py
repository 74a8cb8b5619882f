"""microscatter.mie against mie-fit (the same library calls: the same bits)."""

import math
import warnings

import numpy as np
import pytest

import microscatter as ms
from conftest import bits_equal

pytestmark = pytest.mark.filterwarnings("ignore::microscatter.FitWarning")

MODES = [("casein", 0.04, 0.1, 0.03), ("fat", 0.015, 0.5, 0.4)]


def test_efficiencies_match_cli_bit_for_bit(cli_json):
    xs = [0.05, 3.7, 42.0]  # the small-particle series, a few terms, many terms
    for m in ["1.5", "1.2-0.3i"]:
        got = ms.mie.efficiencies(complex(m.replace("i", "j")), xs)
        for k, x in enumerate(xs):
            ref = cli_json("mie-fit", "sphere", "--m", m, "--x", repr(x))
            for key, cli_key in [("qext", "Qext"), ("qsca", "Qsca"), ("qabs", "Qabs"),
                                 ("qback", "Qback"), ("g", "g")]:
                assert bits_equal(got[key][k], ref[cli_key]), (m, x, key)
            assert got["terms"][k] == ref["terms"]


def test_amplitudes_and_phase_match_cli_bit_for_bit(cli_json):
    angles = 12
    ref = cli_json("mie-fit", "sphere", "--m", "1.5-0.1i", "--x", "3.7", "--angles", angles)
    mu = [math.cos(180.0 * i / angles * math.pi / 180.0) for i in range(angles + 1)]
    got = ms.mie.amplitudes(1.5 - 0.1j, 3.7, mu)
    phase = ms.mie.phase_function(1.5 - 0.1j, 3.7, mu)
    assert got["S1"].shape == (angles + 1,)
    for i, row in enumerate(ref["angles"]):
        assert bits_equal([got["S1"][i].real, got["S1"][i].imag], row["S1"])
        assert bits_equal([got["S2"][i].real, got["S2"][i].imag], row["S2"])
        assert bits_equal(phase[i], row["phase_per_sr"])


def test_vectorised_over_m_and_x_with_broadcasting():
    m = np.array([[1.33], [1.5 + 0.01j]])
    x = np.array([0.5, 2.0, 8.0])
    q = ms.mie.efficiencies(m, x)
    assert q["qext"].shape == (2, 3)
    for i in range(2):
        for j in range(3):
            assert q["qext"][i, j] == ms.mie.efficiencies(m[i, 0], x[j])["qext"]
    s = ms.mie.amplitudes(m, x, [1.0, 0.0, -1.0])
    assert s["S1"].shape == (2, 3, 3)
    # Forward amplitude and extinction: Qext = 4 Re S(0) / x² (sphere.h).
    assert np.allclose(4 * s["S1"][..., 0].real / x**2, q["qext"], rtol=1e-12)


def _cli_modes():
    return [a for name, v, mu, sd in MODES for a in ("--mode", f"{name}:{v},{mu},{sd}")]


def test_bulk_matches_cli_forward_bit_for_bit(cli_json):
    ref = cli_json("mie-fit", "forward", *_cli_modes(), "--from", 450, "--to", 900,
                   "--step", 50)
    modes = [ms.mie.Mode(*m) for m in MODES]
    got = ms.mie.bulk(modes, np.arange(450.0, 901.0, 50.0))
    # Water extrapolated beyond 700 nm, as C2 (the option is spelt host= here).
    assert got.notes == [n.replace("--host", "host=") for n in ref["notes"]]
    assert got.radius_points == ref["radius_points"]
    assert got.converged == ref["converged"]
    for i, row in enumerate(ref["spectrum"]):
        assert bits_equal(got.wavelength_nm[i], row["wavelength_nm"])
        assert bits_equal(got.mus_prime_per_cm[i], row["mus_prime_per_cm"])
        assert bits_equal(got.mus_per_cm[i], row["mus_per_cm"])
        assert bits_equal(got.mua_per_cm[i], row["mua_per_cm"])
        assert bits_equal(got.g[i], row["g"])
        assert bits_equal(got.mode_mus_prime_per_cm[i], row["modes_mus_prime_per_cm"])
    for mode, row in zip(modes, ref["modes"]):
        assert bits_equal(mode.total_number_density, row["number_density_per_um3"])
        assert bits_equal(mode.number_mean_um, row["number_mean_um"])


def test_kernel_is_the_quadrature_of_its_matrix():
    wl = np.linspace(450.0, 650.0, 5)
    host = ms.spectral.ior("water")
    kernel = ms.mie.Kernel("casein", host, wl, 1e-3, 10.0, 201)
    assert kernel.K_um2.shape == (5, 201)
    r = kernel.radii_um
    assert np.allclose(np.diff(np.log(r)), np.log(1e4) / 200, rtol=1e-12)
    # C2 Eq 1 in ln r: µ′s = ∫ K N(r) r d ln r, trapezoid, µm⁻¹ = 1e4 cm⁻¹.
    mode = ms.mie.Mode("casein", 0.04, 0.1, 0.03)
    weights = np.full(r.size, np.log(1e4) / 200)
    weights[[0, -1]] /= 2
    expect = 1e4 * kernel.K_um2 @ (mode.number_density(r) * r * weights)
    got = kernel.mus_prime(0.04, 0.1, 0.03)
    assert np.allclose(got, expect, rtol=1e-10, atol=0)
    bulk = ms.mie.bulk([mode], wl, host=host)
    assert np.allclose(got, bulk.mus_prime_per_cm, rtol=1e-3)


@pytest.fixture(scope="module")
def milk_csv(tmp_path_factory, run_cli):
    """A synthetic reduced-fat milk spectrum from the forward model (2% noise-free)."""
    path = tmp_path_factory.mktemp("mie") / "milk.csv"
    run_cli("mie-fit", "forward", *_cli_modes(), "--from", 465, "--to", 945, "--step", 20,
            "-o", path)
    rows = np.loadtxt(path, delimiter=",", skiprows=1)[:, :2]
    np.savetxt(path, rows, delimiter=",", header="wavelength_nm,mus_prime_per_cm",
               comments="", fmt="%.10g")
    return path


def test_fit_matches_cli_fit_bit_for_bit(milk_csv, cli_json):
    ref = cli_json("mie-fit", "fit", milk_csv, "--preset", "milk", "--starts", 4)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        got = ms.mie.fit(str(milk_csv), preset="milk", starts=4)
    assert got.converged == ref["converged"]
    assert [m.name for m in got.modes] == [m["name"] for m in ref["modes"]]
    for m, r in zip(got.modes, ref["modes"]):
        assert bits_equal([m.v, m.mean_um, m.std_um], [r["v"], r["mean_um"], r["std_um"]])
        assert bits_equal([m.v_se, m.mean_se_um, m.std_se_um],
                          [np.nan if r[k] is None else r[k]
                           for k in ("v_se", "mean_se_um", "std_se_um")])
    assert bits_equal(got.cost, ref["cost"])
    assert len(got.minima) == len(ref["minima"])
    for a, b in zip(got.minima, ref["minima"]):
        assert bits_equal(a.cost, b["cost"]) and a.starts == b["starts"]
    assert got.parameter_names == ref["parameter_names"]
    if ref["covariance_available"]:
        assert bits_equal(got.correlation, ref["correlation"])
    assert got.warnings == ref["warnings"]
    assert got.notes == [n.replace("--host", "host=") for n in ref["notes"]]
    fit_warnings = [str(w.message) for w in caught if issubclass(w.category, ms.FitWarning)]
    assert fit_warnings == ref["warnings"] + ([] if ref["converged"] else fit_warnings[-1:])
    assert [m.name for m in got.fitted_modes] == ["casein", "fat"]
    assert got.mode_fitted_per_cm.shape == (2, len(got.fitted_per_cm))


def test_fit_from_arrays_equals_fit_from_the_file(milk_csv):
    rows = np.loadtxt(milk_csv, delimiter=",", skiprows=1)
    spectrum = ms.mie.Spectrum(rows[:, 0], rows[:, 1])
    a = ms.mie.fit(spectrum, preset="milk", starts=2)
    b = ms.mie.fit(str(milk_csv), preset="milk", starts=2)
    assert bits_equal([m.mean_um for m in a.modes], [m.mean_um for m in b.modes])


def test_fit_warnings_are_python_warnings():
    # One mode on a spectrum that two make, with a near-monodisperse bound and
    # one iteration: the solver cannot converge, which is reported as a warning.
    wl = np.arange(465.0, 946.0, 40.0)
    modes = [ms.mie.Mode(*m) for m in MODES]
    spectrum = ms.mie.Spectrum(wl, ms.mie.bulk(modes, wl).mus_prime_per_cm)
    with pytest.warns(ms.FitWarning, match="did not converge"):
        r = ms.mie.fit(spectrum, [ms.mie.Mode("fat", 0.03, 2.0, 1.5)], starts=1,
                       max_iterations=1)
    assert not r.converged
    assert r.solver_message


def test_guess_replaces_the_preset_mode_of_its_name(milk_csv):
    r = ms.mie.fit(str(milk_csv), [ms.mie.Mode("fat", 0.02, 0.6, 0.3)], preset="milk",
                   starts=1, fix_v=True)
    assert [m.name for m in r.modes] == ["casein", "fat"]
    assert r.modes[1].v == 0.02  # held at the replaced guess


def test_mode_distribution_functions():
    mode = ms.mie.Mode("casein", 0.04, 0.1, 0.03)
    r = np.geomspace(1e-3, 2.0, 20001)
    # ∫ volume frequency dr = v (C2 Eq 2); ∫ N dr = total number density.
    assert math.isclose(np.trapz(mode.volume_frequency(r), r), 0.04, rel_tol=1e-4)
    assert math.isclose(np.trapz(mode.number_density(r), r), mode.total_number_density,
                        rel_tol=1e-4)
    back = ms.mie.Mode.from_number("casein", mode.total_number_density, mode.number_mean_um,
                                   mode.number_std_um)
    assert math.isclose(back.mean_um, 0.1, rel_tol=1e-9)
    assert math.isclose(back.v, 0.04, rel_tol=1e-9)
    assert "reduced-fat-milk" in ms.mie.preset_names()
    assert [m.name for m in ms.mie.preset("milk")["modes"]] == ["casein", "fat"]


def test_coefficients_cross_sections_and_term_count_agree_with_efficiencies():
    m, x = 1.5 + 0.02j, 7.3
    q = ms.mie.efficiencies(m, x)
    c = ms.mie.coefficients(m, x)
    n = np.arange(1, len(c["a"]) + 1)
    assert len(c["a"]) == q["terms"] == ms.mie.term_count(x) and not c["small_particle_series"]
    # Bohren & Huffman Eqs 4.61, 4.62.
    assert np.isclose(2 / x**2 * np.sum((2 * n + 1) * (c["a"] + c["b"]).real), q["qext"],
                      rtol=1e-13)
    assert np.isclose(2 / x**2 * np.sum((2 * n + 1) * (abs(c["a"])**2 + abs(c["b"])**2)),
                      q["qsca"], rtol=1e-13)
    assert ms.mie.coefficients(1.33, 0.01)["small_particle_series"]
    small = ms.mie.coefficients(1.5, 0.5)  # electric dipole first: |a_1| >> |b_1|
    assert abs(small["a"][0]) > 10 * abs(small["b"][0])
    # A non-absorbing host: C = Q π r² with m = n_p / n_host, x = 2π r n_host / λ.
    r_um, wl_nm = np.array([0.1, 0.5, 2.0]), 600.0
    cs = ms.mie.cross_sections(1.5 + 0.01j, 1.33, r_um, wl_nm)
    xs = 2 * np.pi * r_um * 1.33 / (wl_nm * 1e-3)
    qs = ms.mie.efficiencies((1.5 + 0.01j) / 1.33, xs)
    assert np.allclose(cs["sca_um2"], qs["qsca"] * np.pi * r_um**2, rtol=1e-10)
    assert np.allclose(cs["ext_um2"], qs["qext"] * np.pi * r_um**2, rtol=1e-10)
    assert np.allclose(cs["g"], qs["g"], rtol=1e-10)
    alpha, beta = ms.mie.shape_from_mean_std(0.5, 0.4)
    assert np.isclose(beta**2, np.log(1 + 0.4**2 / 0.5**2)) and np.isclose(
        alpha, np.log(0.5) - beta**2 / 2)


def test_spectrum_read_csv_and_kernel_diagnostics(milk_csv):
    s = ms.mie.Spectrum.read_csv(str(milk_csv))
    assert len(s) == 25 and s.sigma_per_cm is None and s.source == str(milk_csv)
    assert s.wavelength_nm[0] == 465.0
    per_mm = ms.mie.Spectrum(s.wavelength_nm, s.mus_prime_per_cm, per_mm=True)
    assert np.allclose(per_mm.mus_prime_per_cm, 10 * s.mus_prime_per_cm)
    kernel = ms.mie.Kernel("casein", "water", [500.0, 600.0], 1e-3, 10.0, 101)
    assert 0 < kernel.quadrature_error(0.04, 0.1, 0.03) < 1e-2
    assert kernel.truncated_volume(0.1, 0.03) < 1e-6 < kernel.truncated_volume(8.0, 4.0)
