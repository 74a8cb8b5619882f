"""microscatter.bsdf: see help(microscatter.bsdf) and bsdf.pyi for the API."""

from ._microscatter.bsdf import *  # noqa: F401,F403
from ._microscatter import bsdf as _native

__doc__ = _native.__doc__
__all__ = [name for name in dir(_native) if not name.startswith("_")]
