"""Checksums of a dataset: sha256 of files, and digests of an episode's arrays.

- :func:`file_sha256` / :func:`tree_files`: the sha256 and byte size of a file, of every file
  under a format's path (the ``files`` of ``dataset.json``).
- :func:`episode_digest` / :func:`dense_digest`: a sha256 over an episode's arrays (dtype,
  shape and bytes), the same whichever format the episode is read back from. Each accepted
  line of ``episodes.jsonl`` records both, so every format can be checked against the run.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

DIGEST_ARRAYS = ("point_cloud", "state", "action", "tcp_pose", "gripper", "joints")
"""The arrays every format stores (LeRobot included): the episode digest covers these."""
DENSE_ARRAYS = ("dense_joints", "dense_gripper")
"""The dense trajectory, stored by zarr and HDF5 only: the dense digest covers these."""
_BLOCK = 1 << 20


class FileSum(NamedTuple):
    """A file's sha256 (hex) and size in bytes."""

    sha256: str
    bytes: int


def file_sha256(path: Path) -> FileSum:
    """sha256 and size of the file at ``path``."""
    h, n = hashlib.sha256(), 0
    with open(path, "rb") as f:
        while block := f.read(_BLOCK):
            h.update(block)
            n += len(block)
    return FileSum(h.hexdigest(), n)


def tree_files(path: Path, relative_to: Path) -> dict[str, dict[str, Any]]:
    """``{relpath: {"sha256", "bytes"}}`` of the file ``path`` or of every file under the
    folder ``path``; each relpath is taken from ``relative_to`` (the dataset dir), with
    forward slashes, sorted."""
    files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
    return {p.relative_to(relative_to).as_posix(): file_sha256(p)._asdict() for p in files}


def _digest(arrays: Any, names: tuple[str, ...]) -> str:
    h = hashlib.sha256()
    for name in names:
        a = np.ascontiguousarray(getattr(arrays, name), dtype=np.float32)
        h.update(f"{name}:{a.shape};".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def episode_digest(arrays: Any) -> str:
    """sha256 (hex) of the float32 :data:`DIGEST_ARRAYS` of ``arrays`` (an
    :class:`~bidemosyn.dataset.episode.EpisodeArrays` or an
    :class:`~bidemosyn.dataset.reader.EpisodeData`), shapes included."""
    return _digest(arrays, DIGEST_ARRAYS)


def dense_digest(arrays: Any) -> str:
    """sha256 (hex) of the float32 :data:`DENSE_ARRAYS` of ``arrays``, shapes included."""
    return _digest(arrays, DENSE_ARRAYS)
