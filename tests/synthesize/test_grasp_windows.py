"""Validation rules found on the twin's id grid (session 3, "accept"): an open gripper may
touch the object it acts on only around a grasp; a blocked motion may take another IK
branch of its goal; a symmetric object's turn may be kept in the hand."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.demo import ArmState, Keypose
from bidemosyn.validate.grasp_window import grasp_contacts

pytest.importorskip("mujoco")


def _keyposes(left_grips: list[int]) -> list[Keypose]:
    return [Keypose(float(k), ArmState(np.eye(4), g), ArmState(np.eye(4), 0)) for k, g in enumerate(left_grips)]


def test_open_gripper_touches_its_object_only_around_a_grasp():
    # approach, approach, last approach, close, hold, open, retreat, away
    kps = _keyposes([0, 0, 0, 1, 1, 0, 0, 0])
    acted = {"left": ["bottle"], "right": ["mug"]}
    windows = [grasp_contacts(kps, k, acted) for k in range(len(kps) - 1)]
    assert [bool(w.pairs or w.regions) for w in windows] == [False, True, True, True, True, True, False]
    assert grasp_contacts(kps, 2, acted).pairs == [("left_gripper", "bottle")]  # the right arm never grasps here


def _capture(tmp_path, task_name: str, index: int):
    """(synthesizer, capture dir) of cell ``index`` of the task's id grid (every cell, seed 0)."""
    from bidemosyn.synthesize import SynthesisConfig
    from bidemosyn.synthesize.run import build_synthesizer
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.sampler import sample_scenes
    from bidemosyn.twin.scene import build_scene
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.workcell import load_workcell

    task = get_task(task_name)
    write_demo(task, tmp_path / "demo")
    spec = next(s for s in sample_scenes(task, load_workcell("primary"), "id", all_cells=True, seed=0) if s.index == index)
    cap = tmp_path / "cap"
    write_capture_dir(build_scene(task, spec.instances, spec.placement), cap, spec.meta(task, "primary", 0))
    return build_synthesizer([tmp_path / "demo"], SynthesisConfig()), cap


def _replays(task_name: str, cap, ep) -> bool:
    from bidemosyn.twin.replay import episode_via, replay_episode

    joints = np.stack([[k.left.joints, k.right.joints] for k in ep.keyposes])
    n = joints.shape[-1]
    dense = np.asarray(ep.dense_joints).reshape(len(ep.dense_joints), 2, n)
    res = replay_episode(task_name, cap, ep.keyposes, episode_via(joints, dense))
    return bool(res.success)


def test_square_bottle_near_the_left_base_is_grasped_turned(tmp_path):
    """unscrew cell 24 (``cbottle_square`` next to the left base): 3 cm before the grasp the
    continuous IK branch puts the gripper housing into link 1, and the other branch's sweep
    takes the open finger through the cap (21 N in the twin). That sweep no longer
    validates; a turn about the bottle's axis approaches on one branch and replays."""
    from bidemosyn.dataset import Episode

    syn, cap = _capture(tmp_path, "unscrew", 24)
    ep = syn.run(cap)
    assert isinstance(ep, Episode), f"rejected: {ep.stage} {ep.reason} {ep.detail}"
    assert ep.meta.get("symmetry_turn_deg", 0) != 0
    assert _replays("unscrew", cap, ep)


def test_blocked_reach_for_the_mug_takes_another_branch(tmp_path):
    """unscrew+pouring cell 11 (mug next to the right base): from the cap drop, the
    continuous branch turns the right shoulder through the mug (no plan can help, link 1
    moves with joint 1 alone); another branch of the pre-grasp goes straight."""
    from bidemosyn.dataset import Episode

    syn, cap = _capture(tmp_path, "unscrew+pouring", 11)
    ep = syn.run(cap)
    assert isinstance(ep, Episode), f"rejected: {ep.stage} {ep.reason} {ep.detail}"
    assert _replays("unscrew+pouring", cap, ep)


def test_hold_against_the_mug_keeps_the_turn_in_the_hand(tmp_path):
    """unscrew+pouring cell 9 (mug next to the centre line): at the demo's hold pose the
    closed left gripper presses the mug (the oracle's rail: 30 N, which the twin lets a
    closed hand do), so every turn that only changes the grasp on the table collides there.
    Kept in the hand, a turn moves the gripper about the flask at the hold as well."""
    from bidemosyn.dataset import Episode

    syn, cap = _capture(tmp_path, "unscrew+pouring", 9)
    ep = syn.run(cap)
    assert isinstance(ep, Episode), f"rejected: {ep.stage} {ep.reason} {ep.detail}"
    assert ep.meta.get("symmetry_turn_in_hand") is True
    assert _replays("unscrew+pouring", cap, ep)
