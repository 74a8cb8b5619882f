"""microscatter: light scattering at mixed scales, from Python.

Submodules bind the C++ libraries (no science of their own):

    microscatter.mie        Lorenz-Mie spheres, size distributions, inverse fits
    microscatter.bsdf       tabulated BSDFs: files, eval/sample/pdf, simulation
    microscatter.brdf       analytic BRDFs: ridged, sinusoid, microfacet
    microscatter.microgeom  microgeometry meshes, heightmaps, metrics
    microscatter.spectral   spectra to XYZ/sRGB, Fresnel equations, IOR models

Units are in the names: lengths in micrometres (``_um``), wavelengths in
nanometres (``_nm``), angles in degrees (``_deg``), coefficients per cm.

Errors: invalid input raises ValueError (malformed files DataError, a
ValueError), unreadable or unwritable files OSError, and failures of a
backend (OpenCL, Embree) BackendError; the messages are the libraries'.
"""

from ._microscatter import __version__, BackendError, DataError
from . import spectral, mie, microgeom, brdf, bsdf
from ._errors import FitWarning

__all__ = ["BackendError", "DataError", "FitWarning", "__version__",
           "spectral", "mie", "microgeom", "brdf", "bsdf"]
