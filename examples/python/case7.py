"""Reproduce the paper's case 7 (front encounter, non-cooperative) with the
Python package and plot it with matplotlib when it is installed.

    python examples/python/case7.py [--out case7.png]

Prints the metrics `evade run --case 7 --json` prints; the figure shows both
trajectories (top view), the distance against R, and the threat state ξ and
command u of A against B over time.
"""

from __future__ import annotations

import argparse

import numpy as np

import evade


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="case7.png", help="figure file (default case7.png)")
    args = p.parse_args()

    run = evade.run(case=7)
    a, b = run["vehicles"]
    pair = run["pairs"][0]
    print(run["name"])
    print(f"  A: deflection {a['deflection_deg']:.2f} deg, kinetic-energy change {a['ke_change']:.3f}")
    print(
        f"  min separation {pair['min_separation']:.3f} at t = {pair['t_min_separation']:.2f} s, "
        f"law active from t = {pair['activation_time']:.3f} s, hit: {pair['hit']}"
    )

    rec = run["recording"]
    ab = rec["pairs"][("A", "B")]
    # The model at t = 0 from the recorded relative state (R = 25, r_A + r_B = 20).
    first = evade.assess(ab["relative_position"][0], ab["relative_velocity"][0], 25.0, 20.0)
    print(f"  at t = 0: time to collide {first['time_to_collide']:.3f} s, xi = {first['threat_state']:.5f} rad/s")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no figure")
        return
    fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(13, 4))
    for name, style in (("A", "-"), ("B", "--")):
        pos = rec["vehicles"][name]["position"]
        ax1.plot(pos[:, 0], pos[:, 1], style, label=name)
    ax1.set_aspect("equal")
    ax1.set_xlabel("x east (m)")
    ax1.set_ylabel("y north (m)")
    ax1.set_title("trajectories (top view)")
    ax1.legend()
    ax2.plot(ab["t"], ab["distance"], label="d")
    ax2.axhline(25.0, color="k", lw=0.8, ls=":", label="R = 25")
    ax2.set_xlabel("t (s)")
    ax2.set_ylabel("distance (m)")
    ax2.legend()
    ax3.plot(ab["t"], np.where(np.isfinite(ab["threat_state"]), ab["threat_state"], np.nan), label="xi")
    ax3.plot(ab["t"], ab["rate"], label="u of A")
    ax3.set_xlabel("t (s)")
    ax3.set_ylabel("rad/s")
    ax3.legend()
    fig.suptitle(run["name"])
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
