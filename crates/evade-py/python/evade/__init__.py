"""evade: three-dimensional collision avoidance for UAVs from relative kinematics.

The threat model and avoidance law of ``docs/MODEL.md`` on numpy arrays of many
pairs at once (:func:`assess`, :func:`command`), the paper's cases and scenario
files (:func:`run`, :func:`paper`), recorded DAIDALUS / MIT LL encounters
(:func:`replay`) and Monte Carlo campaigns (:mod:`evade.campaign`, also split
across Ray workers). Every number is computed in Rust by the same functions the
``evade`` command uses, so results equal the command's to the last bit.
"""

from __future__ import annotations

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _evade
from ._evade import COMMAND_STATUS_NAMES, THREAT_STATUS_NAMES, EvadeError, __version__

__all__ = [
    "assess",
    "command",
    "run",
    "paper",
    "replay",
    "campaign",
    "EvadeError",
    "THREAT_STATUS_NAMES",
    "COMMAND_STATUS_NAMES",
    "__version__",
]

PathLike = Union[str, "os.PathLike[str]"]


def _states(name: str, x: Any) -> Tuple[np.ndarray, bool]:
    """(N, 3) float64 C-contiguous, and whether a single (3,) state was given."""
    a = np.ascontiguousarray(x, dtype=np.float64)
    if a.ndim == 1 and a.shape == (3,):
        return a.reshape(1, 3), True
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{name} must have shape (N, 3) or (3,), found {a.shape}")
    return a, False


def _radius(name: str, x: Any, n: int) -> np.ndarray:
    a = np.ascontiguousarray(x, dtype=np.float64).reshape(-1)
    if a.size != 1 and a.size != n:
        raise ValueError(f"{name} must be a number or an array of N = {n} numbers, found {a.size}")
    return a


_LIMITS = ("max_acceleration", "max_turn_rate", "min_speed", "max_speed", "max_climb_rate",
           "max_descent_rate")


def _limits(x: Any) -> Optional[Tuple[Optional[str], Optional[Tuple[float, ...]]]]:
    """None, a preset name, or a dict of limits (missing ones: no limit)."""
    if x is None:
        return None
    if isinstance(x, str):
        return (x, None)
    if isinstance(x, dict):
        unknown = sorted(set(x) - set(_LIMITS))
        if unknown:
            raise EvadeError(f"limits.{unknown[0]}: unknown limit (expected one of {', '.join(_LIMITS)})")
        default = {"min_speed": 0.0}
        values = []
        for k in _LIMITS:
            v = x.get(k, default.get(k, float("inf")))
            try:
                values.append(float(v))
            except (TypeError, ValueError):
                raise EvadeError(f"limits.{k}: expected a number, found {v!r}") from None
        return (None, tuple(values))
    raise EvadeError(f"limits: expected 'multirotor', 'fixed-wing' or a dict, found {x!r}")


def _matrices(name: str, x: Any, n: int) -> Optional[np.ndarray]:
    if x is None:
        return None
    a = np.ascontiguousarray(x, dtype=np.float64)
    if a.shape == (3, 3):
        a = np.broadcast_to(a, (n, 3, 3)).copy()
    if a.shape != (n, 3, 3):
        raise ValueError(f"{name} must have shape (N, 3, 3) or (3, 3) with N = {n}, found {a.shape}")
    return a


def _flags(name: str, x: Any, n: int) -> np.ndarray:
    a = np.ascontiguousarray(x, dtype=np.bool_).reshape(-1)
    if a.size == 1:
        a = np.full(n, bool(a[0]))
    if a.size != n:
        raise ValueError(f"{name} must be a boolean or an array of N = {n} booleans, found {a.size}")
    return a


def _single(d: Dict[str, np.ndarray]) -> Dict[str, Any]:
    return {k: (v[0] if v.ndim == 2 else v[0].item()) for k, v in d.items()}


def assess(
    r: Any,
    v: Any,
    protected_radius: Any,
    hit_radius: Any = None,
    *,
    threads: Optional[int] = None,
) -> Dict[str, Any]:
    """Threat assessment of N pairs (MODEL §3–5, equations [13]–[29]).

    Parameters
    ----------
    r : array_like, shape (N, 3) or (3,)
        Relative position r = p_A − p_B [3]: the own vehicle A in the intruder
        B's frame, units (m).
    v : array_like, shape (N, 3) or (3,)
        Relative velocity v = v_A − v_B [7], units/s.
    protected_radius : float or array_like of N
        R = r_A + r_B + r_clear [13], units; the threat is d < R.
    hit_radius : float or array_like of N, optional
        r_A + r_B (≤ R); defaults to R (no clearance). Reported only.
    threads : int, optional
        Threads to split the pairs between (default: one per core). The
        results do not depend on it.

    Returns
    -------
    dict of numpy arrays, one element per pair
        ``status`` (uint8 code, names in :data:`THREAT_STATUS_NAMES`),
        ``threat`` (bool: on a collision course, or inside R and closing),
        ``distance``, ``speed``, ``radial_speed`` [16], ``tangential_speed``
        [19], ``time_to_collide`` [13] (s, +inf when not closing),
        ``encounter_angle`` ψ [22], ``miss_angle`` ψ_miss [23],
        ``to_evade_angle`` (rad), ``miss_distance`` y [24] and
        ``threat_state`` ξ [29] (rad/s). Invalid pairs (non-finite numbers,
        a radius that is not positive, R < hit radius) get status
        ``invalid-input``, NaN numbers and ξ = 0; they never raise. With a
        single (3,) state the values are scalars.

    Each element equals, to the bit, the Rust core's assessment of that pair;
    the loop runs in Rust with the GIL released.
    """
    r2, one = _states("r", r)
    v2, _ = _states("v", v)
    if v2.shape != r2.shape:
        raise ValueError(f"v must have the shape of r, {r2.shape}; found {v2.shape}")
    n = r2.shape[0]
    pr = _radius("protected_radius", protected_radius, n)
    hr = None if hit_radius is None else _radius("hit_radius", hit_radius, n)
    out = _evade.assess(r2, v2, pr, hr, threads)
    return _single(out) if one else out


