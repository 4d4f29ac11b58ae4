"""Shared fixtures: the repository, the `evade` binary and a local Ray runtime."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
from typing import Any, List

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]
IN_CI = bool(os.environ.get("CI"))


def _binary() -> pathlib.Path:
    if os.environ.get("EVADE_BIN"):
        return pathlib.Path(os.environ["EVADE_BIN"])
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "evade"


@pytest.fixture(scope="session")
def evade_bin() -> pathlib.Path:
    """The `evade` command built from this checkout (EVADE_BIN, or
    target/release/evade). Missing: the test fails in CI, skips elsewhere."""
    b = _binary()
    if not b.exists():
        msg = f"{b} not built: run `cargo build --release -p evade-cli` or set EVADE_BIN"
        if IN_CI:
            pytest.fail(msg)
        pytest.skip(msg)
    return b


def cli_json(binary: pathlib.Path, *args: str, cwd: Any = None) -> Any:
    """Runs `evade ARGS` and parses its one JSON object."""
    p = subprocess.run(
        [str(binary), *args], capture_output=True, text=True, cwd=cwd or REPO, check=False
    )
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def without(d: dict, *keys: str) -> dict:
    return {k: v for k, v in d.items() if k not in keys}


@pytest.fixture(scope="session")
def ray_runtime():
    """A real local Ray runtime with two worker CPUs, started by the tests."""
    try:
        import ray
    except ImportError:
        if IN_CI:
            pytest.fail("ray is not installed")
        pytest.skip("ray is not installed")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        yield ray
    finally:
        ray.shutdown()
