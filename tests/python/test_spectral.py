"""microscatter.spectral against the C++ library (python_reference)."""

import os

import numpy as np
import pytest

import microscatter as ms
from conftest import bits_equal


def test_fresnel_matches_cpp_bit_for_bit(reference):
    rng = np.random.default_rng(5)
    n = 100
    cos_i = rng.random(n)
    n1 = np.full(n, 1.0 + 0j)
    n2 = rng.uniform(1.1, 2.5, n) + 1j * rng.uniform(0.0, 3.0, n)
    ref = reference(["fresnel"], np.column_stack([cos_i, n1.real, n1.imag, n2.real, n2.imag]))
    p = ms.spectral.fresnel_power(cos_i, n1, n2)
    a = ms.spectral.fresnel_amplitudes(cos_i, n1, n2)
    assert bits_equal(p["reflectance_s"], ref[:, 0])
    assert bits_equal(p["reflectance_p"], ref[:, 1])
    assert bits_equal(p["transmittance_s"], ref[:, 2])
    assert bits_equal(p["transmittance_p"], ref[:, 3])
    assert bits_equal(a["r_s"].real, ref[:, 4]) and bits_equal(a["r_s"].imag, ref[:, 5])
    assert bits_equal(a["r_p"].real, ref[:, 6]) and bits_equal(a["r_p"].imag, ref[:, 7])


def test_fresnel_broadcasts_and_conserves_energy():
    p = ms.spectral.fresnel_power(np.linspace(0, 1, 11), 1.0, [[1.33], [1.5]])
    assert p["reflectance"].shape == (2, 11)
    assert np.allclose(p["reflectance"] + p["transmittance"], 1.0, atol=1e-12)
    assert np.isclose(p["reflectance"][1, -1], 0.04)  # ((1.5 - 1)/(1.5 + 1))²
    assert np.allclose(ms.spectral.fresnel_dielectric([1.0], 1.5), 0.04)


def test_spectrum_to_xyz_and_srgb_match_cpp(reference, source_dir):
    path = os.path.join(source_dir, "examples", "spectra", "synthetic_orange.csv")
    ref = reference(["xyz", path])[0]
    rows = np.loadtxt(path, delimiter=",", comments="#", skiprows=3)
    xyz = ms.spectral.spectrum_to_xyz(rows[:, 0], rows[:, 1])
    rgb = ms.spectral.spectrum_to_linear_srgb(rows[:, 0], rows[:, 1])
    assert bits_equal(xyz, ref[:3]) and bits_equal(rgb, ref[3:])
    white = ms.spectral.spectrum_to_srgb8([380.0, 780.0], [1.0, 1.0])
    assert white.dtype == np.uint8 and list(white) == [255, 255, 255]
    assert np.allclose(ms.spectral.xyz_to_linear_srgb(
        ms.spectral.spectrum_to_xyz([380.0, 780.0], [1.0, 1.0])), 1.0, atol=1e-3)


def test_ior_models():
    bk7 = ms.spectral.ior("bk7")
    assert abs(bk7(587.56) - 1.5168) < 1e-4
    assert bk7(np.array([500.0, 600.0])).shape == (2,)
    gold = ms.spectral.ior("gold")
    assert gold(550.0).imag > 1.0 and not gold.real_valued
    water = ms.spectral.water()
    with pytest.raises(ValueError, match="water"):
        water(900.0)
    water.extrapolation_allowed = True
    assert water(900.0).real > 1.3
    assert ms.spectral.ior("water", extrapolate=True)(900.0) == water(900.0)
    assert ms.spectral.constant(1.5, 0.1)(123.0) == 1.5 + 0.1j
    t = ms.spectral.tabulated([400.0, 500.0], [1.4, 1.6], [0.0, 0.2])
    assert np.isclose(t(450.0), 1.5 + 0.1j)
    assert ms.spectral.tabulated([400.0, 500.0], [1.4, 1.6]).real_valued
    assert np.isclose(ms.spectral.cauchy(1.5, 0.01)(1000.0 - 300).real, 1.5 + 0.01 / 0.49)
    assert "bk7" in ms.spectral.ior_names()
    with pytest.raises(ValueError, match="unknown-glass"):
        ms.spectral.ior("unknown-glass")


def test_srgb_transfer_function():
    lin = np.array([0.0, 0.002, 0.5, 1.0])
    expect = np.where(lin <= 0.0031308, 12.92 * lin, 1.055 * lin ** (1 / 2.4) - 0.055)
    assert np.allclose(ms.spectral.srgb_encode(lin), expect, rtol=1e-15)
    assert np.isnan(ms.spectral.srgb_encode(np.nan))
