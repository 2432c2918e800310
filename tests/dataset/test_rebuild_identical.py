"""A dataset's files do not depend on where finalize got the episodes or who built them."""

from __future__ import annotations

import hashlib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from tests.dataset.dataset_factory import NAMES

from bidemosyn.dataset import DatasetWriter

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
