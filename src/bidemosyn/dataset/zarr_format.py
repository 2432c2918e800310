"""DP3 replay-buffer zarr (zarr v2 format), at ``<dataset>/zarr/data.zarr``.

Layout (R rows = one per keypose of every episode, E episodes, P points, J joints per arm)::

    data/point_cloud  float32 (R, P, 6)   the episode's cloud, repeated on each of its rows
    data/state        float32 (R, 26)     appendix C state of keypose k
    data/action       float32 (R, 14)     action into keypose k
    data/tcp_pose     float32 (R, 2, 7)   world pose7 per arm (left, right)
    data/gripper      float32 (R, 2)      gripper commands
    data/joints       float32 (R, 2, J)
    meta/episode_ends int64   (E,)        cumulative row counts
    dense/joints      float32 (D, 2, J)   dense joint trajectories, every ``dense_dt`` s
    dense/gripper     float32 (D, 2)
    dense/episode_ends int64  (E,)

Root attrs: ``format`` "bidemosyn.dp3/1", ``task``, ``keyposes_per_episode`` (K, or null when
episodes differ), ``points`` P, ``arms`` ["left", "right"], ``base_poses``, ``captures`` in
episode order, ``dense_dt``. ``meta`` attrs: ``episodes``, one ``{capture, objects, meta}``
per episode.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from .collect import Collected

ZARR_FORMAT = "bidemosyn.dp3/1"
ZARR_RELPATH = Path("zarr") / "data.zarr"
_CHUNK_BYTES = 1 << 22  # ~4 MiB per chunk
_BLOCK_CHUNKS = 8  # the repeated clouds are made and written this many chunks at a time


def write_zarr(col: Collected, path: Path, info: dict[str, Any]) -> Path:
    """Write ``col`` to a new zarr v2 group at ``path`` (which must not exist)."""
    import zarr

    root = zarr.open_group(str(path), mode="w", zarr_format=2)
    R = int(col.episode_ends[-1]) if len(col) else 0
    shape = (R, *col.point_clouds.shape[1:])
    clouds = root.create_array("data/point_cloud", shape=shape, dtype=np.float32, chunks=_chunks(shape, 4))
    step = clouds.chunks[0] * _BLOCK_CHUNKS  # whole chunks per call: the same chunks as one write
    for r0 in range(0, R, step):
        clouds[r0 : r0 + step] = col.cloud_rows(r0, min(R, r0 + step)).astype(np.float32, copy=False)
    arrays = {
        "data/state": col.rows["state"],
        "data/action": col.rows["action"],
        "data/tcp_pose": col.rows["tcp_pose"],
        "data/gripper": col.rows["gripper"],
        "data/joints": col.rows["joints"],
        "meta/episode_ends": col.episode_ends,
        "dense/joints": col.dense["dense_joints"],
        "dense/gripper": col.dense["dense_gripper"],
        "dense/episode_ends": col.dense_ends,
    }
    for name, data in arrays.items():
        dtype = np.int64 if name.endswith("episode_ends") else np.float32
        data = np.ascontiguousarray(data, dtype=dtype)
        arr = root.create_array(name, shape=data.shape, dtype=dtype, chunks=_chunks(data.shape, data.itemsize))
        if data.size:
            arr[...] = data
    ks = sorted({int(k) for k in np.diff(np.concatenate([[0], col.episode_ends]))})
    root.attrs.update(
        {
            "format": ZARR_FORMAT,
            "task": info.get("task"),
            "keyposes_per_episode": ks[0] if len(ks) == 1 else None,
            "points": int(col.point_clouds.shape[1]),
            "arms": ["left", "right"],
            "base_poses": info.get("base_poses"),
            "workcell": info.get("workcell"),
            "captures": list(col.captures),
            "dense_dt": [h["dense_dt"] for h in col.headers],
        }
    )
    root["meta"].attrs["episodes"] = [
        {"capture": c, "objects": h.get("objects", {}), "meta": h.get("meta", {})}
        for c, h in zip(col.captures, col.headers)
    ]
    return path


def _chunks(shape: tuple[int, ...], itemsize: int) -> tuple[int, ...]:
    """Chunks of whole rows, ~``_CHUNK_BYTES`` each (all rows when fewer)."""
    row_bytes = max(1, int(np.prod(shape[1:], dtype=np.int64)) * itemsize)
    rows = max(1, min(max(shape[0], 1), _CHUNK_BYTES // row_bytes))
    return (rows, *shape[1:])
