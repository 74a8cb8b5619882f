from typing import Optional, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .spectral import IorLike

class Model:
    def __init__(self, model: str = "ridged", *, theta_r_deg: float = 10.0,
                 alpha_u: float = 0.1, alpha_v: float = 0.1, eta: float = 1.5,
                 rho_d: float = 0.2, profile: str = "product", amplitude_um: float = 9.0,
                 wavelength_u_um: float = 150.0, wavelength_v_um: float = 50.0,
                 ior: Optional[IorLike] = None) -> None: ...
    def describe(self) -> str: ...
    def eval(self, wi: ArrayLike, wo: ArrayLike,
             wavelength_nm: ArrayLike = 550.0) -> Union[float, NDArray[np.float64]]: ...
    def pdf(self, wi: ArrayLike, wo: ArrayLike,
            wavelength_nm: ArrayLike = 550.0) -> Union[float, NDArray[np.float64]]: ...
    def sample(self, wi: ArrayLike, u: ArrayLike,
               wavelength_nm: ArrayLike = 550.0) -> dict[str, NDArray]:
        """Keys wo (N, 3), pdf, weight (N,) and valid (N,) bool."""

def model_names() -> list[str]: ...
def ridged(*, theta_r_deg: float = 10.0, alpha_u: float = 0.1, alpha_v: float = 0.1,
           eta: float = 1.5, rho_d: float = 0.2, ior: Optional[IorLike] = None) -> Model: ...
def sinusoid(*, profile: str = "product", amplitude_um: float = 9.0,
             wavelength_u_um: float = 150.0, wavelength_v_um: float = 50.0,
             alpha_u: float = 0.0, alpha_v: float = 0.0, eta: float = 1.5,
             rho_d: float = 0.2, ior: Optional[IorLike] = None) -> Model: ...
def microfacet(distribution: str = "ggx", *, alpha_u: float = 0.1, alpha_v: float = 0.1,
               eta: float = 1.5, ior: Optional[IorLike] = None) -> Model: ...
