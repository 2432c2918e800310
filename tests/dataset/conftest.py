"""Factory fixtures: small synthetic episodes (random but seeded) and written datasets."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from bidemosyn.dataset import DatasetWriter, Episode, Rejection
from bidemosyn.demo import ArmState, Keypose
from bidemosyn.geometry import axis_angle_to_R, make_T


def synthetic_episode(
    capture: str, seed: int = 0, K: int = 5, P: int = 64, J: int = 6, T: int = 20, grid: tuple[int, int] = (3, 4)
) -> Episode:
    """An episode with K random keyposes (joints included), a (P, 6) cloud and a dense path."""
    rng = np.random.default_rng(seed)
    kps = []
    for k in range(K):
        arms = [
            ArmState(
                make_T(axis_angle_to_R(rng.normal(size=3)), rng.uniform(-0.4, 0.4, 3)),
                int(rng.integers(0, 2)),
                rng.uniform(-3, 3, J),
            )
            for _ in range(2)
        ]
        kps.append(Keypose(float(k), arms[0], arms[1]))
    pc = np.concatenate([rng.uniform(-0.3, 0.3, (P, 3)), rng.uniform(0, 1, (P, 3))], axis=1)
    cell = [int(rng.integers(0, grid[0])), int(rng.integers(0, grid[1]))]
    return Episode(
        capture=capture,
        task="pouring",
        point_cloud=pc.astype(np.float32),
        keyposes=kps,
        dense_joints=rng.uniform(-3, 3, (T, 2 * J)).astype(np.float32),
        dense_gripper=rng.integers(0, 2, (T, 2)).astype(np.float32),
        dense_dt=0.05,
        objects={"bottle": {"pose": [0.1, -0.1, 0.05, 1, 0, 0, 0], "T_demo_capture": np.eye(4).tolist()}},
        meta={"cell": cell, "grid": list(grid), "instances": {"bottle": "b1"}},
        timing_ms={"perceive": float(rng.uniform(5, 10)), "align": float(rng.uniform(1, 2))},
    )


def synthetic_rejection(capture: str) -> Rejection:
    return Rejection(capture, "validate", "ik_unreachable", "left arm keypose 3", {}, {"perceive": 7.0}, {"cell": [0, 0], "grid": [3, 4]})


@pytest.fixture
def make_episode():
    return synthetic_episode


@pytest.fixture
def write_dataset(tmp_path: Path):
    """``write_dataset(names, formats, reject=(...), name="ds")`` -> (dir, report)."""

    def _write(names, formats=("zarr", "lerobot", "hdf5"), reject=(), name="ds", order=None):
        out = tmp_path / name
        w = DatasetWriter(out, formats=formats, meta={"task": "pouring", "workcell": "primary", "base_poses": {"left": [-0.6, 0, 0, 1, 0, 0, 0], "right": [0.6, 0, 0, 0, 0, 0, 1]}})
        items = [synthetic_rejection(n) if n in reject else synthetic_episode(n, seed=i) for i, n in enumerate(names)]
        for i in order or range(len(items)):
            w.add(items[i])
        return out, w.finalize({"seed": 0})

    return _write
