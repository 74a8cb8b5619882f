"""microscatter.brdf: see help(microscatter.brdf) and brdf.pyi for the API."""

from ._microscatter.brdf import *  # noqa: F401,F403
from ._microscatter import brdf as _native

__doc__ = _native.__doc__
__all__ = [name for name in dir(_native) if not name.startswith("_")]


def ridged(*, theta_r_deg=10.0, alpha_u=0.1, alpha_v=0.1, eta=1.5, rho_d=0.2, ior=None):
    """The ridged BRDF of C3 (brdf/ridged.h): Model("ridged", ...)."""
    return Model("ridged", theta_r_deg=theta_r_deg, alpha_u=alpha_u, alpha_v=alpha_v,
                 eta=eta, rho_d=rho_d, ior=ior)


def sinusoid(*, profile="product", amplitude_um=9.0, wavelength_u_um=150.0,
             wavelength_v_um=50.0, alpha_u=0.0, alpha_v=0.0, eta=1.5, rho_d=0.2, ior=None):
    """The sinusoid BRDF of C4 App. B (brdf/sinusoid.h): Model("sinusoid", ...)."""
    return Model("sinusoid", profile=profile, amplitude_um=amplitude_um,
                 wavelength_u_um=wavelength_u_um, wavelength_v_um=wavelength_v_um,
                 alpha_u=alpha_u, alpha_v=alpha_v, eta=eta, rho_d=rho_d, ior=ior)


def microfacet(distribution="ggx", *, alpha_u=0.1, alpha_v=0.1, eta=1.5, ior=None):
    """Torrance-Sparrow with height-correlated Smith masking and dielectric
    Fresnel (brdf/microfacet.h); distribution "ggx" or "beckmann"."""
    if distribution not in ("ggx", "beckmann"):
        raise ValueError(f"distribution: '{distribution}': expected ggx or beckmann")
    return Model(distribution, alpha_u=alpha_u, alpha_v=alpha_v, eta=eta, ior=ior)


__all__ += ["ridged", "sinusoid", "microfacet"]
