"""Factory of small synthetic episodes for the dataset tests (and benchmarks/bench_dataset.py)."""

from __future__ import annotations

import numpy as np

from bidemosyn.dataset import Episode, Rejection, episode_arrays
from bidemosyn.demo import ArmState, Keypose
from bidemosyn.geometry import axis_angle_to_R, make_T

NAMES = [f"cap_{i:02d}" for i in range(5)]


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


def expected(name: str):
    """The arrays the factory gives capture ``name`` of :data:`NAMES` (seed = its index)."""
    return episode_arrays(synthetic_episode(name, seed=NAMES.index(name)))
