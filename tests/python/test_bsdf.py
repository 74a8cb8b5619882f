"""microscatter.bsdf against bsdfgen and the C++ TabulatedBsdf."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import microscatter as ms
from conftest import bits_equal

SPEC_CLI = "sinusoid:amplitude=1,size=10x10"
SPEC_PY = "sinusoid:amplitude_um=1,width_um=10,height_um=10"
RUN = dict(mode="GM", theta_deg=[0, 30], resolution=32, samples=2e5, backend="embree")


@pytest.fixture(scope="module")
def cli_file(tmp_path_factory, run_cli):
    path = tmp_path_factory.mktemp("bsdf") / "sinusoid.bsdf"
    run_cli("bsdfgen", "run", "--generate", SPEC_CLI, "--material", "dielectric:1.5",
            "--mode", "GM", "--theta-i", "0,30", "--res", 32, "--samples", 2e5,
            "--backend", "embree", "--quiet", "-o", path)
    return path


@pytest.fixture(scope="module")
def table(cli_file):
    return ms.bsdf.open(str(cli_file))


@pytest.fixture(scope="module")
def simulated():
    return ms.bsdf.simulate(SPEC_PY, "dielectric:1.5", **RUN)


def test_simulate_gives_bsdfgens_table_bit_for_bit(table, simulated):
    assert simulated.shape == table.shape == (2, 2, 32, 32, 1)
    for term in ["direct", "indirect", "standard_error"]:
        for i in range(2):
            assert np.array_equal(simulated.slice(i, term=term), table.slice(i, term=term))
    for name, values in table.energy.items():
        assert bits_equal(simulated.energy[name], values), name
    assert simulated.metadata["geometry_hash"] == table.metadata["geometry_hash"]


def test_table_attributes(table):
    assert [(d.theta_deg, d.phi_deg, d.from_below) for d in table.incident] == [
        (0.0, 0.0, False), (30.0, 0.0, False)]
    assert np.array_equal(table.wavelengths_nm, [550.0])
    assert table.metadata["mode"] == "GM" and table.metadata["achromatic"]
    assert any(line.startswith("boundary: periodic") for line in table.notes)
    e = table.energy
    total = sum(e[k] for k in e)
    assert np.allclose(total, 1.0, atol=1e-12)  # the terms add up to the incident flux
    assert e["reflected_direct"].shape == (2, 1)
    info = table.slice_info(1)
    assert info["theta_deg"] == 30.0 and info["samples"] == 193600


def test_slice_is_a_view_of_the_table(table):
    a = table.slice(0, term="direct")
    b = table.slice(0, wavelength_index=0, term="direct")
    assert a.dtype == np.float32 and a.shape == (2, 32, 32, 1)
    assert np.shares_memory(a, b)  # both views of the same stored vector
    assert a.base is not None and not a.flags.writeable and not a.flags.owndata
    with pytest.raises(ValueError):
        a[0, 0, 0, 0] = 1.0
    # direct + indirect is computed, so it is a copy (and owns its memory).
    v = table.slice(0, term="value")
    assert not np.shares_memory(v, a) and v.flags.owndata
    assert np.allclose(v, a + table.slice(0, term="indirect"))


def test_view_keeps_the_table_alive(cli_file):
    view = ms.bsdf.open(str(cli_file)).slice(1, term="direct")
    copy = ms.bsdf.open(str(cli_file)).slice(1, term="direct").copy()
    import gc
    gc.collect()
    assert np.array_equal(view, copy)


def test_slice_layout_is_the_grid_of_c5_eq_11():
    # A flat mirror lit from θ = 20°, φ = 90° reflects into wo = (0, -sin 20°,
    # cos 20°): column i holds x in [-1 + 2i/W, ...], row j holds y from
    # 1 - 2j/H downwards (row 0 at y = +1), so the peak is at i = 16, j = 21.
    t = ms.bsdf.simulate("flat", "mirror:1", mode="GS", theta_deg=20, phi_deg=90,
                         resolution=32, samples=1e4, backend="embree")
    s = t.slice(0, term="direct")
    assert s[1].max() == 0.0  # nothing below a mirror
    j, i = np.unravel_index(np.argmax(s[0, :, :, 0]), (32, 32))
    assert (j, i) == (21, 16)
    # The whole flux in that one bin of projected solid angle 4/(WH) (Eq 11).
    assert np.isclose(s[0, j, i, 0] * 4 / 32**2, 1.0)


def _random_directions(rng, n, upper=True):
    v = rng.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    if upper:
        v[:, 2] = np.abs(v[:, 2])
    return v


def test_eval_pdf_sample_match_cpp_bit_for_bit(table, cli_file, reference):
    rng = np.random.default_rng(7)
    n = 200
    wi = _random_directions(rng, n)
    wi[:, 2] = np.maximum(wi[:, 2], 0.2)
    wi /= np.linalg.norm(wi, axis=1, keepdims=True)
    wo = _random_directions(rng, n, upper=False)
    wl = np.full(n, 550.0)
    u = rng.random((n, 3))
    ref = reference(["bsdf", cli_file], np.hstack([wi, wo, wl[:, None], u]))
    assert bits_equal(table.eval(wi, wo, wl), ref[:, 0])
    assert bits_equal(table.pdf(wi, wo, 550.0), ref[:, 1])
    s = table.sample(wi, u)
    assert np.array_equal(s["valid"], ref[:, 2] == 1)
    assert bits_equal(s["wo"], ref[:, 3:6])
    assert bits_equal(s["pdf"], ref[:, 6])
    assert bits_equal(s["weight"], ref[:, 7])


def test_eval_broadcasts_one_direction(table):
    wo = np.array([[0.1, 0.2, 0.97], [0.0, 0.0, 1.0]])
    wo /= np.linalg.norm(wo, axis=1, keepdims=True)
    wi = np.array([0.0, 0.0, 1.0])
    many = table.eval(wi, wo)
    assert many.shape == (2,)
    assert table.eval(wi, wo[1]).shape == ()
    assert table.eval(wi, wo[1]) == many[1]


def test_bad_directions_are_value_errors_naming_the_argument(table):
    with pytest.raises(ValueError, match="^wo: expected shape"):
        table.eval([0, 0, 1.0], np.zeros((4, 2)))
    with pytest.raises(ValueError, match="^wi: element 2 is nan"):
        table.eval([0, 0, np.nan], [0, 0, 1.0])
    with pytest.raises(ValueError, match="^wi: expected a number or an array of real"):
        table.eval(["a", "b", "c"], [0, 0, 1.0])
    with pytest.raises(ValueError, match="^wi, wo: 3 and 2 rows"):
        table.eval(np.tile([0, 0, 1.0], (3, 1)), np.tile([0, 0, 1.0], (2, 1)))
    with pytest.raises(ValueError, match=r"^u: element 0 is 1 \(expected numbers in \[0, 1\)\)"):
        table.sample([0, 0, 1.0], [1.0, 0.5, 0.5])
    with pytest.raises(ValueError, match="^incident_index: 5 is outside"):
        table.slice(5)
    with pytest.raises(ValueError, match="^term: 'coherent' exists only"):
        table.slice(0, term="coherent")


def test_eval_releases_the_gil(table):
    # A Python thread keeps stamping the time while one long eval runs in
    # C++; holding the GIL would stop it for the whole call.
    n = 1_000_000
    wo = np.tile([0.1, 0.2, np.sqrt(0.95)], (n, 1))
    stamps = []
    stop = threading.Event()

    def stamp():
        while not stop.is_set():
            stamps.append(time.perf_counter())

    table.eval([0, 0, 1.0], wo[:10])  # builds the sampling tables first
    thread = threading.Thread(target=stamp)
    thread.start()
    time.sleep(0.02)
    start = time.perf_counter()
    table.eval([0, 0, 1.0], wo)
    end = time.perf_counter()
    stop.set()
    thread.join()
    margin = 0.25 * (end - start)
    inside = [t for t in stamps if start + margin < t < end - margin]
    assert end - start > 0.02 and len(inside) > 100


def test_simulate_leaves_ieee_denormals_on():
    ms.bsdf.simulate("flat", "mirror:0.5", mode="GS", resolution=8, samples=1e3,
                     backend="embree")
    tiny = np.array([5e-324])  # the smallest denormal
    assert (tiny * 1.0)[0] > 0.0 and np.finfo(np.float64).smallest_subnormal > 0.0


def test_progress_callback_and_notes():
    calls, notes = [], []
    ms.bsdf.simulate("flat", "mirror:0.5", mode="GS", resolution=8, samples=3e4,
                     progress=calls.append, note=notes.append, backend="embree")
    assert calls and calls[-1]["fraction"] == 1.0
    assert {"slice", "slices", "samples", "samples_max", "relative_error"} <= set(calls[0])
    assert any(n.startswith("backend: embree") for n in notes)


def test_exception_in_the_callback_stops_the_run():
    calls = []

    def progress(p):
        calls.append(p)
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        ms.bsdf.simulate("flat", "mirror:0.5", mode="GS", resolution=8, samples=1e7,
                         theta_deg=[0, 10, 20], progress=progress, backend="embree")
    assert len(calls) == 1  # nothing ran after the first pass


def test_ctrl_c_stops_the_run_cleanly():
    # SIGINT from another thread while a long run is in C++: the progress
    # hook checks for signals between passes and raises KeyboardInterrupt.
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        # (the time budget only bounds a broken build's run)
        ms.bsdf.simulate("flat", "mirror:0.5", mode="GS", resolution=16, samples=1e13,
                         time_budget_s=20, backend="embree")
    timer.join()
    assert time.perf_counter() - start < 10.0
    # The module still works afterwards.
    assert ms.bsdf.simulate("flat", "mirror:0.5", mode="GS", resolution=8, samples=1e3,
                            backend="embree").shape == (1, 2, 8, 8, 1)


def test_save_and_open_round_trip(simulated, tmp_path):
    path = tmp_path / "copy.bsdf"
    simulated.save(str(path))
    back = ms.bsdf.open(str(path))
    assert np.array_equal(back.slice(1, term="value"), simulated.slice(1, term="value"))
    summary = ms.bsdf.open(str(path), summary=True)
    assert bits_equal(summary.energy["reflected_direct"], simulated.energy["reflected_direct"])
    with pytest.raises(ValueError, match="summary=True: it holds no bins"):
        summary.slice(0)


def test_simulate_takes_a_mesh_and_an_incident_list():
    mesh = ms.microgeom.generate("flat", width_um=4, height_um=4)
    t = ms.bsdf.simulate(mesh, ms.bsdf.Material("mirror:1"), mode="GS", resolution=(8, 4),
                         samples=1e3, incident=[ms.bsdf.IncidentDirection(20, 90)],
                         backend="embree")
    assert (t.width, t.height) == (8, 4) and t.slice(0).shape == (2, 4, 8, 1)
    assert t.incident[0].phi_deg == 90.0
    assert np.isclose(t.energy["reflected_direct"][0, 0], 1.0)


def test_simulate_options_are_checked():
    with pytest.raises(ValueError, match="theta"):
        ms.bsdf.simulate("flat", theta_deg=95, samples=10)
    with pytest.raises(ValueError, match="^resolution"):
        ms.bsdf.simulate("flat", resolution=(8, 0), samples=10)
    with pytest.raises(ValueError, match="^side"):
        ms.bsdf.simulate("flat", side="left")
    with pytest.raises(ValueError, match="unknown parameter 'amplitude'"):
        ms.bsdf.simulate("sinusoid:amplitude=1")
    with pytest.raises(ValueError, match="^geometry: expected"):
        ms.bsdf.simulate(42)


def test_help_reads_like_the_cli():
    doc = ms.bsdf.simulate.__doc__
    for option in ["material", "mode", "resolution", "samples", "target_error", "progress",
                   "(default 5e6)", "KeyboardInterrupt"]:
        assert option in doc


def test_normalised_slices_and_standard_errors():
    # A mirror of R = 0.5 absorbs half: its DSSF is 0.5, so the factor is 2.
    t = ms.bsdf.simulate("flat", "mirror:0.5", mode="GS", theta_deg=40, resolution=16,
                         samples=2e4, normalise="dssf", backend="embree")
    info = t.slice_info(0)
    e = t.energy
    dssf = sum(e[k][0, 0] for k in ["reflected_direct", "reflected_indirect",
                                      "transmitted_direct", "transmitted_indirect"])
    assert np.isclose(info["normalisation_factor"], 1 / dssf) and np.isclose(dssf, 0.5)
    raw = t.slice(0, term="value")
    scaled = t.slice(0, term="value", normalised=True)
    assert scaled.flags.owndata  # a copy, not a view
    assert np.allclose(scaled, raw * info["normalisation_factor"], rtol=1e-6)
    assert t.metadata["normalisation"] == "dssf"
    se = t.energy_standard_error
    assert set(se) == set(e) and se["reflected_direct"].shape == (1, 1)


def test_incident_direction_and_material():
    d = ms.bsdf.IncidentDirection(30.0, 90.0)
    assert np.allclose(d.direction(), [0.0, 0.5, np.sqrt(0.75)], atol=1e-15)
    with pytest.raises(ValueError, match="theta"):
        ms.bsdf.IncidentDirection(90.0)
    assert ms.bsdf.Material("dielectric:1.5@1.33").describe() == \
        "dielectric constant(1.5) in constant(1.33)"
    with pytest.raises(ValueError, match="plastic"):
        ms.bsdf.Material("plastic:1")
