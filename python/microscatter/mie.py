"""microscatter.mie: see help(microscatter.mie) and mie.pyi for the API."""

from ._microscatter.mie import *  # noqa: F401,F403
from ._microscatter import mie as _native

__doc__ = _native.__doc__
__all__ = [name for name in dir(_native) if not name.startswith("_")]

from ._errors import FitWarning  # noqa: E402

__all__.append("FitWarning")
