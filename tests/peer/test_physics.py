from __future__ import annotations

import numpy as np

from bidemosyn.peer.aloha.physics import PeerScene, gripper_ctrl, yawed
from bidemosyn.peer.aloha.tasks import get_peer_task


def test_the_peers_reward_reads_the_mujoco_4_scene():
    scene = PeerScene(get_peer_task("transfer-cube"))
    scene.reset(get_peer_task("transfer-cube").sample(0))
    scene.settle(0.4)
    assert scene.reward.get_reward(scene.physics) == 0 and scene.reward.max_reward == 4
    assert np.allclose(scene.joints("left"), scene.start[:6], atol=0.02)


def test_gripper_commands_map_to_the_peers_finger_range():
    assert gripper_ctrl(0) > 0.057 - 1e-9 and gripper_ctrl(1) < 0.021


def test_yawed_turns_about_z():
    q = yawed(np.array([0, 0, 0, 1.0, 0, 0, 0]), np.pi / 2)[3:]
    assert np.allclose(q, [np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4)])
