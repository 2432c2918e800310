"""The writer never crashes on a bad episode, and takes episodes from worker processes."""

import json
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

import numpy as np
import pytest
from tests.dataset.dataset_factory import synthetic_episode

from bidemosyn.dataset import DatasetWriter, Rejection, WriterConfig, open_dataset, prepare_episode
from bidemosyn.errors import UnknownNameError


def test_corrupt_episode_becomes_a_write_rejection(tmp_path):
    w = DatasetWriter(tmp_path / "ds", formats=("zarr",))
    good = synthetic_episode("a", P=64)
    pc = good.point_cloud.copy()
    pc[3, 1] = np.nan
    rec_nan = w.add(replace(synthetic_episode("b"), point_cloud=pc))
    rec_ok = w.add(good)
    rec_p = w.add(synthetic_episode("c", P=32))  # unlike the dataset's 64 points
    rec_empty = w.add(replace(synthetic_episode("d"), keyposes=[]))
    report = w.finalize()
    assert rec_ok["accepted"] and not (tmp_path / "ds" / "shards" / "b.shard").exists()
    assert (rec_nan["stage"], rec_nan["reason"]) == ("write", "invalid_episode")
    assert "point_cloud" in rec_nan["detail"] and "NaN" in rec_nan["detail"]
    assert "32 points, the dataset has 64" in rec_p["detail"] and "keyposes" in rec_empty["detail"]
    assert report.accepted == 1 and report.rejected == {"write": {"invalid_episode": 3}}
    assert open_dataset(tmp_path / "ds").captures == ["a"]


def test_duck_typed_rejections_are_accepted(tmp_path):
    class PipelineRejection:  # the pipeline's own type, with the same attribute names
        capture, stage, reason, detail = "x", "perceive", "object_not_found", "mug"

    w = DatasetWriter(tmp_path / "ds", formats=("zarr",))
    rec = w.add(PipelineRejection())
    w.add(Rejection("y", "align", "no_match"))
    w.close()
    assert (rec["stage"], rec["reason"], rec["detail"]) == ("perceive", "object_not_found", "mug")
    lines = [json.loads(x) for x in (tmp_path / "ds" / "episodes.jsonl").read_text().splitlines()]
    assert [x["capture"] for x in lines] == ["x", "y"]


def test_config_names_valid_formats():
    with pytest.raises(UnknownNameError, match="hdf5, lerobot, zarr"):
        WriterConfig(("zarr", "parquet"))
    assert WriterConfig("hdf5").formats == ("hdf5",)


def _produce(i: int):
    """What a pipeline worker returns: a prepared episode (made in the worker) or a rejection."""
    return prepare_episode(synthetic_episode(f"w{i:03d}", seed=i)) if i % 5 else Rejection(f"w{i:03d}", "validate", "collision")


def test_two_worker_processes_feed_one_writer(tmp_path):
    w = DatasetWriter(tmp_path / "ds", formats=("zarr", "hdf5"), durable=False)
    with ProcessPoolExecutor(2) as pool:
        for item in pool.map(_produce, range(30), chunksize=3):
            w.add(item)
    report = w.finalize()
    assert report.captures == 30 and report.accepted == 24
    ds = open_dataset(tmp_path / "ds", "hdf5")
    assert ds.captures == [f"w{i:03d}" for i in range(30) if i % 5]
    np.testing.assert_array_equal(ds.episode(0).joints[:, 0], np.stack([k.left.joints for k in synthetic_episode('w001', seed=1).keyposes]).astype(np.float32))


def test_formats_may_be_one_string(tmp_path):
    with DatasetWriter(tmp_path / "ds", formats="hdf5") as w:
        assert w.config.formats == ("hdf5",)
