"""Errors are Python exceptions with the command's messages."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

import evade


BAD = 'name = "bad"\n[[vehicle]]\nname = "A"\nradius = 10\nposition = [0, 0, 0]\nvelocity = [0, 1, 0]\nsurprise = 3\n'


def test_scenario_errors_name_field_and_line_as_the_cli(evade_bin, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(BAD)
    with pytest.raises(evade.EvadeError) as e:
        evade.run(scenario=path)
    message = str(e.value)
    assert "surprise" in message and "line 7" in message, message
    p = subprocess.run([str(evade_bin), "run", str(path)], capture_output=True, text=True)
    assert p.returncode != 0
    # The command prints the same cause (anyhow indents its lines).
    cause = message.split(": ", 1)[1]
    flat = " ".join(p.stderr.split())
    assert " ".join(cause.split()) in flat, (message, p.stderr)


def test_text_errors_name_the_line():
    with pytest.raises(evade.EvadeError, match="line 3"):
        evade.run(toml='name = "x"\n[simulation]\ndt = "a"\n')
    with pytest.raises(ValueError, match="no case 9"):
        evade.run(case=9)
    with pytest.raises(evade.EvadeError, match="exactly one"):
        evade.run(case=1, toml="x")
    with pytest.raises(evade.EvadeError, match="dt must be"):
        evade.run(case=1, dt=-1.0)


def test_campaign_errors():
    with pytest.raises(evade.EvadeError, match=r"encounters.*line 1"):
        evade.campaign.run(toml="encounters = -3\n")
    with pytest.raises(evade.EvadeError, match="cannot read"):
        evade.campaign.run(config="/nonexistent/campaign.toml")
    with pytest.raises(evade.EvadeError, match="shards"):
        evade.campaign.run_ray(encounters=4, shards=0)


def test_replay_errors(tmp_path):
    with pytest.raises(evade.EvadeError):
        evade.replay(tmp_path / "missing.daa")
    with pytest.raises(evade.EvadeError, match="protected_radius"):
        evade.replay(tmp_path / "missing.daa", protected_radius=-1)
    with pytest.raises(evade.EvadeError, match="method"):
        evade.replay(evade_data("H1.daa"), method="warp")


def evade_data(name):
    from conftest import REPO

    return REPO / "data" / "daidalus" / name


def test_law_options_are_named():
    r = np.array([[-5.0, -20.0, 0.0]])
    v = np.array([[0.0, 12.0, 0.0]])
    with pytest.raises(evade.EvadeError, match="max_turn_rate"):
        evade.command(r, v, 25.0, max_turn_rate=-1)
    with pytest.raises(evade.EvadeError, match="actuation"):
        evade.command(r, v, 25.0, actuation="sideways")
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        evade.assess(np.zeros((4, 2)), np.zeros((4, 2)), 25.0)
    with pytest.raises(ValueError, match="protected_radius"):
        evade.assess(np.zeros((4, 3)), np.zeros((4, 3)), [1.0, 2.0])
