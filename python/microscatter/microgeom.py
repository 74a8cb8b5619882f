"""microscatter.microgeom: see help(microscatter.microgeom) and microgeom.pyi for the API."""

from ._microscatter.microgeom import *  # noqa: F401,F403
from ._microscatter import microgeom as _native

__doc__ = _native.__doc__
__all__ = [name for name in dir(_native) if not name.startswith("_")]
