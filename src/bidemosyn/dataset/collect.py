"""Gather the accepted shards of a dataset dir into flat row arrays (the input of every format).

Episodes are ordered by capture name, so the same shards always give the same arrays,
whatever order the workers finished in.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from .shard import Shard, read_shard, shard_path


class Collected(NamedTuple):
    """All accepted episodes of a dataset, concatenated in capture-name order.

    Attributes:
        captures: (E,) capture names.
        headers: (E,) shard headers (task, objects, meta, dense_dt).
        rows: per-keypose arrays with R = sum of K rows: state (R, 26), action (R, 14),
            tcp_pose (R, 2, 7), gripper (R, 2), joints (R, 2, J); the per-row clouds
            (R, P, 6) come from :meth:`cloud_rows` (each episode's cloud repeated on its rows,
            made only by the formats that store it that way).
        episode_ends: (E,) int64 cumulative row counts.
        dense: dense_joints (D, 2, J), dense_gripper (D, 2).
        dense_ends: (E,) int64 cumulative dense step counts.
        point_clouds: (E, P, 6) one cloud per episode.
    """

    captures: list[str]
    headers: list[dict[str, Any]]
    rows: dict[str, np.ndarray]
    episode_ends: np.ndarray
    dense: dict[str, np.ndarray]
    dense_ends: np.ndarray
    point_clouds: np.ndarray

    def __len__(self) -> int:
        return len(self.captures)

    def episode_slice(self, i: int) -> slice:
        start = 0 if i == 0 else int(self.episode_ends[i - 1])
        return slice(start, int(self.episode_ends[i]))

    def cloud_rows(self, start: int = 0, stop: int | None = None) -> np.ndarray:
        """(stop - start, P, 6) float32: the cloud of each row's episode, rows [start, stop)."""
        stop = int(self.episode_ends[-1]) if stop is None else stop
        episode = np.searchsorted(self.episode_ends, np.arange(start, stop), side="right")
        return self.point_clouds[episode]

    def dense_slice(self, i: int) -> slice:
        start = 0 if i == 0 else int(self.dense_ends[i - 1])
        return slice(start, int(self.dense_ends[i]))


ROW_KEYS = ("state", "action", "tcp_pose", "gripper", "joints")


def collect(out_dir: Path, captures: list[str], cache: dict[str, Shard] | None = None) -> Collected:
    """Read the shards of ``captures`` (sorted here; from ``cache`` when there) and concatenate them."""
    cache = cache or {}
    names = sorted(captures)
    rows: dict[str, list[np.ndarray]] = {k: [] for k in ROW_KEYS}
    dense: dict[str, list[np.ndarray]] = {"dense_joints": [], "dense_gripper": []}
    clouds, headers, ends, dends = [], [], [], []
    n = d = 0
    for name in names:
        cached = cache.get(name)
        shard = cached or read_shard(shard_path(out_dir, name))
        a = shard.arrays
        for k in ROW_KEYS:
            rows[k].append(getattr(a, k))
        dense["dense_joints"].append(a.dense_joints)
        dense["dense_gripper"].append(a.dense_gripper)
        clouds.append(a.point_cloud)
        headers.append(shard.header if cached is None else _as_stored(shard.header))
        n += a.state.shape[0]
        d += a.dense_joints.shape[0]
        ends.append(n)
        dends.append(d)
    flat = {k: _cat(v) for k, v in rows.items()}
    pcs = np.stack(clouds) if clouds else np.zeros((0, 0, 6), np.float32)
    return Collected(
        captures=names,
        headers=headers,
        rows=flat,
        episode_ends=np.asarray(ends, np.int64),
        dense={k: _cat(v) for k, v in dense.items()},
        dense_ends=np.asarray(dends, np.int64),
        point_clouds=pcs,
    )


def _as_stored(header: dict[str, Any]) -> dict[str, Any]:
    """A header as read back from its shard file (keys sorted at every level), so that a
    format built from the writer's cache is byte-identical to one rebuilt from the files."""
    return json.loads(json.dumps(header, sort_keys=True))


def _cat(parts: list[np.ndarray]) -> np.ndarray:
    return np.concatenate(parts, axis=0) if parts else np.zeros((0,), np.float32)
