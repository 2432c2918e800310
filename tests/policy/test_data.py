import numpy as np
import pytest
import zarr

from bidemosyn.errors import InputError
from bidemosyn.policy.data import load_episodes
from bidemosyn.policy.evaluate import keypose_errors
from bidemosyn.dataset import DatasetWriter
from bidemosyn.dataset import Episode
from bidemosyn.demo import ArmState
from bidemosyn.demo import Keypose
from bidemosyn.dataset.features import keypose_actions
from bidemosyn.dataset.features import keypose_state
from bidemosyn.geometry import make_T
from bidemosyn.geometry import rot_z
from bidemosyn.policy.synthetic import episode_keyposes
from bidemosyn.policy.synthetic import home_keypose
from bidemosyn.policy.synthetic import sample_surface
from bidemosyn.policy.train import train
from .conftest import small_train


def test_synthetic_zarr_has_the_dp3_layout(make_dataset):
    d = make_dataset(episodes=5, keyposes=6, points=100)
    root = zarr.open_group(str(d / "zarr" / "data.zarr"), mode="r")
    assert root.metadata.zarr_format == 2
    assert dict(root.attrs)["format"] == "bidemosyn.dp3/1" and root.attrs["keyposes_per_episode"] == 6
    assert root["data/point_cloud"].shape == (30, 100, 6) and root["data/state"].shape == (30, 26)
    assert root["data/action"].shape == (30, 14) and root["data/tcp_pose"].shape == (30, 2, 7)
    assert list(root["meta/episode_ends"][:]) == [6, 12, 18, 24, 30]
    eps = load_episodes(d)
    assert eps.points.shape == (5, 100, 6) and eps.actions.shape == (5, 6, 14) and eps.horizon == 6


def test_target_actions_integrate_to_the_target_keyposes(make_dataset):
    eps = load_episodes(make_dataset(episodes=4))
    err = keypose_errors(eps.actions.astype(float), eps.state, eps.tcp_pose, eps.actions)
    assert err.position_m < 1e-5 and err.rotation_rad < 1e-4 and err.gripper_accuracy == 1.0
    # and a wrong sequence is scored as wrong
    bad = eps.actions.astype(float).copy()
    bad[:, 1, :3] += 0.05
    assert keypose_errors(bad, eps.state, eps.tcp_pose, eps.actions).position_m > 0.03


def test_object_pose_varies_between_episodes(make_dataset):
    eps = load_episodes(make_dataset(episodes=6))
    centroids = eps.points[..., :3].mean(1)
    assert np.ptp(centroids[:, 0]) > 0.05
    assert np.ptp(eps.actions[:, 0, :3], axis=0).max() > 0.05  # the step home -> pre-grasp follows the object


def test_errors_name_the_file_and_field(make_dataset, tmp_path):
    with pytest.raises(InputError, match="zarr/data.zarr"):
        load_episodes(tmp_path / "nothing")
    d = make_dataset(episodes=2)
    root = zarr.open_group(str(d / "zarr" / "data.zarr"), mode="r+")
    root.attrs["format"] = "other/1"
    with pytest.raises(InputError, match="attrs.format"):
        load_episodes(d)
    root.attrs["format"] = "bidemosyn.dp3/1"
    root["meta/episode_ends"][:] = np.array([5, 11])  # does not end at the row count
    with pytest.raises(InputError, match="episode_ends"):
        load_episodes(d)


def test_shorter_episodes_are_padded_by_holding_still(make_dataset, tmp_path):
    src = zarr.open_group(str(make_dataset(episodes=2, keyposes=6, points=32) / "zarr" / "data.zarr"), mode="r")
    keep = np.r_[0:6, 6:10]  # episode 2 loses its last two keyposes
    dst = zarr.open_group(str(tmp_path / "v.zarr"), mode="w", zarr_format=2)
    for name in ("point_cloud", "state", "action", "tcp_pose", "gripper", "joints"):
        dst.create_array(f"data/{name}", data=np.asarray(src[f"data/{name}"][...])[keep])
    dst.create_array("meta/episode_ends", data=np.array([6, 10], np.int64))
    dst.attrs.update({**dict(src.attrs), "keyposes_per_episode": None})
    eps = load_episodes(tmp_path / "v.zarr")
    assert eps.actions.shape == (2, 6, 14) and list(eps.lengths) == [6, 4]
    assert np.all(eps.actions[1, 4:, [0, 1, 2, 3, 4, 5, 7, 8, 9, 10, 11, 12]] == 0)
    np.testing.assert_array_equal(eps.actions[1, 4:, 6::7], np.repeat(eps.actions[1, 3:4, 6::7], 2, 0))
    np.testing.assert_array_equal(eps.tcp_pose[1, 5], eps.tcp_pose[1, 3])
    err = keypose_errors(eps.actions.astype(float), eps.state, eps.tcp_pose, eps.actions)
    assert err.position_m < 1e-5  # the padded targets are still reached exactly


J = 6


def _with_joints(kp: Keypose) -> Keypose:
    return Keypose(kp.t, ArmState(kp.left.T_world_tcp, kp.left.gripper, np.zeros(J)),
                   ArmState(kp.right.T_world_tcp, kp.right.gripper, np.zeros(J)))


def test_policy_loads_and_trains_on_a_dataset_writer_zarr(tmp_path):
    rng = np.random.default_rng(0)
    w = DatasetWriter(tmp_path / "ds", formats=("zarr",), meta={"task": "synthetic", "workcell": "primary",
                                                               "base_poses": {"left": [-0.6, 0, 0, 1, 0, 0, 0],
                                                                              "right": [0.6, 0, 0, 0, 0, 0, 1]}})
    truth = []
    for i in range(6):
        T_world_obj = make_T(rot_z(rng.uniform(-1, 1)), [rng.uniform(-0.2, 0.2), rng.uniform(-0.1, 0.1), 0.03])
        kps = [_with_joints(kp) for kp in episode_keyposes(T_world_obj, 5)]
        start = _with_joints(home_keypose())
        cloud = sample_surface(64, rng)
        cloud[:, :3] = cloud[:, :3] @ T_world_obj[:3, :3].T + T_world_obj[:3, 3]
        w.add(Episode(capture=f"cap_{i:02d}", task="synthetic", point_cloud=cloud.astype(np.float32), keyposes=kps,
                      dense_joints=np.zeros((4, 2 * J), np.float32), dense_gripper=np.zeros((4, 2), np.float32),
                      dense_dt=0.05, start=start))
        truth.append((kps, start))
    w.finalize({"seed": 0})
    eps = load_episodes(tmp_path / "ds")
    assert eps.actions.shape == (6, 5, 14) and eps.points.shape == (6, 64, 6)
    by_capture = sorted(range(6))  # the writer keeps the order of add()
    for e, (kps, start) in zip(by_capture, truth):
        np.testing.assert_allclose(eps.state[e], keypose_state(start), atol=1e-6)
        np.testing.assert_allclose(eps.actions[e], keypose_actions(kps, start=start), atol=1e-6)
    err = keypose_errors(eps.actions.astype(float), eps.state, eps.tcp_pose, eps.actions)
    assert err.position_m < 1e-5 and err.rotation_rad < 1e-4
    res = train(tmp_path / "ds", tmp_path / "run", small_train("equibot"), progress=False)
    assert res.steps == 1 and np.isfinite(res.final_loss)
