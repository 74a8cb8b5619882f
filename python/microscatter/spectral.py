"""microscatter.spectral: see help(microscatter.spectral) and spectral.pyi for the API."""

from ._microscatter.spectral import *  # noqa: F401,F403
from ._microscatter import spectral as _native

__doc__ = _native.__doc__
__all__ = [name for name in dir(_native) if not name.startswith("_")]
