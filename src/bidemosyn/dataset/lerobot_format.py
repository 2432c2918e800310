"""LeRobot v3.0 dataset at ``<dataset>/lerobot/`` (loads with lerobot 0.4.4's ``LeRobotDataset``).

One frame per keypose. Files::

    meta/info.json                                codebase_version "v3.0", features, fps, totals
    meta/stats.json                               min/max/mean/std/count/q01..q99 per feature
    meta/tasks.parquet                            task_index, indexed by the task string
    meta/episodes/chunk-000/file-000.parquet      episode_index, tasks, length, capture, file refs
    data/chunk-000/file-000.parquet               one row per frame (more files past ~100 MB)

Features: ``observation.state`` (26,), ``action`` (14,), ``observation.pointcloud`` (P, 6),
``observation.tcp_pose`` (14,), ``observation.joints`` (2J,), and lerobot's ``timestamp``,
``frame_index``, ``episode_index``, ``index``, ``task_index``. ``timestamp`` is
``frame_index / fps``: frames are keyposes, not a fixed-rate stream.
Written with pyarrow only; lerobot itself is not needed to write.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from .collect import Collected

LEROBOT_RELPATH = Path("lerobot")
CODEBASE_VERSION = "v3.0"
CHUNKS_SIZE = 1000
DATA_FILE_MB = 100
QUANTILES = {"q01": 0.01, "q10": 0.10, "q50": 0.50, "q90": 0.90, "q99": 0.99}
QUANTILE_ROWS = 50_000  # quantiles from an evenly strided subsample of at most ~this many rows
DATA_PATH = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
EPISODES_PATH = "meta/episodes/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"


def write_lerobot(col: Collected, root: Path, info: dict[str, Any]) -> Path:
    """Write ``col`` as a LeRobot v3.0 dataset under ``root`` (a new directory).

    Arrow allocates from the system allocator here: with its default mimalloc pool the
    first large parquet write of a process spends ~0.5 s of system time zeroing fresh
    transparent huge pages (twice the CPU of the whole write; same bytes either way)."""
    import pyarrow as pa

    pool = pa.default_memory_pool()
    pa.set_memory_pool(pa.system_memory_pool())
    try:
        return _write_lerobot(col, root, info)
    finally:
        pa.set_memory_pool(pool)


def _write_lerobot(col: Collected, root: Path, info: dict[str, Any]) -> Path:
    import pyarrow as pa
    import pyarrow.parquet as pq

    fps = int(info.get("fps", 10))
    task = str(info.get("task") or "task")
    E, P = len(col), col.point_clouds.shape[1]
    J = col.rows["joints"].shape[2]
    R = int(col.episode_ends[-1])
    lengths = np.diff(np.concatenate([[0], col.episode_ends])).astype(np.int64)
    episode_index = np.repeat(np.arange(E, dtype=np.int64), lengths)
    frame_index = np.concatenate([np.arange(k, dtype=np.int64) for k in lengths])
    cols = {
        "observation.state": col.rows["state"],
        "action": col.rows["action"],
        "observation.pointcloud": None,  # per data file by _cloud_column: no (R, P, 6) copy
        "observation.tcp_pose": col.rows["tcp_pose"].reshape(R, 14),
        "observation.joints": col.rows["joints"].reshape(R, 2 * J),
        "timestamp": (frame_index / fps).astype(np.float32),
        "frame_index": frame_index,
        "episode_index": episode_index,
        "index": np.arange(R, dtype=np.int64),
        "task_index": np.zeros(R, np.int64),
    }
    features = {
        "observation.state": _feat("float32", (26,), [f"{a}_{n}" for a in ("left", "right") for n in _PROPRIO]),
        "action": _feat("float32", (14,), [f"{a}_{n}" for a in ("left", "right") for n in _ACTION]),
        "observation.pointcloud": _feat("float32", (P, 6), ["point", "xyzrgb"]),
        "observation.tcp_pose": _feat("float32", (14,), [f"{a}_{n}" for a in ("left", "right") for n in _POSE7]),
        "observation.joints": _feat("float32", (2 * J,), [f"{a}_j{j}" for a in ("left", "right") for j in range(J)]),
        "timestamp": _feat("float32", (1,), None),
        "frame_index": _feat("int64", (1,), None),
        "episode_index": _feat("int64", (1,), None),
        "index": _feat("int64", (1,), None),
        "task_index": _feat("int64", (1,), None),
    }
    # Split episodes over data files of at most ~DATA_FILE_MB each.
    cloud_bytes = R * col.point_clouds[0].nbytes if E else 0
    ep_bytes = max(1, R and int(sum(cloud_bytes if v is None else v.nbytes for v in cols.values()) / E))
    per_file = max(1, int(DATA_FILE_MB * 1e6) // ep_bytes)
    ep_rows: dict[str, list] = {k: [] for k in _EP_COLUMNS}
    for f0 in range(0, E, per_file):
        f_idx = f0 // per_file
        chunk, file = divmod(f_idx, CHUNKS_SIZE)
        eps = range(f0, min(E, f0 + per_file))
        r0, r1 = col.episode_slice(eps[0]).start, col.episode_slice(eps[-1]).stop
        table = pa.table({k: _cloud_column(col, r0, r1) if v is None else _arrow(v[r0:r1]) for k, v in cols.items()})
        path = root / DATA_PATH.format(chunk_index=chunk, file_index=file)
        path.parent.mkdir(parents=True, exist_ok=True)
        pq.write_table(table, path, compression="zstd", use_dictionary=False)  # zstd catches the repeated clouds: 5x smaller and less CPU than snappy
        for e in eps:
            s = col.episode_slice(e)
            for k, v in zip(
                _EP_COLUMNS, (e, [task], int(lengths[e]), chunk, file, s.start, s.stop, 0, 0, col.captures[e])
            ):
                ep_rows[k].append(v)
    ep_path = root / EPISODES_PATH.format(chunk_index=0, file_index=0)
    ep_path.parent.mkdir(parents=True, exist_ok=True)
    pq.write_table(pa.table(ep_rows), ep_path)
    _write_tasks(root / "meta" / "tasks.parquet", [task])
    stats = {k: _stats(col.point_clouds.reshape(-1, 6) if k == "observation.pointcloud" else v, R) for k, v in cols.items()}
    meta = {
        "codebase_version": CODEBASE_VERSION,
        "robot_type": str(info.get("workcell") or "bimanual"),
        "total_episodes": E,
        "total_frames": R,
        "total_tasks": 1,
        "chunks_size": CHUNKS_SIZE,
        "data_files_size_in_mb": DATA_FILE_MB,
        "video_files_size_in_mb": 200,
        "fps": fps,
        "splits": {"train": f"0:{E}"},
        "data_path": DATA_PATH,
        "video_path": None,
        "features": features,
    }
    (root / "meta" / "info.json").write_text(json.dumps(meta, indent=2))
    (root / "meta" / "stats.json").write_text(json.dumps(stats, indent=2))
    return root


_PROPRIO = ["x", "y", "z", "r11", "r21", "r31", "r12", "r22", "r32", "gx", "gy", "gz", "opening"]
_ACTION = ["dx", "dy", "dz", "wx", "wy", "wz", "gripper"]
_POSE7 = ["x", "y", "z", "qw", "qx", "qy", "qz"]
_EP_COLUMNS = (
    "episode_index",
    "tasks",
    "length",
    "data/chunk_index",
    "data/file_index",
    "dataset_from_index",
    "dataset_to_index",
    "meta/episodes/chunk_index",
    "meta/episodes/file_index",
    "capture",
)


def _feat(dtype: str, shape: tuple[int, ...], names: list[str] | None) -> dict[str, Any]:
    return {"dtype": dtype, "shape": list(shape), "names": names}


def _arrow(v: np.ndarray):
    """numpy (N, ...) -> arrow column: scalars stay flat, trailing dims become fixed-size lists."""
    import pyarrow as pa

    if v.ndim == 1:
        return pa.array(v)
    flat = pa.array(np.ascontiguousarray(v).reshape(-1))
    for d in reversed(v.shape[1:]):
        flat = pa.FixedSizeListArray.from_arrays(flat, d)
    return flat


def _cloud_column(col: Collected, r0: int, r1: int):
    """Rows [r0, r1) of ``observation.pointcloud``. When a row's P * 6 values are a whole
    number of parquet's write batches (1024 values: P a multiple of 512, e.g. the default
    1024), one chunk per row, each a zero-copy view of its episode's (P, 6) cloud: parquet
    writes the same bytes as from the (R, P, 6) repeated copy (the same batches, so the
    same page breaks) without making that copy (~120 MB for 400 episodes) or paging it in.
    Other point counts get the copy (a chunk boundary inside a batch could move a page break)."""
    import pyarrow as pa

    if col.point_clouds[0].size % _WRITE_BATCH:
        return _arrow(col.cloud_rows(r0, r1))
    episode = np.searchsorted(col.episode_ends, np.arange(r0, r1), side="right")
    views = {int(e): _arrow(col.point_clouds[e : e + 1]) for e in np.unique(episode)}
    return pa.chunked_array([views[int(e)] for e in episode], type=views[int(episode[0])].type)


_WRITE_BATCH = 1024  # pyarrow's default parquet write_batch_size (values)


def _stats(v: np.ndarray, count: int) -> dict[str, list]:
    x = v.reshape(v.shape[0], -1).astype(np.float64) if v.ndim > 1 else v.astype(np.float64)[:, None]
    out = {
        "min": x.min(0),
        "max": x.max(0),
        "mean": x.mean(0),
        "std": x.std(0),
        **dict(zip(QUANTILES, np.quantile(x[:: max(1, len(x) // QUANTILE_ROWS)], list(QUANTILES.values()), axis=0))),
    }
    res: dict[str, list] = {k: np.asarray(s).tolist() for k, s in out.items()}
    res["count"] = [int(count)]
    return res


def _write_tasks(path: Path, tasks: list[str]) -> None:
    """``tasks.parquet`` as pandas writes it: column task_index, index = the task strings."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    pandas_meta = {
        "index_columns": ["task"],
        "column_indexes": [],
        "columns": [
            {"name": "task_index", "field_name": "task_index", "pandas_type": "int64", "numpy_type": "int64", "metadata": None},
            {"name": "task", "field_name": "task", "pandas_type": "unicode", "numpy_type": "object", "metadata": None},
        ],
        "creator": {"library": "pyarrow", "version": pa.__version__},
        "pandas_version": "2.2.0",
    }
    table = pa.table({"task_index": np.arange(len(tasks), dtype=np.int64), "task": tasks})
    table = table.replace_schema_metadata({b"pandas": json.dumps(pandas_meta).encode()})
    pq.write_table(table, path)
