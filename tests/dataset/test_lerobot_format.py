"""LeRobot's point-cloud column from zero-copy per-row chunks: the same file bytes as from
the repeated (R, P, 6) copy, and the same values read back."""

from __future__ import annotations

import hashlib

import numpy as np
import pyarrow.parquet as pq

from bidemosyn.dataset import lerobot_format
from bidemosyn.dataset.collect import Collected
import json
import os
import subprocess
from pathlib import Path
import pytest
from tests.dataset.dataset_factory import NAMES
from tests.dataset.dataset_factory import expected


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


LEROBOT_PYTHON = Path(os.environ.get("BIDEMOSYN_LEROBOT_PYTHON",
                                     Path(__file__).resolve().parents[2] / ".venv-lerobot" / "bin" / "python"))


_LOAD = """
import json, sys
from lerobot.datasets.lerobot_dataset import LeRobotDataset
ds = LeRobotDataset("local/bidemosyn", root=sys.argv[1], delta_timestamps={"action": [0.0, 0.1, 0.2]})
last = ds[len(ds) - 1]
items = [ds[i] for i in range(len(ds))]
print(json.dumps({
    "episodes": ds.num_episodes, "frames": ds.num_frames, "fps": ds.fps, "task": items[0]["task"],
    "state": [it["observation.state"].tolist() for it in items],
    "cloud_shape": list(items[0]["observation.pointcloud"].shape),
    "cloud": items[6]["observation.pointcloud"].tolist(),
    "episode_index": [int(it["episode_index"]) for it in items],
    "last_action_is_pad": last["action_is_pad"].tolist(),
    "stats_mean": ds.meta.stats["observation.state"]["mean"].tolist(),
}))
"""


@pytest.mark.lerobot
def test_lerobot_044_loads_the_export(write_dataset):
    if not LEROBOT_PYTHON.exists():
        pytest.skip(f"lerobot reference venv not found at {LEROBOT_PYTHON}")
    out, _ = write_dataset(NAMES, formats=("lerobot",), reject={"cap_02"})
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "HF_HOME": str(out / "hf-home")}
    res = subprocess.run(
        [str(LEROBOT_PYTHON), "-c", _LOAD, str(out / "lerobot")], capture_output=True, text=True, env=env, timeout=240
    )
    assert res.returncode == 0, res.stderr[-3000:]
    got = json.loads(res.stdout.strip().splitlines()[-1])
    accepted = [n for n in NAMES if n != "cap_02"]
    assert got["episodes"] == 4 and got["frames"] == 20 and got["fps"] == 10 and got["task"] == "pouring"
    want_state = np.concatenate([expected(n).state for n in accepted])
    np.testing.assert_allclose(got["state"], want_state, atol=1e-6)
    assert got["cloud_shape"] == [64, 6]
    np.testing.assert_allclose(got["cloud"], expected(accepted[1]).point_cloud, atol=1e-6)  # row 6 = episode 1
    assert got["episode_index"] == [e for e in range(4) for _ in range(5)]
    assert got["last_action_is_pad"] == [False, True, True]  # the horizon stops at the episode end
    np.testing.assert_allclose(got["stats_mean"], want_state.mean(0), atol=1e-5)
