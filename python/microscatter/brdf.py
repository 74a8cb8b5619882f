"""microscatter.brdf: see help(microscatter.brdf) and brdf.pyi for the API."""

from ._microscatter.brdf import *  # noqa: F401,F403
from ._microscatter import brdf as _native

__doc__ = _native.__doc__
__all__ = [name for name in dir(_native) if not name.startswith("_")]
