"""Type stubs of the compiled module relsafe._relsafe (docs/python.md)."""
from typing import Any, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
NDArray = npt.NDArray[np.float64]

__version__: str

class InputError(ValueError):
    """Bad input: the message names the file or argument, the key and what was expected."""

class ConditionParams:
    R: float
    alpha: float
    w: float
    gamma: float
    kb: float
    eta: float
    M: float
    Mdot: float
    gamma_h: float
    m1: float
    m2: float
    def __init__(self, *, R: float = 0.5, alpha: float = 0.5, w: float = 0.5, gamma: float = 0.3,
                 kb: float = 0.7072, eta: float = 0.5, M: float = 0.1, Mdot: float = 0.0, gamma_h: float = 16.0,
                 m1: float = 0.125, m2: float = 0.02) -> None: ...

def families() -> str: ...
def halfplane(family: str, params: ConditionParams, p_hat: ArrayLike) -> tuple[NDArray, float]: ...

class SafetyFilter:
    family: str
    params: ConditionParams
    v_box: NDArray
    activation_range: float
    moment_inflation: float
    def __init__(self, family: str, params: ConditionParams, *, v_box: Optional[ArrayLike] = None,
                 activation_range: float = 2.0, moments_from_estimator: bool = True,
                 moment_inflation: float = 1.0) -> None: ...
    @classmethod
    def from_parameter_set(cls, family: str, params: "ParameterSet", robot: int = 0, **options: Any) -> "SafetyFilter": ...
    def velocity(self, v_ref: ArrayLike, p_hat: ArrayLike, covariance: Optional[ArrayLike] = None,
                 min_range: Optional[float] = None) -> NDArray: ...
    def filter(self, v_ref: ArrayLike, p_hat: ArrayLike, covariance: Optional[ArrayLike] = None,
               min_range: Optional[float] = None) -> dict[str, Any]: ...
    def filter_many(self, v_ref: ArrayLike, p_hat: ArrayLike, covariance: Optional[ArrayLike] = None,
                    min_range: Optional[ArrayLike] = None, *, threads: int = 0) -> dict[str, np.ndarray]: ...
    def filter_neighbours(self, v_ref: ArrayLike, p_hat: ArrayLike, covariance: Optional[ArrayLike] = None,
                          share: float = 0.5, min_range: Optional[ArrayLike] = None) -> dict[str, Any]: ...

class SingleIntegratorCertificate:
    filter: SafetyFilter
    share: float
    last_feasible: bool
    def __init__(self, filter: SafetyFilter, share: float = 0.5) -> None: ...
    def __call__(self, dxi: ArrayLike, x: ArrayLike, estimates: Optional[ArrayLike] = None,
                 covariances: Optional[ArrayLike] = None) -> NDArray: ...

class UnicycleCertificate:
    single_integrator: SingleIntegratorCertificate
    projection_distance: float
    def __init__(self, single_integrator: SingleIntegratorCertificate, projection_distance: float) -> None: ...
    def __call__(self, dxu: ArrayLike, x: ArrayLike) -> NDArray: ...

class TagLayout:
    tags_self: NDArray
    tags_other: NDArray
    num_ranges: int
    def __init__(self, tags_self: ArrayLike, tags_other: ArrayLike) -> None: ...
    def swapped(self) -> "TagLayout": ...

def ranges(x: ArrayLike, layout: TagLayout) -> NDArray: ...

class RelativeEkf:
    state: NDArray
    covariance: NDArray
    position_covariance: NDArray
    layout: TagLayout
    def __init__(self, layout: TagLayout, x0: ArrayLike, P0: ArrayLike, *, Q: Optional[ArrayLike] = None,
                 range_variance: float = 0.01, beta: float = 0.0, prediction: str = "euler_thesis",
                 update: str = "joint") -> None: ...
    def predict(self, u_self: ArrayLike, u_other: ArrayLike, Ts: float) -> None: ...
    def update(self, ranges: ArrayLike, valid: Optional[Sequence[bool]] = None) -> dict[str, float]: ...
    def nees(self, truth: ArrayLike) -> float: ...

class ParameterSet:
    name: str
    description: str
    source: str
    R: float
    alpha: float
    w: list[float]
    gamma: list[float]
    kb: float
    eta: float
    iss_M: float
    iss_Mdot: float
    m1: float
    m2: float
    gamma_h: float
    rho_max: float
    v_box: NDArray
    omega: list[float]
    tags1: NDArray
    tags2: NDArray
    def condition_params(self, robot: int = 0) -> ConditionParams: ...
    def layout_for(self, robot: int = 0) -> TagLayout: ...

def load_parameter_set(path: str, overrides: Sequence[str] = ...) -> ParameterSet: ...
def parse_parameter_set(yaml_text: str, source: str = "<string>") -> ParameterSet: ...

class Scenario:
    name: str
    description: str
    source: str
    variant: str
    params: ParameterSet
    runs: int
    seed: int
    duration: float
    Ts: float
    family: str
    estimator: str

def load_scenario(path: str, overrides: Sequence[str] = ..., filter: str = "", variant: str = "") -> list[Scenario]: ...
def parse_scenario(yaml_text: str, source: str = "<string>", overrides: Sequence[str] = ..., filter: str = "",
                   variant: str = "") -> list[Scenario]: ...
def simulate(scenario: Union[str, Scenario, Sequence[Scenario]], overrides: Sequence[str] = ...,
             runs: Optional[int] = None, seed: Optional[int] = None, *, series: int = 1, threads: int = 0,
             filter: str = "", variant: str = "") -> dict[str, Any]: ...

def replay(log: str, params: str = "", *, Q: Optional[float] = None, V: Optional[float] = None,
           P0: Optional[float] = None, beta: Optional[float] = None, gate_sigma: float = 0.0,
           calibrate_bias: Union[bool, tuple[float, float]] = False, families: Optional[Sequence[str]] = None,
           activation_range: float = 2.0, init: Optional[ArrayLike] = None,
           unicycle: Optional[float] = None) -> dict[str, Any]: ...

def certificate_claim_ids() -> list[str]: ...
def certify(params: Union[str, ParameterSet], claims: Optional[Sequence[str]] = None, *, budget_seconds: float = 1200.0,
            max_boxes: int = 4000000, falsifier_budget: int = 20000, seed: int = 1, threads: int = 0) -> dict[str, Any]: ...

def falsify(params: Union[str, ParameterSet], claims: Optional[Sequence[str]] = None, *, budget: int = 20000,
            seed: int = 1, threads: int = 0, time_budget: float = 300.0, use_ipopt: bool = True,
            covariance: Optional[ArrayLike] = None) -> dict[str, Any]: ...
def counterexample(params: Union[str, ParameterSet], claim: str, *, robot: int = 1, budget: int = 20000, seed: int = 1,
                   time_budget: float = 300.0) -> dict[str, Any]: ...

def observability_map(params: Union[str, ParameterSet], grid: str = "", *, threads: int = 0,
                      rank_tolerance: float = ...) -> dict[str, Any]: ...
