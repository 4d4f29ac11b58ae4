"""Monte Carlo safety campaigns (``evade campaign``), in this process or split
by encounter index across Ray workers.

Encounter i of a campaign seeded S is generated from its own seed, so any split
of the indices gives exactly the rows of one unsplit run: :func:`run_ray`
returns the same dict as :func:`run`, bit for bit.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from typing import Any, Dict, List, Optional, Sequence, Union

from . import _evade

__all__ = ["run", "run_ray", "run_shard", "merge", "SHARD_FILES"]

PathLike = Union[str, "os.PathLike[str]"]

#: The files of a shard directory that :func:`merge` reads.
SHARD_FILES = ("campaign.toml", "shard.json", "encounters.csv", "encounters.chunks")


def _path(p: Optional[PathLike]) -> Optional[str]:
    return None if p is None else os.fspath(p)


def run(
    encounters: Optional[int] = None,
    seed: Optional[int] = None,
    config: Optional[PathLike] = None,
    *,
    toml: Optional[str] = None,
    out: Optional[PathLike] = None,
    resume: bool = False,
    threads: Optional[int] = None,
) -> Dict[str, Any]:
    """Fly a campaign in this process (on ``threads`` threads, default one per
    core; results do not depend on it).

    ``config`` is a campaign file (TOML, as ``evade campaign FILE.toml``) and
    ``toml`` its text; without either the built-in default campaign runs.
    ``encounters`` and ``seed`` override the campaign's. With ``out`` the
    results stream to ``out/encounters.csv`` and ``resume=True`` continues
    them, as ``--out``/``--resume`` do.

    Returns the dict ``evade campaign --json`` prints (``campaign``, ``seed``,
    ``encounters``, ``methods``: per method the probabilities of a hit and of
    a violation with their intervals, risk ratio, alert rate, …) plus
    ``rows``: the per-encounter rows of ``encounters.csv`` as numpy arrays
    keyed by column (``index``, ``miss_distance``, …, ``cts.min_separation``,
    ``cts.clearance_violation``, …).
    """
    return _evade.campaign_run(
        encounters=encounters,
        seed=seed,
        config=_path(config),
        toml=toml,
        out=_path(out),
        resume=resume,
        threads=threads,
    )


def run_shard(
    index: int,
    shards: int,
    out: PathLike,
    encounters: Optional[int] = None,
    seed: Optional[int] = None,
    config: Optional[PathLike] = None,
    *,
    toml: Optional[str] = None,
    threads: Optional[int] = None,
) -> int:
    """Fly shard ``index`` of ``shards`` (encounters ⌊N·i/K⌋ .. ⌊N·(i+1)/K⌋)
    into ``out``, resuming what is already there, as ``evade campaign
    --shard i/K --out DIR --resume``; returns the number of encounters the
    shard holds. :func:`merge` (or ``evade merge``) puts the K directories
    together."""
    text = _evade.campaign_toml(encounters, seed, _path(config), toml)
    return _evade.campaign_shard(text, int(index), int(shards), os.fspath(out), threads)


def merge(dirs: Sequence[PathLike]) -> Dict[str, Any]:
    """The campaign made of shard directories ``dirs`` (each verified: campaign
    file, checksums, strict rows; together every encounter exactly once), as
    :func:`run` returns it."""
    return _evade.campaign_merge([os.fspath(d) for d in dirs])


def _fly_shard(text: str, index: int, count: int, out: Optional[str], threads: int) -> Dict[str, bytes]:
    """One Ray task: the shard into ``out`` (resumed) or a scratch directory;
    returns the shard directory's files, so the driver needs no shared disk."""
    from evade import _evade as native

    d = out if out is not None else tempfile.mkdtemp(prefix=f"evade-shard-{index}-")
    try:
        os.makedirs(d, exist_ok=True)
        native.campaign_shard(text, index, count, d, threads)
        files = {}
        for name in SHARD_FILES:
            with open(os.path.join(d, name), "rb") as f:
                files[name] = f.read()
        return files
    finally:
        if out is None:
            shutil.rmtree(d, ignore_errors=True)


def run_ray(
    encounters: Optional[int] = None,
    seed: Optional[int] = None,
    shards: int = 2,
    config: Optional[PathLike] = None,
    *,
    toml: Optional[str] = None,
    out: Optional[PathLike] = None,
    threads_per_shard: int = 1,
) -> Dict[str, Any]:
    """Fly a campaign as ``shards`` Ray tasks split by encounter index and merge
    them: the result is identical to :func:`run` with the same arguments.

    Uses the Ray runtime already initialised (``ray.init(...)``, a cluster's
    address or a local one) or starts a local one. Each task flies its shard
    on ``threads_per_shard`` threads (its Ray ``num_cpus``). With ``out``,
    shard i is kept in ``out/shard-i-of-K`` on the worker's disk and a
    repeated call resumes it (finished shards are verified and not flown
    again); without it, shards live in scratch directories. The workers
    return their files to the driver, which verifies and merges them as
    ``evade merge`` does, so no shared file system is needed.
    """
    try:
        import ray
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("evade.campaign.run_ray needs Ray: pip install 'ray>=2.9'") from e
    count = int(shards)
    if count < 1:
        raise _evade.EvadeError(f"shards must be at least 1, found {shards}")
    if int(threads_per_shard) < 1:
        raise _evade.EvadeError(f"threads_per_shard must be at least 1, found {threads_per_shard}")
    text = _evade.campaign_toml(encounters, seed, _path(config), toml)
    if not ray.is_initialized():
        ray.init()
    task = ray.remote(num_cpus=int(threads_per_shard))(_fly_shard)
    base = None if out is None else os.path.abspath(os.fspath(out))
    refs = [
        task.remote(
            text,
            i,
            count,
            None if base is None else os.path.join(base, f"shard-{i}-of-{count}"),
            int(threads_per_shard),
        )
        for i in range(count)
    ]
    try:
        parts: List[Dict[str, bytes]] = ray.get(refs)
    except ray.exceptions.RayTaskError as e:
        # A shard refused (a campaign that differs from the results in
        # `out`, a bad file): raise evade's error with its message.
        cause = getattr(e, "cause", None)
        if isinstance(cause, _evade.EvadeError) or type(cause).__name__ == "EvadeError":
            raise _evade.EvadeError(str(cause)) from e
        raise
    scratch = tempfile.mkdtemp(prefix="evade-merge-")
    try:
        dirs = []
        for i, files in enumerate(parts):
            d = os.path.join(scratch, f"shard-{i}")
            os.makedirs(d)
            for name, data in files.items():
                with open(os.path.join(d, name), "wb") as f:
                    f.write(data)
            dirs.append(d)
        return _evade.campaign_merge(dirs)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
