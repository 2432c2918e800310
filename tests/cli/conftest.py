"""Fixtures of the CLI tests: those of the dataset, perception and policy tests they drive."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.dataset.conftest import make_episode, write_dataset  # noqa: F401
from tests.demo_import.conftest import pouring_log  # noqa: F401
from tests.perception.conftest import render  # noqa: F401


@pytest.fixture
def make_dataset(tmp_path: Path):
    """make_dataset(episodes=..., seed=..., ...) -> a synthetic DP3 dataset dir (needs torch)."""
    pytest.importorskip("torch")
    from tests.policy.conftest import dataset_maker

    return dataset_maker(tmp_path)
