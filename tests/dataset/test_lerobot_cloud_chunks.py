"""LeRobot's point-cloud column from zero-copy per-row chunks: the same file bytes as from
the repeated (R, P, 6) copy, and the same values read back."""

from __future__ import annotations

import hashlib

import numpy as np
import pyarrow.parquet as pq

from bidemosyn.dataset import lerobot_format
from bidemosyn.dataset.collect import Collected


def _collected(P: int) -> Collected:
    rng = np.random.default_rng(1)
    ks = np.array([3, 5, 2, 4])
    ends = np.cumsum(ks)
    R, J = int(ends[-1]), 6
    rows = {
        "state": rng.random((R, 26)).astype(np.float32),
        "action": rng.random((R, 14)).astype(np.float32),
        "tcp_pose": rng.random((R, 2, 7)).astype(np.float32),
        "gripper": rng.random((R, 2)).astype(np.float32),
        "joints": rng.random((R, 2, J)).astype(np.float32),
    }
    clouds = rng.random((len(ks), P, 6)).astype(np.float32)
    return Collected([f"c{i}" for i in range(len(ks))], [{}] * len(ks), rows, ends, {}, ends, clouds)


def _data_files(root) -> dict[str, str]:
    return {p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted((root / "data").rglob("*.parquet"))}


def test_chunked_clouds_give_the_copys_bytes(tmp_path, monkeypatch):
    col = _collected(P=512)  # 3072 values per row: whole write batches, the chunked path
    chunked = lerobot_format.write_lerobot(col, tmp_path / "chunked", {"task": "t"})
    monkeypatch.setattr(lerobot_format, "_WRITE_BATCH", 10**9)  # forces the repeated copy
    copied = lerobot_format.write_lerobot(col, tmp_path / "copied", {"task": "t"})
    assert _data_files(chunked) == _data_files(copied)
    table = pq.read_table(chunked / "data" / "chunk-000" / "file-000.parquet")
    got = np.asarray(table.column("observation.pointcloud").to_pylist(), np.float32)
    assert np.array_equal(got, col.cloud_rows())


def test_other_point_counts_still_write_every_row(tmp_path):
    col = _collected(P=100)  # 600 values per row: the copy path
    root = lerobot_format.write_lerobot(col, tmp_path / "ds", {"task": "t"})
    table = pq.read_table(root / "data" / "chunk-000" / "file-000.parquet")
    got = np.asarray(table.column("observation.pointcloud").to_pylist(), np.float32)
    assert np.array_equal(got, col.cloud_rows())
