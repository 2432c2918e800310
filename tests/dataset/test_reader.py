"""Every format gives back exactly what was written, in capture-name order."""

import json

import numpy as np
import pytest
import zarr

from bidemosyn.dataset import episode_arrays, open_dataset
from tests.dataset.dataset_factory import NAMES, expected


@pytest.fixture
def dataset(write_dataset):
    # added out of order, with one rejection in the middle
    return write_dataset(NAMES, reject={"cap_02"}, order=[3, 0, 4, 2, 1])


@pytest.mark.parametrize("fmt", ["zarr", "hdf5", "lerobot"])
def test_every_format_round_trips(dataset, fmt):
    out, _ = dataset
    ds = open_dataset(out, fmt)
    accepted = [n for n in NAMES if n != "cap_02"]
    assert len(ds) == 4 and list(ds.captures) == accepted
    for i, name in enumerate(accepted):
        ep, want = ds.episode(i), expected(name)
        assert ep.capture == name
        for key in ("point_cloud", "state", "action", "tcp_pose", "gripper", "joints"):
            np.testing.assert_array_equal(getattr(ep, key), getattr(want, key), err_msg=f"{fmt} {key}")
        if fmt != "lerobot":
            np.testing.assert_array_equal(ep.dense_joints, want.dense_joints)
            np.testing.assert_array_equal(ep.dense_gripper, want.dense_gripper)
            assert ep.dense_dt == 0.05 and ep.meta["instances"] == {"bottle": "b1"}
            assert ep.objects["bottle"]["T_demo_capture"] == np.eye(4).tolist()
    with pytest.raises(IndexError):
        ds.episode(4)


def test_zarr_layout_is_the_dp3_contract(dataset):
    out, _ = dataset
    root = zarr.open_group(str(out / "zarr" / "data.zarr"), mode="r")
    assert root.metadata.zarr_format == 2
    R = 4 * 5
    shapes = {
        "data/point_cloud": (R, 64, 6), "data/state": (R, 26), "data/action": (R, 14),
        "data/tcp_pose": (R, 2, 7), "data/gripper": (R, 2), "data/joints": (R, 2, 6),
        "meta/episode_ends": (4,), "dense/joints": (80, 2, 6), "dense/gripper": (80, 2), "dense/episode_ends": (4,),
    }
    for name, shape in shapes.items():
        assert root[name].shape == shape, name
        assert root[name].dtype == (np.int64 if "episode_ends" in name else np.float32), name
    np.testing.assert_array_equal(root["meta/episode_ends"][:], [5, 10, 15, 20])
    attrs = dict(root.attrs)
    assert attrs["format"] == "bidemosyn.dp3/1" and attrs["task"] == "pouring"
    assert attrs["keyposes_per_episode"] == 5 and attrs["points"] == 64 and attrs["arms"] == ["left", "right"]
    assert attrs["base_poses"]["left"][0] == -0.6 and attrs["captures"][0] == "cap_00"
    # each row of an episode carries that episode's cloud
    np.testing.assert_array_equal(root["data/point_cloud"][5], root["data/point_cloud"][9])


def test_hdf5_layout_is_robomimic(dataset):
    import h5py

    out, _ = dataset
    with h5py.File(out / "hdf5" / "data.hdf5", "r") as f:
        assert sorted(f["data"].keys()) == ["demo_0", "demo_1", "demo_2", "demo_3"]
        assert f["data"].attrs["total"] == 20
        assert json.loads(f["data"].attrs["env_args"])["env_name"] == "bidemosyn/pouring"
        d = f["data/demo_1"]
        assert d.attrs["num_samples"] == 5 and d.attrs["capture"] == "cap_01"
        assert set(d["obs"].keys()) == {"point_cloud", "state", "tcp_pose", "gripper", "joints"}
        assert d["actions"].shape == (5, 14) and d["obs/point_cloud"].shape == (5, 64, 6)
        assert list(d["dones"][:]) == [0, 0, 0, 0, 1]
        assert [n.decode() for n in f["mask/train"][:]] == ["demo_0", "demo_1", "demo_2", "demo_3"]


def test_lerobot_metadata(dataset):
    out, _ = dataset
    info = json.loads((out / "lerobot" / "meta" / "info.json").read_text())
    assert info["codebase_version"] == "v3.0" and info["total_episodes"] == 4 and info["total_frames"] == 20
    assert info["features"]["observation.state"]["shape"] == [26]
    assert info["features"]["action"]["shape"] == [14]
    assert info["features"]["observation.pointcloud"]["shape"] == [64, 6]
    assert info["splits"] == {"train": "0:4"}
    stats = json.loads((out / "lerobot" / "meta" / "stats.json").read_text())
    want = np.concatenate([expected(n).action for n in NAMES if n != "cap_02"])
    np.testing.assert_allclose(stats["action"]["mean"], want.mean(0), atol=1e-6)
    assert len(stats["observation.pointcloud"]["mean"]) == 6 and stats["action"]["count"] == [20]


def test_dataset_without_accepted_episodes_still_reports(write_dataset):
    out, report = write_dataset(["a", "b"], reject={"a", "b"})
    assert report.accepted == 0 and report.extra["formats"] == {}
    assert (out / "report.json").exists() and (out / "coverage.png").exists()
    with pytest.raises(Exception, match="no finalized"):
        open_dataset(out)


def test_arrays_helper_matches_factory(make_episode):
    # guard for the helper used above
    np.testing.assert_array_equal(expected("cap_01").state, episode_arrays(make_episode("cap_01", seed=1)).state)


def test_readers_iterate_and_close(dataset):
    out, _ = dataset
    for fmt in ("zarr", "hdf5", "lerobot"):
        with open_dataset(out, fmt) as ds:
            assert [ep.capture for ep in ds] == ds.captures


def test_episodes_of_different_lengths(tmp_path):
    from bidemosyn.dataset import DatasetWriter
    from tests.dataset.dataset_factory import synthetic_episode

    w = DatasetWriter(tmp_path / "ds", meta={"task": "pouring"})
    eps = {"a": synthetic_episode("a", K=3, T=7), "b": synthetic_episode("b", seed=1, K=6, T=30)}
    for ep in eps.values():
        w.add(ep)
    w.finalize()
    root = zarr.open_group(str(tmp_path / "ds" / "zarr" / "data.zarr"), mode="r")
    assert root.attrs["keyposes_per_episode"] is None
    np.testing.assert_array_equal(root["meta/episode_ends"][:], [3, 9])
    np.testing.assert_array_equal(root["dense/episode_ends"][:], [7, 37])
    for fmt in ("zarr", "hdf5", "lerobot"):
        ds = open_dataset(tmp_path / "ds", fmt)
        for i, name in enumerate("ab"):
            np.testing.assert_array_equal(ds.episode(i).action, episode_arrays(eps[name]).action)
