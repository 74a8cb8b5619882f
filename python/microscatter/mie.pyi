from os import PathLike
from typing import Optional, Sequence, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .spectral import Ior, IorLike

class FitWarning(UserWarning): ...

def term_count(x: ArrayLike) -> NDArray[np.int32]: ...
def efficiencies(m: ArrayLike, x: ArrayLike) -> dict[str, NDArray]:
    """Keys qext, qsca, qabs, qback, g (float64) and terms (int32)."""
def amplitudes(m: ArrayLike, x: ArrayLike, mu: ArrayLike) -> dict[str, NDArray[np.complex128]]:
    """Keys S1, S2, shape broadcast(m, x).shape + (len(mu),)."""
def phase_function(m: ArrayLike, x: ArrayLike, mu: ArrayLike) -> NDArray[np.float64]: ...
def coefficients(m: complex, x: float) -> dict[str, Union[NDArray[np.complex128], bool]]:
    """Keys a, b (n = 1..N) and small_particle_series."""
def cross_sections(n_particle: ArrayLike, n_host: ArrayLike, radius_um: ArrayLike,
                   wavelength_nm: ArrayLike) -> dict[str, NDArray[np.float64]]:
    """Keys ext_um2, sca_um2, abs_um2, g."""

class Mode:
    def __init__(self, name: str, v: float, mean_um: float, std_um: float,
                 index: Optional[IorLike] = None) -> None: ...
    @staticmethod
    def from_number(name: str, number_per_um3: float, number_mean_um: float,
                    number_std_um: float, index: Optional[IorLike] = None) -> Mode: ...
    @property
    def name(self) -> str: ...
    @property
    def index(self) -> Ior: ...
    @property
    def v(self) -> float: ...
    @property
    def mean_um(self) -> float: ...
    @property
    def std_um(self) -> float: ...
    def volume_frequency(self, radius_um: ArrayLike) -> NDArray[np.float64]: ...
    def number_density(self, radius_um: ArrayLike) -> NDArray[np.float64]: ...
    @property
    def total_number_density(self) -> float: ...
    @property
    def number_mean_um(self) -> float: ...
    @property
    def number_std_um(self) -> float: ...

def shape_from_mean_std(mean_um: float, std_um: float) -> tuple[float, float]: ...
def preset_names() -> list[str]: ...
def preset(name: str) -> dict:
    """Keys name, description, modes (list of Mode)."""
def default_index(name: str) -> Ior: ...

class BulkResult:
    wavelength_nm: NDArray[np.float64]
    mus_per_cm: NDArray[np.float64]
    mua_per_cm: NDArray[np.float64]
    g: NDArray[np.float64]
    mus_prime_per_cm: NDArray[np.float64]
    mode_mus_prime_per_cm: NDArray[np.float64]
    quadrature_error: NDArray[np.float64]
    radius_points: list[int]
    converged: bool
    truncated_volume_fraction: float
    host: str
    notes: list[str]

def bulk(modes: Sequence[Mode], wavelengths_nm: ArrayLike, *, host: Optional[IorLike] = None,
         extrapolate: bool = False, relative_tolerance: float = 1e-5, min_points: int = 33,
         max_points: int = 8193, min_radius_um: float = 1e-4,
         max_radius_um: float = 200.0) -> BulkResult: ...

class Kernel:
    def __init__(self, particle: IorLike, host: IorLike, wavelengths_nm: ArrayLike,
                 min_radius_um: float, max_radius_um: float, points: int) -> None: ...
    @property
    def radii_um(self) -> NDArray[np.float64]: ...
    @property
    def wavelengths_nm(self) -> NDArray[np.float64]: ...
    @property
    def K_um2(self) -> NDArray[np.float64]: ...
    def mus_prime(self, v: float, mean_um: float, std_um: float) -> NDArray[np.float64]: ...
    def quadrature_error(self, v: float, mean_um: float, std_um: float) -> float: ...
    def truncated_volume(self, mean_um: float, std_um: float) -> float: ...

class Spectrum:
    def __init__(self, wavelength_nm: ArrayLike, mus_prime_per_cm: ArrayLike,
                 sigma_per_cm: Optional[ArrayLike] = None, per_mm: bool = False,
                 source: str = "array") -> None: ...
    @staticmethod
    def read_csv(path: str, per_mm: bool = False) -> Spectrum: ...
    @property
    def source(self) -> str: ...
    @property
    def wavelength_nm(self) -> NDArray[np.float64]: ...
    @property
    def mus_prime_per_cm(self) -> NDArray[np.float64]: ...
    @property
    def sigma_per_cm(self) -> Optional[NDArray[np.float64]]: ...
    def __len__(self) -> int: ...

class FittedMode:
    name: str
    v: float
    mean_um: float
    std_um: float
    v_se: float
    mean_se_um: float
    std_se_um: float

class FitMinimum:
    modes: list[FittedMode]
    cost: float
    starts: int
    converged: bool

class FitResult:
    modes: list[FittedMode]
    fitted_modes: list[Mode]
    cost: float
    rms_relative: float
    reduced_chi2: float
    converged: bool
    solver_message: str
    minima: list[FitMinimum]
    covariance_available: bool
    parameter_names: list[str]
    correlation: Optional[NDArray[np.float64]]
    condition_number: float
    ill_conditioned: bool
    warnings: list[str]
    notes: list[str]
    host: str
    fitted_per_cm: NDArray[np.float64]
    mode_fitted_per_cm: NDArray[np.float64]
    quadrature_error: float
    kernel_points: list[int]
    iterations: int
    evaluations: int
    seconds: float
    kernel_seconds: float

def fit(spectrum: Union[Spectrum, str, PathLike], guess: Sequence[Mode] = ..., *,
        preset: Optional[str] = None, host: Optional[IorLike] = None,
        extrapolate: bool = False, method: str = "ceres", starts: int = 32, seed: int = 1,
        min_cv: float = 0.1, max_cv: float = 2.0, mean_range: float = 10.0,
        fix_v: bool = False, loss: str = "none", loss_scale: float = 1.0,
        quadrature_tolerance: float = 1e-3, max_iterations: int = 200,
        per_mm: bool = False) -> FitResult: ...
