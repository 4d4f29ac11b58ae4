"""The installed package: stubs, docstrings, names."""

from __future__ import annotations

import importlib.resources as resources

import evade


def test_stubs_and_marker_are_installed():
    files = {p.name for p in resources.files("evade").iterdir()}
    assert {"__init__.pyi", "campaign.pyi", "py.typed"} <= files, files


def test_public_functions_have_docstrings():
    for f in (evade.assess, evade.command, evade.run, evade.paper, evade.replay,
              evade.campaign.run, evade.campaign.run_ray, evade.campaign.merge,
              evade.campaign.run_shard):
        assert f.__doc__ and len(f.__doc__) > 80, f


def test_status_names():
    assert evade.THREAT_STATUS_NAMES[5] == "threat"
    assert evade.COMMAND_STATUS_NAMES[4] == "evading"
    assert issubclass(evade.EvadeError, ValueError)
