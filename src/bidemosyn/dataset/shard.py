"""Per-episode shard files: the unit of atomic writing.

A shard ``shards/<capture>.npz`` holds the :class:`~bidemosyn.dataset.episode.EpisodeArrays`
of one episode plus a JSON header (capture, task, objects, meta, dense_dt). It is written to
a hidden temporary name, flushed (and fsync'd when ``durable``) and renamed into place with
``os.replace``, so a reader never sees a partial shard. Format builders read only shards.
"""

from __future__ import annotations

import json
import os
import zipfile
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from .episode import EpisodeArrays

SHARD_DIR = "shards"
SHARD_SUFFIX = ".npz"
TMP_PREFIX = ".tmp-"
_HEADER = "header_json"


class Shard(NamedTuple):
    """A shard read back: its arrays and its JSON header."""

    arrays: EpisodeArrays
    header: dict[str, Any]


def shard_path(out_dir: Path, capture: str) -> Path:
    return out_dir / SHARD_DIR / f"{capture}{SHARD_SUFFIX}"


def write_shard(path: Path, arrays: EpisodeArrays, header: dict[str, Any], durable: bool = True) -> None:
    """Write one shard atomically (temp file, fsync if ``durable``, ``os.replace``)."""
    tmp = path.with_name(f"{TMP_PREFIX}{os.getpid()}-{path.name}")
    blob = np.frombuffer(json.dumps(header, sort_keys=True).encode(), dtype=np.uint8)
    try:
        with open(tmp, "wb") as f:
            np.savez(f, **arrays._asdict(), **{_HEADER: blob})
            f.flush()
            if durable:
                os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def read_shard(path: Path) -> Shard:
    """Read one shard; a truncated or foreign file raises ``ValueError`` naming it."""
    try:
        with np.load(path, allow_pickle=False) as npz:
            arrays = EpisodeArrays(**{k: npz[k] for k in EpisodeArrays._fields})
            header = json.loads(npz[_HEADER].tobytes().decode())
    except (OSError, KeyError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise ValueError(f"{path}: unreadable shard ({type(exc).__name__}: {exc})") from None
    return Shard(arrays, header)


def clean_temporaries(shard_dir: Path) -> int:
    """Delete leftover temporary shard files of killed runs; returns how many."""
    n = 0
    for tmp in shard_dir.glob(f"{TMP_PREFIX}*"):
        tmp.unlink(missing_ok=True)
        n += 1
    return n
