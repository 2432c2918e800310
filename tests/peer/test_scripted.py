from __future__ import annotations

import numpy as np

from bidemosyn.peer.aloha.physics import yawed
from bidemosyn.peer.aloha.scripted import grasp_frame, object_yaw, script_keyposes
from bidemosyn.peer.aloha.tasks import get_peer_task


def test_grasp_frames_are_rotations_pitched_toward_the_object():
    for arm, sign in (("left", 1), ("right", -1)):
        R = grasp_frame(arm, 0.2)
        assert np.allclose(R.T @ R, np.eye(3)) and np.isclose(np.linalg.det(R), 1)
        assert R[2, 2] < -0.8 and sign * R[0, 2] > 0  # z down and toward the table's middle
        assert abs(R[2, 0]) < 1e-12                   # fingers close horizontally


def test_grasps_follow_the_object_yaw():
    poses = {k: yawed(p, 0.3) for k, p in get_peer_task("insertion").sample(0).items()}
    assert np.isclose(object_yaw(poses["peg"], np.pi), 0.3)
    kps = script_keyposes("insertion", poses)
    grasp = kps[2].right.T_world_tcp
    assert np.allclose(grasp[:3, 0], grasp_frame("right", 0.3)[:, 0])
