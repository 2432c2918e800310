from __future__ import annotations

import numpy as np

from bidemosyn.capture import load_capture
from bidemosyn.geometry import quat_to_R
from bidemosyn.peer.aloha.capture import read_ground_truth, sample_poses, write_captures
from bidemosyn.peer.aloha.tasks import get_peer_task


def test_a_capture_holds_the_samplers_scene_settled(tmp_path):
    task = get_peer_task("insertion")
    (d,) = write_captures(task, tmp_path, count=1, seed=7, yaw_deg=20.0)
    cap = load_capture(d)
    assert cap.meta["sampler_seed"] == 7 and cap.camera.K[0, 0] > 0
    gt, sampled = read_ground_truth(d), sample_poses(task, 7, 20.0)
    raw = task.sample(7)
    for name, pose in gt.items():
        assert np.allclose(pose[:2], raw[name][:2], atol=3e-3)          # the peer's x, y
        assert np.allclose(pose[:2], sampled[name][:2], atol=3e-3)
        yaw = lambda q: np.arctan2(quat_to_R(q)[1, 0], quat_to_R(q)[0, 0])  # noqa: E731
        assert abs(yaw(pose[3:]) - yaw(sampled[name][3:])) < np.deg2rad(1.0)
        assert abs(yaw(sampled[name][3:])) <= np.deg2rad(20.0)
    assert 0.0 < gt["peg"][2] < 0.02 and 0.015 < gt["socket"][2] < 0.03  # resting on the table


def test_without_yaw_the_poses_are_the_samplers():
    task = get_peer_task("transfer-cube")
    assert np.array_equal(sample_poses(task, 3, 0.0)["box"], task.sample(3)["box"])
