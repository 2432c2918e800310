"""The synthesis pipeline (``Synthesizer.run``) on twin captures: alignment retries (every
symmetry turn, then the low lambda), turns kept in the hand, handovers, and IK branches;
accepted episodes replay in the twin."""

from __future__ import annotations

import pytest

from bidemosyn.synthesize import SynthesisConfig
from bidemosyn.synthesize.pipeline import LAMBDA_RETRY, SYMMETRY_TURNS
import numpy as np


@pytest.fixture(scope="module")
def unscrew_square(tmp_path_factory):
    """(synthesizer, {index: capture dir}) for the id scenes 1 and 22 of unscrew (both
    ``cbottle_square``; 22 in the far corner)."""
    from bidemosyn.synthesize.run import build_synthesizer
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.sampler import sample_scenes
    from bidemosyn.twin.scene import build_scene
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.workcell import load_workcell

    root = tmp_path_factory.mktemp("unscrew")
    task = get_task("unscrew")
    write_demo(task, root / "demo")
    caps = {}
    for spec in sample_scenes(task, load_workcell("primary"), "id", all_cells=True, seed=0):
        if spec.index in (1, 22):
            assert spec.instances["bottle"] == "cbottle_square"
            caps[spec.index] = root / "captures" / f"unscrew_{spec.index:04d}"
            write_capture_dir(build_scene(task, spec.instances, spec.placement), caps[spec.index], spec.meta(task, "primary", 0))
    return build_synthesizer([root / "demo"], SynthesisConfig()), caps


def test_alignments_try_every_turn_then_the_low_lambda(unscrew_square):
    """Both λ with every turn carried on the demo path, then both with every turn but 0 kept
    in the hand."""
    syn, _ = unscrew_square
    triples = syn._alignments(syn.seeds[0])
    n = len(SYMMETRY_TURNS)
    assert [p.lam for p, _, _ in triples] == [1.0] * n + [LAMBDA_RETRY] * n + [1.0] * (n - 1) + [LAMBDA_RETRY] * (n - 1)
    assert [t for _, t, _ in triples] == list(SYMMETRY_TURNS) * 2 + list(SYMMETRY_TURNS[1:]) * 2
    assert [h for _, _, h in triples] == [False] * (2 * n) + [True] * (2 * n - 2)


def test_square_bottle_is_accepted_with_the_low_lambda_and_unscrews(unscrew_square):
    from bidemosyn.dataset import Episode
    from bidemosyn.twin.replay import replay_episode

    syn, caps = unscrew_square
    ep = syn.run(caps[1])
    assert isinstance(ep, Episode), f"rejected: {ep.stage} {ep.reason} {ep.detail}"
    assert ep.meta["lambda"] == LAMBDA_RETRY
    res = replay_episode("unscrew", caps[1], ep.keyposes)
    assert res.success, res.reason


def test_a_rejection_reports_the_plain_alignment_failure(unscrew_square):
    """Without the λ retry (and the turns kept in the hand) the far-corner square bottle
    (cell 22) is rejected: every turn collides at the twist except those whose start pose is
    out of reach, the last one tried (180°) among them; the rejection names the plain
    alignment's collision."""
    from bidemosyn.dataset import Rejection
    from bidemosyn.synthesize.pipeline import Synthesizer

    class NoLambdaRetry(Synthesizer):
        def _alignments(self, seed):
            return [(p, t, h) for p, t, h in super()._alignments(seed) if p.lam == self.config.lam and not h]

    syn, caps = unscrew_square
    rej = NoLambdaRetry(syn.seeds, syn.workcell, syn.config).run(caps[22])
    assert isinstance(rej, Rejection)
    assert (rej.stage, rej.reason) == ("collision", "keypose-collision") and "10->11" in rej.detail, rej.detail


def test_a_handed_over_spoon_travels_with_the_receiving_gripper(tmp_path):
    """reorient: the right arm hands the spoon to the left. The object the right gripper
    releases while the left is closed round it goes on with the left gripper in the
    validator's world, so the left fingers leaving it touch nothing at the handover point."""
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


def test_a_round_cup_under_a_far_spout_is_held_from_the_arm_side(tmp_path):
    """pressing, the shampoo bottle in the far right front corner: the cup's place under the
    spout is out of the left arm's reach with the demo's grasp side and with every symmetry
    turn whose turned frame follows the demo path. The round cup turned in the hand, with its
    own frame on the demo path, is held from the side facing the left arm and replays."""
    from bidemosyn.dataset import Episode, Rejection
    from bidemosyn.synthesize import SynthesisConfig
    from bidemosyn.synthesize.pipeline import Synthesizer
    from bidemosyn.synthesize.run import build_synthesizer
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.replay import episode_via, replay_episode
    from bidemosyn.twin.scene import ObjectPlacement, build_scene
    from bidemosyn.twin.tasks import get_task
    import numpy as np

    task = get_task("pressing")
    write_demo(task, tmp_path / "demo")
    scene = build_scene(task, {"cup": "tumbler_round", "bottle": "pump_octo"},
                        {"cup": ObjectPlacement(-0.061, -0.253, 0.0), "bottle": ObjectPlacement(0.277, -0.254, 0.0)})
    write_capture_dir(scene, tmp_path / "cap", {"task": "pressing"})
    syn = build_synthesizer([tmp_path / "demo"], SynthesisConfig())

    class TurnedFrameCarried(Synthesizer):
        def _alignments(self, seed):
            return [(p, t, r) for p, t, r in super()._alignments(seed) if not r]

    rej = TurnedFrameCarried(syn.seeds, syn.workcell, syn.config).run(tmp_path / "cap")
    assert isinstance(rej, Rejection) and (rej.stage, rej.reason) == ("ik", "unreachable"), rej
    res = syn.run(tmp_path / "cap")
    assert isinstance(res, Episode), (res.stage, res.reason, res.detail)
    assert res.meta.get("symmetry_turn_in_hand") is True and res.meta.get("symmetry_turn_deg"), res.meta
    joints = np.array([[kp.left.joints, kp.right.joints] for kp in res.keyposes])
    via = episode_via(joints, res.dense_joints.reshape(len(res.dense_joints), 2, -1))
    out = replay_episode(task, tmp_path / "cap", res.keyposes, via)
    assert out.success, (out.reason, out.detail)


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
