"""A dataset's files do not depend on where finalize got the episodes or who built them."""

from __future__ import annotations

import hashlib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from tests.dataset.dataset_factory import NAMES

from bidemosyn.dataset import DatasetWriter
import numpy as np
import zarr

FORMAT_DIRS = ("zarr", "hdf5", "lerobot")


def _digests(out: Path) -> dict[str, str]:
    files = sorted(p for d in FORMAT_DIRS for p in (out / d).rglob("*") if p.is_file())
    return {str(p.relative_to(out)): hashlib.sha256(p.read_bytes()).hexdigest() for p in files}


def test_rebuild_from_shards_is_byte_identical(write_dataset):
    out, _ = write_dataset(NAMES, reject={"cap_02"})  # finalize from the writer's in-memory shards
    first = _digests(out)
    assert len(first) > 10
    DatasetWriter(out, resume=True).finalize()  # every shard read back from its file
    assert _digests(out) == first


def test_builders_on_an_executor_give_the_same_files(write_dataset, make_episode, tmp_path):
    out, _ = write_dataset(NAMES, reject={"cap_02"})
    other = tmp_path / "exec"
    w = DatasetWriter(other, meta={"task": "pouring", "workcell": "primary",
                                   "base_poses": {"left": [-0.6, 0, 0, 1, 0, 0, 0], "right": [0.6, 0, 0, 0, 0, 0, 1]}})
    from tests.dataset.dataset_factory import synthetic_rejection

    for i, n in enumerate(NAMES):
        w.add(synthetic_rejection(n) if n == "cap_02" else make_episode(n, seed=i))
    with ThreadPoolExecutor(2) as pool:
        report = w.finalize({"seed": 0}, executor=pool)
    assert set(report.extra["finalize_ms"]) == {"zarr", "lerobot", "hdf5", "figures"}
    assert (other / "coverage.png").is_file() and (other / "rejections.md").is_file()
    assert _digests(other) == _digests(out)


def _digest(path: Path) -> dict[str, str]:
    """sha256 of every file under ``path`` (or of the file itself)."""
    files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
    return {str(p.relative_to(path.parent)): hashlib.sha256(p.read_bytes()).hexdigest() for p in files}


def test_same_inputs_in_any_order_give_identical_files(write_dataset):
    a, _ = write_dataset(NAMES, reject={"cap_03"}, name="a")
    b, _ = write_dataset(NAMES, reject={"cap_03"}, name="b", order=[4, 2, 0, 3, 1])
    za, zb = (zarr.open_group(str(d / "zarr" / "data.zarr"), mode="r") for d in (a, b))
    for name in ("data/point_cloud", "data/state", "data/action", "data/joints", "meta/episode_ends", "dense/joints"):
        np.testing.assert_array_equal(za[name][:], zb[name][:])
    assert dict(za.attrs) == dict(zb.attrs)
    # byte-identical files: zarr chunks, the robomimic file and the lerobot parquet
    assert _digest(a / "zarr" / "data.zarr") == _digest(b / "zarr" / "data.zarr")
    assert _digest(a / "hdf5" / "data.hdf5") == _digest(b / "hdf5" / "data.hdf5")
    assert _digest(a / "lerobot") == _digest(b / "lerobot")


def test_different_inputs_give_different_arrays(write_dataset):
    a, _ = write_dataset(NAMES, name="a")
    b, _ = write_dataset(NAMES, reject={"cap_01"}, name="b")
    assert _digest(a / "hdf5" / "data.hdf5") != _digest(b / "hdf5" / "data.hdf5")
