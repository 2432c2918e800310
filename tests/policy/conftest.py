"""Factories for the policy tests: tiny synthetic DP3 zarrs and small configs."""

from __future__ import annotations

from pathlib import Path

import pytest

torch = pytest.importorskip("torch")

from bidemosyn.policy.config import PolicyConfig, TrainConfig  # noqa: E402
from bidemosyn.policy.synthetic import write_synthetic_dp3  # noqa: E402


def small_policy(policy: str = "dp3", **kw) -> PolicyConfig:
    base = dict(policy=policy, points=128, encoder_hidden=16, obs_dim=32, state_embed=32, arm_channels=16,
                fused_channels=32)
    base.update(kw)
    return PolicyConfig(**base)


def small_train(policy: str = "dp3", epochs: int = 1, **kw) -> TrainConfig:
    pol = kw.pop("policy_cfg", None) or small_policy(policy)
    base = dict(epochs=epochs, batch_size=16, threads=0, warmup_steps=5, checkpoint_every=1, policy=pol)
    base.update(kw)
    return TrainConfig(**base)


def dataset_maker(tmp_path: Path):
    """``make(episodes=..., seed=..., ...) -> dataset dir with zarr/data.zarr`` under ``tmp_path``."""
    count = [0]

    def make(episodes: int = 16, keyposes: int = 6, points: int = 256, seed: int = 0, **kw) -> Path:
        count[0] += 1
        d = tmp_path / f"ds{count[0]}"
        write_synthetic_dp3(d, episodes=episodes, keyposes=keyposes, points=points, seed=seed, **kw)
        return d

    return make


@pytest.fixture
def make_dataset(tmp_path: Path):
    """make_dataset(episodes=..., seed=..., ...) -> dataset dir with zarr/data.zarr."""
    return dataset_maker(tmp_path)
