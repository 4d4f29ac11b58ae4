"""Type stubs of evade.campaign."""

import os
from typing import Any, Dict, Optional, Sequence, Tuple, Union

PathLike = Union[str, os.PathLike[str]]

SHARD_FILES: Tuple[str, ...]

def run(
    encounters: Optional[int] = ...,
    seed: Optional[int] = ...,
    config: Optional[PathLike] = ...,
    *,
    toml: Optional[str] = ...,
    out: Optional[PathLike] = ...,
    resume: bool = ...,
    threads: Optional[int] = ...,
) -> Dict[str, Any]:
    """`evade campaign --json` plus the per-encounter rows as arrays."""

def run_shard(
    index: int,
    shards: int,
    out: PathLike,
    encounters: Optional[int] = ...,
    seed: Optional[int] = ...,
    config: Optional[PathLike] = ...,
    *,
    toml: Optional[str] = ...,
    threads: Optional[int] = ...,
) -> int:
    """Shard `index` of `shards` into `out` (resumed); its encounter count."""

def merge(dirs: Sequence[PathLike]) -> Dict[str, Any]:
    """The campaign made of shard directories, as `run` returns it."""

def run_ray(
    encounters: Optional[int] = ...,
    seed: Optional[int] = ...,
    shards: int = ...,
    config: Optional[PathLike] = ...,
    *,
    toml: Optional[str] = ...,
    out: Optional[PathLike] = ...,
    threads_per_shard: int = ...,
) -> Dict[str, Any]:
    """`run` flown as `shards` Ray tasks and merged: identical to `run`."""
