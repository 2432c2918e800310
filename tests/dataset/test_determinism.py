"""Same inputs -> the same dataset, whatever order the workers delivered the episodes in."""

import hashlib
from pathlib import Path

import numpy as np
import zarr

from tests.dataset.dataset_factory import NAMES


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
