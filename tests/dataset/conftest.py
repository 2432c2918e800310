"""Fixtures of the dataset tests: an episode factory and a dataset writer."""

from __future__ import annotations

from pathlib import Path

import pytest
from tests.dataset.dataset_factory import synthetic_episode, synthetic_rejection

from bidemosyn.dataset import DatasetWriter

BASE_POSES = {"left": [-0.6, 0, 0, 1, 0, 0, 0], "right": [0.6, 0, 0, 0, 0, 0, 1]}


@pytest.fixture
def make_episode():
    return synthetic_episode


@pytest.fixture
def write_dataset(tmp_path: Path):
    """``write_dataset(names, formats, reject=(...), name="ds")`` -> (dir, report)."""

    def _write(names, formats=("zarr", "lerobot", "hdf5"), reject=(), name="ds", order=None):
        out = tmp_path / name
        meta = {"task": "pouring", "workcell": "primary", "base_poses": BASE_POSES}
        w = DatasetWriter(out, formats=formats, meta=meta)
        items = [synthetic_rejection(n) if n in reject else synthetic_episode(n, seed=i) for i, n in enumerate(names)]
        for i in order or range(len(items)):
            w.add(items[i])
        return out, w.finalize({"seed": 0})

    return _write
