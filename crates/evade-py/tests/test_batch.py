"""evade.assess and evade.command on numpy arrays: equal to the Rust core per
pair to the bit, and timed beside the same formulas in vectorised numpy."""

from __future__ import annotations

import json
import os
import time

import numpy as np
import pytest

import evade
from evade import _evade
import numpy_model

N = 1_000_000


def bits_equal(a: np.ndarray, b: np.ndarray) -> bool:
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    if a.dtype == np.float64:
        return bool(np.array_equal(a.view(np.uint64), b.view(np.uint64)))
    return bool(np.array_equal(a, b))


def pairs(n: int, seed: int = 15, special: bool = True):
    """n relative states at the paper's scale (R = 25): threats, clear and
    diverging pairs, pairs inside R, and (with `special`) a few exact
    head-ons, zero velocities, coincident positions, NaN and infinities."""
    g = np.random.default_rng(seed)
    r = g.uniform(-150.0, 150.0, (n, 3))
    v = g.uniform(-20.0, 20.0, (n, 3))
    # A third aimed near the intruder: r and v nearly opposed.
    k = n // 3
    v[:k] = -r[:k] / np.linalg.norm(r[:k], axis=1)[:, None] * g.uniform(1, 20, (k, 1))
    v[:k] += g.normal(0.0, 0.5, (k, 3))
    if special:
        m = max(n // 1000, 8)
        idx = g.choice(n, 6 * m, replace=False).reshape(6, m)
        v[idx[0]] = -r[idx[0]] * 0.1  # exact head-on (degenerate plane)
        v[idx[1]] = 0.0  # no relative motion
        r[idx[2]] = 0.0  # coincident
        r[idx[3], 0] = np.nan
        v[idx[4], 2] = np.inf
        r[idx[5]] *= 1e-14
    return r, v


def test_case7_by_hand():
    # MODEL §8 / evade-core's case-7 test: r = (−5, −100, 0), v = (0, 12, 0).
    a = evade.assess([-5.0, -100.0, 0.0], [0.0, 12.0, 0.0], 25.0, 20.0)
    assert evade.THREAT_STATUS_NAMES[a["status"]] == "threat"
    assert a["distance"] == pytest.approx(100.124_921_972_503_9, abs=1e-12)
    assert a["time_to_collide"] == pytest.approx(6.268_230_792_239_5, abs=1e-11)
    assert a["encounter_angle"] == pytest.approx(0.049_958_395_721_94, abs=1e-13)
    assert a["miss_angle"] == pytest.approx(0.252_358_123_816_45, abs=1e-13)
    assert a["threat_state"] == pytest.approx(0.031_906_929_822_62, abs=1e-14)
    # Inside the zone (2R = 50) the law acts: u = k·ξ.
    c = evade.command([-2.5, -45.0, 0.0], [0.0, 12.0, 0.0], 25.0, 20.0, gain=3.0)
    x = evade.assess([-2.5, -45.0, 0.0], [0.0, 12.0, 0.0], 25.0, 20.0)["threat_state"]
    assert evade.COMMAND_STATUS_NAMES[c["status"]] == "evading"
    assert c["rate"] == 3.0 * x
    assert c["acceleration"].shape == (3,)


def test_invalid_pairs_never_raise():
    r = np.array([[np.nan, 0, 0], [100.0, 0, 0], [100.0, 0, 0]])
    v = np.array([[0.0, 0, 0], [-1.0, 0, 0], [-1.0, 0, 0]])
    a = evade.assess(r, v, [25.0, -1.0, 25.0], [20.0, 20.0, 30.0])
    assert [evade.THREAT_STATUS_NAMES[s] for s in a["status"]] == ["invalid-input"] * 3
    assert np.isnan(a["distance"]).all() and (a["threat_state"] == 0).all()


def test_per_pair_radii_and_single_states_agree():
    r, v = pairs(1000, seed=3, special=False)
    radii = np.linspace(5.0, 60.0, 1000)
    batch = evade.assess(r, v, radii)
    for i in range(0, 1000, 97):
        one = evade.assess(r[i], v[i], radii[i])
        for k, col in batch.items():
            assert bits_equal(np.asarray(one[k], dtype=col.dtype), np.asarray(col[i])), k


def _best_of(k, f):
    best, out = float("inf"), None
    for _ in range(k):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return best, out


def test_million_pairs_equal_rust_bit_for_bit_and_timed_beside_numpy(capsys, record_property):
    r, v = pairs(N)
    # The Rust reference: evade_core::assess and Law::command of two bodies
    # (A at r with velocity v, radius 10; B at rest at the origin, radius
    # 10; clearance 5: R = 25 exactly), one call per pair.
    ref_a, ref_c = _evade.reference_per_pair(r, v, 10.0, 10.0, 5.0, 1.0)
    got = evade.assess(r, v, 25.0, 20.0)
    for k in ref_a:
        assert bits_equal(got[k], ref_a[k]), k
    cmd = evade.command(r, v, 25.0, 20.0, gain=1.0)
    for k in ref_c:
        assert bits_equal(cmd[k], ref_c[k]), k
    names = evade.THREAT_STATUS_NAMES
    counts = {names[s]: int(c) for s, c in zip(*np.unique(got["status"], return_counts=True))}
    assert counts["threat"] > N // 20 and counts["clear"] > N // 20, counts
    assert counts["invalid-input"] >= 2 * (N // 1000), counts

    # Timing: the same formulas in vectorised numpy, on the valid pairs, in
    # this run; best of 3 each.
    ok = np.isfinite(r).all(axis=1) & np.isfinite(v).all(axis=1)
    rv, vv = np.ascontiguousarray(r[ok]), np.ascontiguousarray(v[ok])
    t_np, ref = _best_of(3, lambda: numpy_model.assess(rv, vv, 25.0))
    t_ev, ours = _best_of(3, lambda: evade.assess(rv, vv, 25.0))
    t_ev1, _ = _best_of(3, lambda: evade.assess(rv, vv, 25.0, threads=1))
    # The numpy model is the same model: statuses agree and numbers to a
    # few ulps (numpy's sqrt/atan2/asin are not libm's bit for bit).
    assert np.mean(ref["status"] == ours["status"]) > 0.99999
    same = ref["status"] == ours["status"]
    for k in ("distance", "time_to_collide", "encounter_angle", "miss_angle", "threat_state"):
        a, b = ref[k][same], ours[k][same]
        fin = np.isfinite(a)
        assert np.array_equal(fin, np.isfinite(b)), k
        assert np.allclose(a[fin], b[fin], rtol=1e-9, atol=1e-12), k
    ratio = t_np / t_ev
    line = (
        f"assess {rv.shape[0]:,} pairs (best of 3): numpy {t_np * 1e3:.1f} ms, "
        f"evade {t_ev * 1e3:.1f} ms on every core ({ratio:.1f}x), "
        f"{t_ev1 * 1e3:.1f} ms on one thread ({t_np / t_ev1:.1f}x)"
    )
    record_property("numpy_s", t_np)
    record_property("evade_s", t_ev)
    record_property("evade_one_thread_s", t_ev1)
    with capsys.disabled():
        print("\n" + line)
    out = os.environ.get("EVADE_TIMINGS")
    if out:
        with open(out, "a") as f:
            f.write(
                json.dumps(
                    {"test": "assess_1e6", "numpy_s": t_np, "evade_s": t_ev, "evade_one_thread_s": t_ev1}
                )
                + "\n"
            )
    # The aim is 5x (see the README for what was measured); the check only
    # asks evade to be faster, leaving room for a loaded machine.
    assert ratio > 1.2, line


# ------------------------------------------------------------ robust profile

OFF = dict(margin_sigmas=0.0, delay_margin=False, limit_aware_plane=False,
           time_activation=False, hysteresis=0.0)


def test_robust_with_every_piece_off_is_the_paper_law():
    # MODEL §9: with no margin, the zone's activation, the paper's plane and
    # no hysteresis the robust profile is the paper's law, bit for bit.
    r, v = pairs(20_000, seed=5)
    paper = evade.command(r, v, 25.0, 20.0, gain=2.0, zone_radius=150.0)
    robust = evade.command(r, v, 25.0, 20.0, gain=2.0, zone_radius=150.0, profile="robust", **OFF)
    for k in paper:
        assert bits_equal(robust[k], paper[k]), k
    active = np.isin(robust["status"], [4, 5])
    assert active.sum() > 1000
    assert (robust["margin"] == 0).all() and (robust["plane"] == 0).all()


def test_robust_margin_and_aim_of_case7_by_hand():
    # Case 7 at t = 0: r = (−5, −100, 0), v = (0, 12, 0), R = 25, τ = 0.1 s,
    # no covariance: m = v_t·τ, v_t = |r × v|/d = 60/√10025 [19]; engaged,
    # the aim is (R + m)(1 + h), h = 0.1. With isotropic covariances σ_r² = 4
    # m², σ_v² = 0.01 (m/s)², the uncertainty of the miss is σ_y² = σ_r² +
    # t²·σ_v² and m gains 2σ_y: to closest approach t = t_cpa = −r·v/|v|² =
    # 1200/144 s; over the correction horizon (MODEL §9.1, the multirotor:
    # a = min(5, 1.5·12) = 5 m/s², the largest margin R/2 = 12.5 m) t =
    # 1.5·(√(2·12.5/5) + 0.1) s.
    r = [[-5.0, -100.0, 0.0]] * 3
    v = [[0.0, 12.0, 0.0]] * 3
    pc = np.zeros((3, 3, 3))
    pc[2] = 4.0 * np.eye(3)
    vc = np.zeros((3, 3, 3))
    vc[2] = 0.01 * np.eye(3)
    args = dict(zone_radius=150.0, profile="robust", delay=0.1, limits="multirotor", own_velocity=v,
                engaged=[False, True, False], position_covariance=pc, velocity_covariance=vc)
    c = evade.command(r, v, 25.0, 20.0, margin_horizon=False, **args)
    m = 60.0 / np.sqrt(10025.0) * 0.1
    assert c["margin"][0] == pytest.approx(m, rel=1e-15)
    assert c["aim_radius"][0] == pytest.approx(25.0 + m, rel=1e-15)
    assert c["aim_radius"][1] == pytest.approx((25.0 + m) * 1.1, rel=1e-15)
    t_cpa = 1200.0 / 144.0
    assert c["time_to_cpa"][0] == pytest.approx(t_cpa, rel=1e-15)
    assert c["margin"][2] == pytest.approx(m + 2.0 * np.sqrt(4.0 + t_cpa**2 * 0.01), rel=1e-14)
    h = evade.command(r, v, 25.0, 20.0, **args)
    t_h = 1.5 * (np.sqrt(2.0 * 12.5 / 5.0) + 0.1)
    assert t_h < t_cpa
    assert h["margin"][2] == pytest.approx(m + 2.0 * np.sqrt(4.0 + t_h**2 * 0.01), rel=1e-14)
    assert h["margin"][0] == c["margin"][0]


def test_robust_process_noise_widens_only_the_exit_by_hand():
    # A head-on pass missing by 32 m (R = 25 m, r_A + r_B = 1 m), σ_r² = 1 m²,
    # σ_v² = 0.25 (m/s)², the tracker's process noise q = 1 m²/s³, zone
    # activation, 5 m/s² and 1 rad/s at 10 m/s: the correction horizon is
    # t_h = √(2·12.5/5) + 0.1 s, the entry margin 2·√(1 + 0.25·t_h²). Engaged,
    # the entry's aim (R + m)·1.1 would let the intruder go; the exit of the
    # hysteresis (MODEL §9.1) holds it while the miss is inside the sphere
    # whose σ_y² also holds q·t_h³/3. Not engaged, or the piece off: idle.
    r = [[-32.0, -400.0, 0.0]] * 2
    v = [[0.0, 20.0, 0.0]] * 2
    own = [[0.0, 10.0, 0.0]] * 2
    pc = np.stack([np.eye(3)] * 2)
    vc = np.stack([0.25 * np.eye(3)] * 2)
    args = dict(zone_radius=1000.0, profile="robust", delay=0.1, delay_margin=False,
                time_activation=False, own_velocity=own,
                limits={"max_acceleration": 5.0, "max_turn_rate": 1.0},
                engaged=[False, True], position_covariance=pc, velocity_covariance=vc)
    c = evade.command(r, v, 25.0, 1.0, process_noise=1.0, **args)
    t_h = np.sqrt(2.0 * 12.5 / 5.0) + 0.1
    entry = 2.0 * np.sqrt(1.0 + 0.25 * t_h**2)
    exit_ = 2.0 * np.sqrt(1.0 + 0.25 * t_h**2 + t_h**3 / 3.0)
    assert (25.0 + entry) * 1.1 < 32.0 < (25.0 + exit_) * 1.1
    names = evade.COMMAND_STATUS_NAMES
    assert names[c["status"][0]] != "evading"
    assert c["margin"][0] == pytest.approx(entry, rel=1e-14)
    assert names[c["status"][1]] == "evading"
    assert c["margin"][1] == pytest.approx(exit_, rel=1e-14)
    assert c["aim_radius"][1] == pytest.approx((25.0 + exit_) * 1.1, rel=1e-14)
    off = evade.command(r, v, 25.0, 1.0, process_noise=1.0, margin_process_noise=False, **args)
    assert names[off["status"][1]] != "evading"
    assert off["margin"][1] == pytest.approx(entry, rel=1e-14)
    for bad in (-1.0, float("nan"), float("inf")):
        with pytest.raises(evade.EvadeError, match="process_noise"):
            evade.command(r, v, 25.0, 1.0, process_noise=bad, **args)


def test_robust_limits_change_the_plane_and_are_never_exceeded():
    # A vertical miss (the intruder passes above): the paper's plane asks
    # for a descent. At the multirotor's descent limit (3 m/s down already)
    # the limit-aware plane turns instead, and the acceleration it asks for
    # has no downward part.
    r = [[0.0, -60.0, -4.0]]
    v = [[0.0, 10.0, 0.0]]
    own = [[0.0, 10.0, -3.0]]
    free = evade.command(r, v, 25.0, 20.0, own_velocity=own, zone_radius=150.0,
                         profile="robust")
    limited = evade.command(r, v, 25.0, 20.0, own_velocity=own, zone_radius=150.0,
                            profile="robust", limits="multirotor")
    assert free["acceleration"][0, 2] < 0
    assert limited["plane"][0] != 0
    assert limited["acceleration"][0, 2] >= 0
    assert np.linalg.norm(limited["acceleration"][0]) <= 5.0 + 1e-9
    custom = evade.command(r, v, 25.0, 20.0, own_velocity=own, zone_radius=150.0,
                           profile="robust",
                           limits=dict(max_acceleration=5.0, max_turn_rate=1.5, max_speed=15.0,
                                       max_climb_rate=5.0, max_descent_rate=3.0))
    for k in limited:
        assert bits_equal(custom[k], limited[k]), k


def test_robust_options_are_checked_by_name():
    r, v = [0.0, -60.0, 0.0], [0.0, 10.0, 0.0]
    with pytest.raises(evade.EvadeError, match="activation_factor"):
        evade.command(r, v, 25.0, profile="robust", activation_factor=0.5)
    with pytest.raises(evade.EvadeError, match="unknown robust option"):
        evade.command(r, v, 25.0, profile="robust", margin_sigma=2.0)
    with pytest.raises(evade.EvadeError, match="limits.max_turn_rate"):
        evade.command(r, v, 25.0, own_velocity=v, profile="robust", limits=dict(max_turn_rate=-1.0))
    with pytest.raises(evade.EvadeError, match="limits"):
        evade.command(r, v, 25.0, own_velocity=v, profile="robust", limits="helicopter")
    with pytest.raises(evade.EvadeError, match="limits.max_speed"):
        evade.command(r, v, 25.0, own_velocity=v, profile="robust", limits=dict(max_speed="fast"))
    with pytest.raises(evade.EvadeError, match="limits.max_sped"):
        evade.command(r, v, 25.0, own_velocity=v, profile="robust", limits=dict(max_sped=15.0))
    with pytest.raises(evade.EvadeError, match="hysteresis"):
        evade.command(r, v, 25.0, profile="robust", hysteresis="some")
    with pytest.raises(evade.EvadeError, match="own_velocity"):
        evade.command(r, v, 25.0, profile="robust", limits="multirotor")
    with pytest.raises(ValueError, match="engaged"):
        evade.command([r, r], [v, v], 25.0, profile="robust", engaged=[True, False, True])
    with pytest.raises(evade.EvadeError, match="profile"):
        evade.command(r, v, 25.0, profile="fast")
    with pytest.raises(evade.EvadeError, match="limits"):
        evade.command(r, v, 25.0, limits="multirotor")
    with pytest.raises(ValueError, match="position_covariance"):
        evade.command([r, r], [v, v], 25.0, profile="robust", position_covariance=np.zeros((3, 3, 2)))