def command(
    r: Any,
    v: Any,
    protected_radius: Any,
    hit_radius: Any = None,
    own_velocity: Any = None,
    *,
    gain: float = 1.0,
    zone_factor: float = 2.0,
    zone_radius: Optional[float] = None,
    actuation: str = "relative",
    min_efficiency: float = 0.1,
    degenerate_turn: str = "right",
    max_turn_rate: float = 100.0,
    pole_margin: float = 1e-6,
    profile: str = "paper",
    limits: Any = None,
    position_covariance: Any = None,
    velocity_covariance: Any = None,
    engaged: Any = None,
    threads: Optional[int] = None,
    **robust: Any,
) -> Dict[str, Any]:
    """Avoidance commands of N pairs (MODEL §6, equations [30]–[35]; the
    robust profile MODEL §9).

    ``r``, ``v``, ``protected_radius`` and ``hit_radius`` are as for
    :func:`assess`. ``own_velocity`` (N, 3) is the own vehicle's world-frame
    velocity, used by ``gyroscopic`` and ``speed-preserving`` actuation
    (default: v, which the ``relative`` actuation does not use). The law's
    options are named as in scenario files: ``gain`` k_CA [32], the evasion
    zone ``zone_factor``·R or ``zone_radius``, ``actuation`` (relative,
    gyroscopic, speed-preserving with ``min_efficiency``),
    ``degenerate_turn`` (right, left, climb, descend), ``max_turn_rate``
    (rad/s) and ``pole_margin`` δ; ``threads`` as for :func:`assess`. An option out of its domain raises
    :class:`EvadeError` naming it.

    Returns a dict of numpy arrays: ``status`` (uint8, names in
    :data:`COMMAND_STATUS_NAMES`), ``rate`` u (rad/s), ``saturated``,
    ``axis`` n (N, 3), ``acceleration`` (N, 3, units/s²), ``delivered_rate``
    and ``threat_state`` ξ; each element equals the Rust law's command for
    that pair to the bit.

    ``profile="robust"`` gives the robust profile (``evade_core::robust``,
    what campaigns fly as ``cts``) instead of the paper's law; the law's
    options above are its base. It also takes:

    - ``limits``: what the vehicle can deliver, ``"multirotor"``,
      ``"fixed-wing"`` or a dict with ``max_acceleration``,
      ``max_turn_rate``, ``min_speed``, ``max_speed``, ``max_climb_rate``,
      ``max_descent_rate`` (missing: no limit); default none; with limits
      ``own_velocity`` is required (the limits bound it);
    - ``position_covariance``, ``velocity_covariance`` (N, 3, 3): the
      tracker's covariance of r and v (the margin's uncertainty term), and
      ``process_noise`` q (m²/s³, default 0): the spectral density of the
      white acceleration in the tracker's model, whose growth of the
      position error, q·t³/3, the margin of an engaged pair counts (MODEL
      §9.1);
    - ``engaged`` (N,) bool: the law was acting on the pair at the last
      accepted instant (the hysteresis); default all False;
    - the pieces, named as in campaign files' ``[cts]`` table:
      ``margin_sigmas`` (2), ``delay_margin`` (True), ``margin_horizon``
      (True), ``margin_process_noise`` (True), ``margin_floor`` (0),
      ``margin_max_fraction`` (0.5), ``limit_aware_plane`` (True),
      ``time_activation`` (True), ``activation_factor`` (1.5),
      ``hysteresis`` (0.1), and ``delay`` τ in s (0).

    The robust result adds ``margin`` m, ``aim_radius``, ``time_to_cpa``,
    ``time_to_collide``, ``time_needed`` (s) and ``plane`` (0 the reference
    plane, k its k-th 30° rotation about v); each element equals
    ``RobustLaw::command_relative`` of the pair to the bit.
    """
    r2, one = _states("r", r)
    v2, _ = _states("v", v)
    if v2.shape != r2.shape:
        raise ValueError(f"v must have the shape of r, {r2.shape}; found {v2.shape}")
    n = r2.shape[0]
    pr = _radius("protected_radius", protected_radius, n)
    hr = None if hit_radius is None else _radius("hit_radius", hit_radius, n)
    ov = None
    if own_velocity is not None:
        ov, _ = _states("own_velocity", own_velocity)
        if ov.shape != r2.shape:
            raise ValueError(f"own_velocity must have the shape of r, {r2.shape}; found {ov.shape}")
    law = (
        float(gain),
        float(zone_factor),
        None if zone_radius is None else float(zone_radius),
        str(actuation),
        float(min_efficiency),
        str(degenerate_turn),
        float(max_turn_rate),
        float(pole_margin),
    )
    if profile == "robust":
        if limits is not None and ov is None:
            raise EvadeError("own_velocity: needed with limits (they bound the own velocity)")
        out = _evade.command_robust(
            r2,
            v2,
            pr,
            hr,
            ov,
            law,
            robust,
            _limits(limits),
            _matrices("position_covariance", position_covariance, n),
            _matrices("velocity_covariance", velocity_covariance, n),
            None if engaged is None else _flags("engaged", engaged, n),
            threads,
        )
        return _single(out) if one else out
    if profile != "paper":
        raise EvadeError(f"profile: expected paper or robust, found {profile!r}")
    given = [k for k, x in (("limits", limits), ("position_covariance", position_covariance),
                            ("velocity_covariance", velocity_covariance), ("engaged", engaged)) if x is not None]
    given += sorted(robust)
    if given:
        raise EvadeError(f"{given[0]}: an option of profile='robust' (this call has profile='paper')")
    out = _evade.command(r2, v2, pr, hr, ov, law, threads)
    return _single(out) if one else out


