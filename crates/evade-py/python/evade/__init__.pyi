"""Type stubs of evade (see the module's docstrings)."""

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import campaign as campaign

PathLike = Union[str, os.PathLike[str]]
ArrayLike = npt.ArrayLike

__version__: str
THREAT_STATUS_NAMES: List[str]
COMMAND_STATUS_NAMES: List[str]

class EvadeError(ValueError):
    """A scenario, campaign, recording or option that evade refuses."""

def assess(
    r: ArrayLike,
    v: ArrayLike,
    protected_radius: ArrayLike,
    hit_radius: Optional[ArrayLike] = ...,
    *,
    threads: Optional[int] = ...,
) -> Dict[str, Any]:
    """Threat assessment of N pairs: dict of arrays (status, threat, distance,
    speed, radial_speed, tangential_speed, time_to_collide, encounter_angle,
    miss_angle, to_evade_angle, miss_distance, threat_state)."""

def command(
    r: ArrayLike,
    v: ArrayLike,
    protected_radius: ArrayLike,
    hit_radius: Optional[ArrayLike] = ...,
    own_velocity: Optional[ArrayLike] = ...,
    *,
    gain: float = ...,
    zone_factor: float = ...,
    zone_radius: Optional[float] = ...,
    actuation: str = ...,
    min_efficiency: float = ...,
    degenerate_turn: str = ...,
    max_turn_rate: float = ...,
    pole_margin: float = ...,
    profile: str = ...,
    limits: Union[None, str, Dict[str, float]] = ...,
    position_covariance: Optional[ArrayLike] = ...,
    velocity_covariance: Optional[ArrayLike] = ...,
    engaged: Optional[ArrayLike] = ...,
    threads: Optional[int] = ...,
    **robust: Union[float, bool],
) -> Dict[str, Any]:
    """Avoidance commands of N pairs: dict of arrays (status, rate, saturated,
    axis, acceleration, delivered_rate, threat_state; with
    ``profile="robust"`` also margin, aim_radius, time_to_cpa,
    time_to_collide, time_needed, plane)."""

def run(
    case: Optional[int] = ...,
    scenario: Optional[PathLike] = ...,
    toml: Optional[str] = ...,
    *,
    dt: Optional[float] = ...,
    t_end: Optional[float] = ...,
) -> Dict[str, Any]:
    """`evade run --json` plus the recording as numpy arrays."""

def paper(*, dt: Optional[float] = ..., t_end: Optional[float] = ...) -> List[Dict[str, Any]]:
    """`evade paper --json`, each case with its recording."""

def replay(
    path: PathLike,
    *,
    protected_radius: float = ...,
    gain: float = ...,
    zone_radius: Optional[float] = ...,
    closed_loop: bool = ...,
    dt: float = ...,
    method: str = ...,
    recovery_time: float = ...,
    wind: Union[None, str, Tuple[float, float]] = ...,
) -> Dict[str, Any]:
    """`evade replay FILE --json` plus the per-step rows as arrays."""
