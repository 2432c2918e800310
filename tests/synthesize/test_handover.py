"""reorient: the right arm hands the spoon to the left. The object released by the right
gripper while the left is closed round it goes on with the left gripper in the validator's
world (before, it stayed in the air at the handover point, and the left fingers leaving it
collided with that phantom spoon: every reorient capture was rejected)."""

from __future__ import annotations

import pytest

pytest.importorskip("mujoco")


def test_a_handed_over_spoon_travels_with_the_receiving_gripper(tmp_path):
    import numpy as np

    from bidemosyn.dataset import Episode
    from bidemosyn.synthesize import SynthesisConfig
    from bidemosyn.synthesize.run import build_synthesizer
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.replay import episode_via, replay_episode
    from bidemosyn.twin.scene import ObjectPlacement, build_scene
    from bidemosyn.twin.tasks import get_task

    task = get_task("reorient")
    write_demo(task, tmp_path / "demo")
    scene = build_scene(task, {"spoon": "shovel_square"}, {"spoon": ObjectPlacement(0.054, -0.235, -0.785)})
    write_capture_dir(scene, tmp_path / "cap", {"task": "reorient"})
    res = build_synthesizer([tmp_path / "demo"], SynthesisConfig()).run(tmp_path / "cap")
    assert isinstance(res, Episode), (res.stage, res.reason, res.detail)
    joints = np.array([[kp.left.joints, kp.right.joints] for kp in res.keyposes])
    via = episode_via(joints, res.dense_joints.reshape(len(res.dense_joints), 2, -1))
    out = replay_episode(task, tmp_path / "cap", res.keyposes, via)
    assert out.success, (out.reason, out.detail)
