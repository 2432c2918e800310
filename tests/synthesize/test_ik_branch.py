"""Validation picks another IK branch when the one nearest the previous keypose collides.

The twin's unscrew+pouring demo drops the cap behind the workspace: the IK solution nearest
the twisting pose puts the right arm's upper links into the table, the twin's own (recorded)
solution turns the base by half a turn. The demo itself must validate."""

from __future__ import annotations

import pytest

pytest.importorskip("mujoco")


def test_the_unscrew_pouring_demo_validates(tmp_path):
    from bidemosyn.synthesize import SynthesisConfig
    from bidemosyn.synthesize.run import build_synthesizer
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.tasks import get_task

    write_demo(get_task("unscrew+pouring"), tmp_path / "demo")
    syn = build_synthesizer([tmp_path / "demo"], SynthesisConfig())
    seed = syn.seeds[0]
    boxes = {n: (p.T_world_obj, p.size) for n, p in seed.poses.items()}
    joints, _ = syn.checker.solve_ik(seed.demo.keyposes)
    assert joints is not None
    res = syn.checker.check(seed.demo.keyposes, seed.deco, boxes)
    assert res.ok, (res.stage, res.reason, res.detail)


def test_an_arm_at_rest_takes_another_branch_on_its_way_in(tmp_path):
    """inserting, marker in the front row near the centre: at the marker grasp the right
    wrist meets the forearm of the left arm, which holds the flipped cup still; every
    branch of the right arm has its wrist there (the TCP fixes it), and the ground-truth
    oracle collides too. Another branch of the *left* arm is free: it takes it on its
    motion into the rest (``rest_branch``), never at rest, and the episode replays along
    its validated joints in the twin."""
    import numpy as np

    from bidemosyn.dataset import Episode
    from bidemosyn.demo import Arm
    from bidemosyn.synthesize import SynthesisConfig
    from bidemosyn.synthesize.rest_branch import rest_start
    from bidemosyn.synthesize.run import build_synthesizer
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.replay import episode_via, replay_episode
    from bidemosyn.twin.scene import ObjectPlacement, build_scene
    from bidemosyn.twin.tasks import get_task

    task = get_task("inserting")
    write_demo(task, tmp_path / "demo")
    scene = build_scene(task, {"cup": "cup_square", "marker": "marker_round"},
                        {"cup": ObjectPlacement(-0.278, -0.230, 0.262), "marker": ObjectPlacement(0.054, -0.231, 0.262)})
    write_capture_dir(scene, tmp_path / "cap", {"task": "inserting"})  # the replay rebuilds the scene from gt.json
    syn = build_synthesizer([tmp_path / "demo"], SynthesisConfig())
    res = syn.run(tmp_path / "cap")
    assert isinstance(res, Episode), (res.stage, res.reason, res.detail)
    kps = res.keyposes
    last = len(kps) - 1
    rest = rest_start(kps, Arm.LEFT, last)
    assert 0 < rest < 9, rest  # the left arm rests with the flipped cup while the right arm grasps (keypose 9)
    q_rest = [kp.left.joints for kp in kps[rest:]]
    assert all(np.allclose(q, q_rest[0]) for q in q_rest), "the left arm switched branch at rest"
    nearest, _ = syn.checker.solve_ik(kps, {"left": kps[0].left.joints, "right": kps[0].right.joints})
    assert not np.allclose(nearest[rest]["left"], q_rest[0], atol=1e-3), "expected another branch than the nearest"
    joints = np.array([[kp.left.joints, kp.right.joints] for kp in kps])
    via = episode_via(joints, res.dense_joints.reshape(len(res.dense_joints), 2, -1))
    out = replay_episode(task, tmp_path / "cap", kps, via)
    assert out.success, (out.reason, out.detail)
