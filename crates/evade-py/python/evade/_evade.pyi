"""Type stubs of the extension module (use the wrappers in `evade`)."""

from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str
THREAT_STATUS_NAMES: List[str]
COMMAND_STATUS_NAMES: List[str]

class EvadeError(ValueError): ...

F64 = npt.NDArray[np.float64]

def assess(
    r: F64, v: F64, protected_radius: F64, hit_radius: Optional[F64] = ..., threads: Optional[int] = ...
) -> Dict[str, np.ndarray]: ...
def command(
    r: F64,
    v: F64,
    protected_radius: F64,
    hit_radius: Optional[F64],
    own_velocity: Optional[F64],
    law: Tuple[float, float, Optional[float], str, float, str, float, float],
    threads: Optional[int] = ...,
) -> Dict[str, np.ndarray]: ...
def command_robust(
    r: F64,
    v: F64,
    protected_radius: F64,
    hit_radius: Optional[F64],
    own_velocity: Optional[F64],
    law: Tuple[float, float, Optional[float], str, float, str, float, float],
    robust: Dict[str, Union[float, bool]],
    limits: Optional[Tuple[Optional[str], Optional[Tuple[float, ...]]]],
    position_covariance: Optional[F64] = ...,
    velocity_covariance: Optional[F64] = ...,
    engaged: Optional[npt.NDArray[np.bool_]] = ...,
    threads: Optional[int] = ...,
) -> Dict[str, np.ndarray]: ...
def reference_per_pair(
    r: F64, v: F64, own_radius: float, intruder_radius: float, clearance: float, gain: float = ...
) -> Tuple[Dict[str, np.ndarray], Dict[str, np.ndarray]]: ...
def run(
    case: Optional[int] = ...,
    scenario: Optional[str] = ...,
    toml: Optional[str] = ...,
    dt: Optional[float] = ...,
    t_end: Optional[float] = ...,
) -> Dict[str, Any]: ...
def paper(dt: Optional[float] = ..., t_end: Optional[float] = ...) -> List[Dict[str, Any]]: ...
def replay(
    path: str,
    protected_radius: float,
    gain: float,
    zone_radius: Optional[float],
    closed_loop: bool,
    dt: float,
    method: str,
    recovery_time: float,
    wind_calm: bool,
    wind: Optional[Tuple[float, float]],
) -> Dict[str, Any]: ...
def campaign_toml(
    encounters: Optional[int] = ..., seed: Optional[int] = ..., config: Optional[str] = ..., toml: Optional[str] = ...
) -> str: ...
def campaign_run(
    encounters: Optional[int] = ...,
    seed: Optional[int] = ...,
    config: Optional[str] = ...,
    toml: Optional[str] = ...,
    out: Optional[str] = ...,
    resume: bool = ...,
    threads: Optional[int] = ...,
) -> Dict[str, Any]: ...
def campaign_shard(toml: str, index: int, count: int, out: str, threads: Optional[int] = ...) -> int: ...
def campaign_merge(dirs: List[str]) -> Dict[str, Any]: ...
