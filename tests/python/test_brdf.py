"""microscatter.brdf against brdf::MakeModel called from C++."""

import numpy as np
import pytest

import microscatter as ms
from conftest import bits_equal


def _upper(rng, n):
    v = rng.normal(size=(n, 3))
    v[:, 2] = np.abs(v[:, 2]) + 0.05
    return v / np.linalg.norm(v, axis=1, keepdims=True)


@pytest.mark.parametrize("name", ["ridged", "sinusoid", "beckmann", "ggx"])
def test_eval_pdf_sample_match_cpp_bit_for_bit(name, reference):
    rng = np.random.default_rng(3)
    n = 300
    wi, wo, u = _upper(rng, n), _upper(rng, n), rng.random((n, 3))
    wl = np.full(n, 550.0)
    ref = reference(["brdf", name], np.hstack([wi, wo, wl[:, None], u]))
    model = ms.brdf.Model(name)
    assert bits_equal(model.eval(wi, wo, wl), ref[:, 0])
    assert bits_equal(model.pdf(wi, wo), ref[:, 1])
    s = model.sample(wi, u)
    assert np.array_equal(s["valid"], ref[:, 2] == 1)
    assert bits_equal(s["wo"], ref[:, 3:6])
    assert bits_equal(s["pdf"], ref[:, 6])
    assert bits_equal(s["weight"], ref[:, 7])


def test_options_reach_the_model():
    assert ms.brdf.microfacet("ggx", alpha_u=0.2, alpha_v=0.3, eta=1.4).describe() == (
        "ggx(alpha_u=0.2, alpha_v=0.3, masking=height-correlated, fresnel=dielectric(eta=1.4))")
    assert ms.brdf.microfacet("beckmann").describe().startswith("beckmann(")
    assert ms.brdf.ridged(theta_r_deg=15, alpha_u=0.05, alpha_v=0.07, eta=1.4,
                          rho_d=0.3).describe() == (
        "ridged(theta_r_deg=15, alpha_u=0.05, alpha_v=0.07, eta=1.4, rho_d=0.3)")
    s = ms.brdf.sinusoid(amplitude_um=2.0, wavelength_u_um=100, wavelength_v_um=40,
                         rho_d=0.1).describe()
    for part in ["2", "100", "40", "0.1"]:
        assert part in s, s
    wi = np.array([0.3, 0.1, np.sqrt(1 - 0.1)])
    assert ms.brdf.Model("ggx").eval(wi, wi).shape == ()
    assert set(ms.brdf.model_names()) >= {"ridged", "sinusoid", "beckmann", "ggx"}
    with pytest.raises(ValueError, match="^distribution: 'phong'"):
        ms.brdf.microfacet("phong")


def test_wavelengths_reach_a_dispersive_model():
    g = ms.brdf.Model("ggx", ior="bk7")
    wi = np.tile([0.3, 0.1, np.sqrt(0.9)], (2, 1))
    wo = np.tile([-0.3, -0.1, np.sqrt(0.9)], (2, 1))
    f = g.eval(wi, wo, [400.0, 700.0])
    assert f[0] > f[1]  # BK7's index falls with wavelength, and so does F_r
    assert f[0] == g.eval(wi[0], wo[0], 400.0) and f[1] == g.eval(wi[0], wo[0], 700.0)


def test_ggx_sampling_is_consistent_with_its_pdf():
    # Monte Carlo estimate of ∫ f cos θo dωo by importance sampling equals the
    # mean weight; pdf at the sampled directions equals the returned pdf.
    g = ms.brdf.Model("ggx", alpha_u=0.3, alpha_v=0.3)
    rng = np.random.default_rng(11)
    wi = np.array([0.5, 0.0, np.sqrt(0.75)])
    s = g.sample(wi, rng.random((20000, 3)))
    ok = s["valid"]
    assert ok.mean() > 0.9
    assert np.allclose(g.pdf(wi, s["wo"][ok]), s["pdf"][ok], rtol=1e-9)
    f = g.eval(wi, s["wo"][ok])
    assert np.allclose(f * s["wo"][ok][:, 2] / s["pdf"][ok], s["weight"][ok], rtol=1e-9)


def test_bad_parameters_and_arrays():
    with pytest.raises(ValueError, match="theta_r"):
        ms.brdf.Model("ridged", theta_r_deg=95)
    with pytest.raises(ValueError, match="ridged"):
        ms.brdf.Model("no-such-model")
    g = ms.brdf.Model("ggx")
    with pytest.raises(ValueError, match=r"^wo: expected shape \(3,\) or \(N, 3\), got \(2, 4\)"):
        g.eval([0, 0, 1.0], np.ones((2, 4)))
    with pytest.raises(ValueError, match="^wavelength_nm: expected a scalar or 2 values"):
        g.eval(np.tile([0, 0, 1.0], (2, 1)), np.tile([0, 0, 1.0], (2, 1)), [550.0] * 3)
    with pytest.raises(ValueError, match="^u: expected shape"):
        g.sample([0, 0, 1.0], np.zeros((4, 2)))
