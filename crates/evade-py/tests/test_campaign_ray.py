"""Campaigns split across Ray workers equal the single-process campaign."""

from __future__ import annotations

import json
import os
import time

import numpy as np
import pytest

import evade
from test_batch import bits_equal

# 20,000 by default; CI sets a small N (EVADE_RAY_ENCOUNTERS=2000).
ENCOUNTERS = int(os.environ.get("EVADE_RAY_ENCOUNTERS", "20000"))
SEED = 15


def same_result(a: dict, b: dict) -> None:
    assert {k: v for k, v in a.items() if k != "rows"} == {
        k: v for k, v in b.items() if k != "rows"
    }
    assert list(a["rows"]) == list(b["rows"])
    for k in a["rows"]:
        assert bits_equal(a["rows"][k], b["rows"][k]), k


def test_shards_equal_one_run_on_ray(ray_runtime, tmp_path):
    n = 60
    single = evade.campaign.run(encounters=n, seed=4)
    same_result(evade.campaign.run_ray(encounters=n, seed=4, shards=2), single)
    same_result(evade.campaign.run_ray(encounters=n, seed=4, shards=3), single)
    # Shards flown one by one (a batch job array) and merged.
    dirs = [tmp_path / f"s{i}" for i in range(2)]
    for i, d in enumerate(dirs):
        evade.campaign.run_shard(i, 2, d, encounters=n, seed=4)
    same_result(evade.campaign.merge(dirs), single)


def test_ray_shards_resume(ray_runtime, tmp_path):
    n = 300
    single = evade.campaign.run(encounters=n, seed=8)
    out = tmp_path / "ray"
    same_result(evade.campaign.run_ray(encounters=n, seed=8, shards=2, out=out), single)
    # Kill shard 1 after its first chunk: keep only what that chunk wrote.
    shard = out / "shard-1-of-2"
    first = (shard / "encounters.chunks").read_text().splitlines()[0]
    _, end, _ = first.split(",")
    with open(shard / "encounters.csv", "r+b") as f:
        f.truncate(int(end))
    (shard / "encounters.chunks").write_text(first + "\n")
    kept = (out / "shard-0-of-2" / "encounters.chunks").read_text()
    same_result(evade.campaign.run_ray(encounters=n, seed=8, shards=2, out=out), single)
    # Shard 0 was complete: verified and kept as it was; shard 1 continued
    # after its surviving chunk.
    assert (out / "shard-0-of-2" / "encounters.chunks").read_text() == kept
    assert (shard / "encounters.chunks").read_text().splitlines()[0] == first
    assert len((shard / "encounters.chunks").read_text().splitlines()) > 1
    # A different campaign in the same directories is refused.
    with pytest.raises(evade.EvadeError, match="differs"):
        evade.campaign.run_ray(encounters=n, seed=9, shards=2, out=out)


@pytest.mark.slow
def test_large_campaign_on_two_ray_workers_is_identical(ray_runtime, capsys):
    t = time.perf_counter()
    single = evade.campaign.run(encounters=ENCOUNTERS, seed=SEED)
    t_single = time.perf_counter() - t
    times = {}
    for k in (1, 2):
        t = time.perf_counter()
        got = evade.campaign.run_ray(encounters=ENCOUNTERS, seed=SEED, shards=k)
        times[k] = time.perf_counter() - t
        same_result(got, single)
    line = (
        f"campaign {ENCOUNTERS:,} encounters x {len(single['methods'])} methods: "
        f"one process (all cores) {t_single:.1f} s; Ray 1 shard {times[1]:.1f} s, "
        f"2 shards {times[2]:.1f} s ({times[1] / times[2]:.2f}x)"
    )
    with capsys.disabled():
        print("\n" + line)
    out = os.environ.get("EVADE_TIMINGS")
    if out:
        with open(out, "a") as f:
            f.write(
                json.dumps(
                    {
                        "test": "campaign_ray",
                        "encounters": ENCOUNTERS,
                        "single_s": t_single,
                        "ray_1_shard_s": times[1],
                        "ray_2_shards_s": times[2],
                    }
                )
                + "\n"
            )
