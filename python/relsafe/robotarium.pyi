from typing import Any, Callable, Optional, Union

import numpy.typing as npt

from ._relsafe import SingleIntegratorCertificate, UnicycleCertificate

def robotarium_alpha(barrier_gain: float, safety_radius: float) -> float: ...
def create_si_barrier_certificate(barrier_gain: float = 100, safety_radius: float = 0.17, magnitude_limit: float = 0.2,
                                  *, family: str = "cor1", alpha: Optional[float] = None, share: float = 0.5,
                                  gamma: float = 0.0, eta: float = 0.5, activation_range: float = ...,
                                  moment_inflation: float = 1.0, estimates: Optional[npt.ArrayLike] = None,
                                  covariances: Optional[npt.ArrayLike] = None
                                  ) -> Union[SingleIntegratorCertificate, Callable[..., Any]]: ...
def create_uni_barrier_certificate(barrier_gain: float = 100, safety_radius: float = 0.12,
                                   projection_distance: float = 0.05, magnitude_limit: float = 0.2,
                                   **options: Any) -> UnicycleCertificate: ...
