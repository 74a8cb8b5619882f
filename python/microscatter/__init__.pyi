from . import brdf as brdf
from . import bsdf as bsdf
from . import microgeom as microgeom
from . import mie as mie
from . import spectral as spectral

__version__: str

class BackendError(RuntimeError):
    """A failure reported by a backend or dependency (OpenCL, Embree, ...)."""

class DataError(ValueError):
    """Malformed or inconsistent data read from a file or stream."""

class FitWarning(UserWarning):
    """A warning of mie.fit: flat valleys, ill conditioning, non-convergence."""
