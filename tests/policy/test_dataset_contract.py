"""The policy reads what the dataset stage writes (DatasetWriter -> DP3 zarr -> Episodes)."""

import numpy as np

from bidemosyn.dataset import DatasetWriter, Episode
from bidemosyn.demo import ArmState, Keypose
from bidemosyn.dataset.features import keypose_actions, keypose_state
from bidemosyn.geometry import make_T, rot_z
from bidemosyn.policy.data import load_episodes
from bidemosyn.policy.evaluate import keypose_errors
from bidemosyn.policy.synthetic import episode_keyposes, home_keypose, sample_surface
from bidemosyn.policy.train import train

from .conftest import small_train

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
