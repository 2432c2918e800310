"""Validation picks another IK branch when the one nearest the previous keypose collides,
but never switches the branch of an arm that stands still.

The twin's unscrew+pouring demo drops the cap behind the workspace: the IK solution nearest
the twisting pose puts the right arm's upper links into the table, the twin's own (recorded)
solution turns the base by half a turn. The demo itself must validate."""

from __future__ import annotations

import pytest

pytest.importorskip("mujoco")


def test_the_unscrew_pouring_demo_validates(tmp_path):
    from bidemosyn.perception.collision_shape import collision_boxes
    from bidemosyn.synthesize import SynthesisConfig
    from bidemosyn.synthesize.run import build_synthesizer
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.tasks import get_task

    write_demo(get_task("unscrew+pouring"), tmp_path / "demo")
    syn = build_synthesizer([tmp_path / "demo"], SynthesisConfig())
    seed = syn.seeds[0]
    # the objects as the pipeline checks them (a mug as cup + handle block, not its box:
    # the open fingers approaching the handle are inside the box, and on the last approach
    # only the gap between them may touch the object)
    boxes = collision_boxes(seed.object_specs, seed.poses, {n: e.points for n, e in seed.estimates.items()})
    assert syn.checker.solve_ik(seed.demo.keyposes).ok
    res = syn.checker.check(seed.demo.keyposes, seed.deco, boxes.shapes)
    assert res.ok, (res.stage, res.reason, res.detail)


def test_an_arm_standing_still_never_switches_branch(tmp_path):
    """inserting, marker in the front row near the centre: the right arm reaching for it hits
    the left arm, which holds the flipped cup still (the ground-truth oracle collides there
    too). Another IK branch of the *left* arm would be free, but the twin, like a robot
    following TCP keyposes, would not take it: the capture is rejected. (Without the turns
    kept in the hand: a cup held 30° turned about its axis keeps the left wrist out of the
    right arm's way, and that episode replays in the twin.)"""
    from bidemosyn.dataset import Rejection
    from bidemosyn.perception.collision_shape import collision_boxes
    from bidemosyn.synthesize import SynthesisConfig
    from bidemosyn.synthesize.pipeline import Synthesizer
    from bidemosyn.synthesize.run import build_synthesizer
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.scene import ObjectPlacement, build_scene
    from bidemosyn.twin.tasks import get_task

    class NoTurnInHand(Synthesizer):
        def _alignments(self, seed):
            return [(p, t, h) for p, t, h in super()._alignments(seed) if not h]

    task = get_task("inserting")
    write_demo(task, tmp_path / "demo")
    scene = build_scene(task, {"cup": "cup_square", "marker": "marker_round"},
                        {"cup": ObjectPlacement(-0.278, -0.230, 0.262), "marker": ObjectPlacement(0.054, -0.231, 0.262)})
    write_capture_dir(scene, tmp_path / "cap", {})
    syn = build_synthesizer([tmp_path / "demo"], SynthesisConfig())
    res = NoTurnInHand(syn.seeds, syn.workcell, syn.config).run(tmp_path / "cap")
    assert isinstance(res, Rejection), "accepted with a branch switch of the still left arm"
    assert res.reason == "keypose-collision" and "left" in res.detail


def _robot(name: str):
    from bidemosyn.robot import RobotModel

    if name == "panda-pair":
        pytest.importorskip("cmeel", reason="example-robot-data (extra 'robots') is not installed")
    return RobotModel.from_workcell(name)


@pytest.mark.parametrize("name, opening", [("primary", 0.08), ("panda-pair", 0.08)])
def test_the_approach_tolerance_is_a_quarter_of_the_measured_finger_gap(name, opening):
    from bidemosyn.demo import Arm
    from bidemosyn.validate.branches import approach_tolerance
    from tests.factories import scaled_robot

    robot = _robot(name)
    assert approach_tolerance(robot, Arm.LEFT) == pytest.approx(opening / 4, abs=2e-4)
    small = scaled_robot(robot, 0.6)
    assert approach_tolerance(small, Arm.LEFT) == pytest.approx(0.6 * approach_tolerance(robot, Arm.LEFT), rel=1e-6)
