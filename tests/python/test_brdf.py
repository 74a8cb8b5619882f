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


def test_convenience_constructors_and_description():
    r = ms.brdf.ridged(theta_r_deg=15, rho_d=0.3)
    assert "15" in r.describe()
    g = ms.brdf.microfacet("ggx", alpha_u=0.2, alpha_v=0.3)
    wi = np.array([0.3, 0.1, np.sqrt(1 - 0.1)])
    assert g.eval(wi, wi).shape == ()
    assert ms.brdf.sinusoid(amplitude_um=2.0).eval(wi, wi) >= 0.0
    assert set(ms.brdf.model_names()) >= {"ridged", "sinusoid", "beckmann", "ggx"}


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
