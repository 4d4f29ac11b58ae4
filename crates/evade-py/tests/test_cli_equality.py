"""The Python functions return what the `evade` command prints, exactly."""

from __future__ import annotations

import numpy as np
import pytest

import evade
from conftest import REPO, cli_json, without


@pytest.mark.parametrize("case", range(1, 9))
def test_every_paper_case_equals_the_cli_json(evade_bin, case):
    got = evade.run(case=case)
    want = cli_json(evade_bin, "run", "--case", str(case), "--json")
    assert without(got, "recording") == want
    # The recording is the run's: its last pair sample is the closest point
    # bounded by the metric (the metric is over every step, samples coarser).
    pair = got["recording"]["pairs"][("A", "B")]
    assert pair["distance"].min() >= want["pairs"][0]["min_separation"] - 1e-12
    a = got["recording"]["vehicles"]["A"]
    assert a["position"].shape == (a["t"].size, 3)


def test_paper_equals_the_cli_json(evade_bin, tmp_path):
    got = evade.paper()
    want = cli_json(
        evade_bin, "paper", "--json", "--no-figures", "--out", str(tmp_path / "paper")
    )
    assert [without(r, "recording") for r in got] == want


def test_scenario_file_and_text_equal_the_cli(evade_bin):
    path = REPO / "scenarios" / "example.toml"
    want = cli_json(evade_bin, "run", str(path), "--json")
    assert without(evade.run(scenario=path), "recording") == want
    assert without(evade.run(toml=path.read_text()), "recording") == want


def test_overrides_equal_the_cli(evade_bin):
    want = cli_json(evade_bin, "run", "--case", "3", "--dt", "0.002", "--t-end", "12", "--json")
    assert without(evade.run(case=3, dt=0.002, t_end=12), "recording") == want


def test_replay_equals_the_cli(evade_bin, monkeypatch):
    rel = "data/daidalus/H1.daa"
    want = cli_json(evade_bin, "replay", rel, "--closed-loop", "--json")
    monkeypatch.chdir(REPO)
    got = evade.replay(rel, closed_loop=True)
    assert without(got, "steps", "closed_loop_samples") == want
    steps = got["steps"]
    assert steps["time"].size == want["rows"]
    assert int(steps["threat"].sum()) == want["threat_rows"]
    assert got["closed_loop_samples"]["position"].shape[1] == 3


def test_campaign_equals_the_cli(evade_bin, tmp_path):
    want = cli_json(
        evade_bin, "campaign", "--encounters", "120", "--seed", "3", "--json",
        "--no-figures", "--out", str(tmp_path / "c"),
    )
    got = evade.campaign.run(encounters=120, seed=3)
    assert without(got, "rows") == want
    rows = got["rows"]
    assert rows["index"].tolist() == list(range(120))
    # The rows are encounters.csv's, number for number.
    import csv

    with open(tmp_path / "c" / "encounters.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert list(rows) == list(table[0])
    for name, col in rows.items():
        text = [r[name] for r in table]
        if col.dtype == bool:
            assert col.astype(int).astype(str).tolist() == text, name
        else:
            assert np.array_equal(col, np.array(text, dtype=col.dtype)), name


def test_campaign_file_equals_the_cli(evade_bin, tmp_path):
    cfg = tmp_path / "small.toml"
    cfg.write_text('name = "small"\nencounters = 40\nseed = 9\nmethods = ["cts", "orca"]\n')
    want = cli_json(
        evade_bin, "campaign", str(cfg), "--json", "--no-figures", "--out", str(tmp_path / "c")
    )
    assert without(evade.campaign.run(config=cfg), "rows") == want