def run(
    case: Optional[int] = None,
    scenario: Optional[PathLike] = None,
    toml: Optional[str] = None,
    *,
    dt: Optional[float] = None,
    t_end: Optional[float] = None,
) -> Dict[str, Any]:
    """Fly one scenario: a paper case (``case=7``), a scenario file
    (``scenario="file.toml"``) or scenario TOML text (``toml="..."``).

    Returns the dict ``evade run --json`` prints (``case``, ``name``,
    ``vehicles``, ``pairs``) plus ``recording``: ``{"vehicles": {name: {t,
    position, velocity, acceleration, rate, ...}}, "pairs": {(a, b): {t,
    relative_position, relative_velocity, distance, time_to_collide,
    encounter_angle, miss_angle, threat_state, rate, threat, status, ...}}}``
    as numpy arrays. ``dt`` and ``t_end`` override the scenario's as
    ``--dt``/``--t-end`` do. A bad file raises :class:`EvadeError` with the
    command's message (field and line).
    """
    return _evade.run(
        case=case,
        scenario=None if scenario is None else os.fspath(scenario),
        toml=toml,
        dt=dt,
        t_end=t_end,
    )


def paper(*, dt: Optional[float] = None, t_end: Optional[float] = None) -> List[Dict[str, Any]]:
    """All eight paper cases: the list ``evade paper --json`` prints, each
    entry with its ``recording`` as :func:`run` gives it."""
    return _evade.paper(dt=dt, t_end=t_end)


def replay(
    path: PathLike,
    *,
    protected_radius: float = 1219.2,
    gain: float = 1.0,
    zone_radius: Optional[float] = None,
    closed_loop: bool = False,
    dt: float = 0.05,
    method: str = "cts",
    recovery_time: float = 30.0,
    wind: Union[None, str, Tuple[float, float]] = None,
) -> Dict[str, Any]:
    """A recorded DAIDALUS / MIT LL encounter (``.daa``) through the model,
    as ``evade replay FILE --json`` with the same options.

    Returns that JSON object (``file``, ``protected_radius_m``, ``rows``,
    ``threat_rows``, ``closed_loop``) plus ``steps``, the per-step rows of
    ``evade replay --csv`` as arrays (time, intruder, DAIDALUS's horizontal
    and vertical separation, TCPA, DCPA, and our distance, time to collide,
    angles, ξ, threat, status, command), and ``closed_loop_samples`` (the
    flown ownship, or None). ``wind`` is None (the file's), ``"calm"`` or
    ``(from_deg, speed_mps)``.
    """
    calm = False
    w: Optional[Tuple[float, float]] = None
    if isinstance(wind, str):
        if wind.strip().lower() not in ("calm", "none"):
            raise EvadeError(f"wind: expected None, 'calm' or (from_deg, speed_mps), found {wind!r}")
        calm = True
    elif wind is not None:
        w = (float(wind[0]), float(wind[1]))
    return _evade.replay(
        os.fspath(path),
        float(protected_radius),
        float(gain),
        None if zone_radius is None else float(zone_radius),
        bool(closed_loop),
        float(dt),
        str(method),
        float(recovery_time),
        calm,
        w,
    )


from . import campaign  # noqa: E402  (needs the names above)
