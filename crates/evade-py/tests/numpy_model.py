"""The threat assessment of MODEL §3–5 written as vectorised numpy: the same
formulas as evade-core (equations [13]–[29]), for timing evade.assess against
what one would write in numpy. Valid input only (finite states, R > 0)."""

from __future__ import annotations

import numpy as np

MIN_DISTANCE = 1e-12
MIN_RELATIVE_SPEED = 1e-12


def assess(r: np.ndarray, v: np.ndarray, protected_radius: float) -> dict:
    R = protected_radius
    d = np.sqrt(np.einsum("ij,ij->i", r, r))  # d = |r|
    speed = np.sqrt(np.einsum("ij,ij->i", v, v))  # |v|
    with np.errstate(divide="ignore", invalid="ignore"):
        inv_d = 1.0 / d
        radial = np.einsum("ij,ij->i", r * inv_d[:, None], v)  # [16] v_r = r·v/d
        c = np.cross(r, v)
        tangential = np.sqrt(np.einsum("ij,ij->i", c, c)) * inv_d  # [19] v_t = |r×v|/d
        coincident = d < MIN_DISTANCE
        radial = np.where(coincident, 0.0, radial)
        tangential = np.where(coincident, speed, tangential)
        closing = radial < 0.0
        gap = d - R
        etc = np.where(closing, np.where(gap <= 0.0, 0.0, gap / -radial), np.inf)  # [13]
        still = speed < MIN_RELATIVE_SPEED
        y = np.where(still, d, d * tangential / speed)  # [24] y = d·v_t/|v|
        inside = d <= R
        status = np.select(
            [inside, still, ~closing, y >= R],
            [1, 2, 3, 4],
            default=5,
        ).astype(np.uint8)
        etc = np.where(~inside & still, np.inf, etc)
        xi = np.where(
            status == 5,
            speed * (R - y) / (d * (d - R)),  # [29], MODEL §5's form
            np.where(inside & closing, np.inf, 0.0),
        )
        psi = np.where(still | coincident, 0.0, np.arctan2(tangential, -radial))  # [22]
        psi_miss = np.where(inside, np.pi / 2, np.arcsin(np.minimum(1.0, R / d)))  # [23]
    return {
        "status": status,
        "distance": d,
        "speed": speed,
        "radial_speed": radial,
        "tangential_speed": tangential,
        "time_to_collide": etc,
        "encounter_angle": psi,
        "miss_angle": psi_miss,
        "to_evade_angle": psi_miss - psi,
        "miss_distance": y,
        "threat_state": xi,
    }
