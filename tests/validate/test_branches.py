"""Validation picks another IK branch when the one nearest the previous keypose collides,
but never switches the branch of an arm that stands still.

The twin's unscrew+pouring demo drops the cap behind the workspace: the IK solution nearest
the twisting pose puts the right arm's upper links into the table, the twin's own (recorded)
solution turns the base by half a turn. The demo itself must validate."""

from __future__ import annotations

import numpy as np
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


class _FixedIK:
    """An IK whose every solution is ``q`` (the solution continued from the demo's joints)."""

    def __init__(self, q, success: bool = True):
        self.q, self.success, self.refs = np.asarray(q, float), success, []

    def solve(self, arm, T_world_tcp, q_ref=None):
        from bidemosyn.robot.ik import IKResult

        self.refs.append(np.asarray(q_ref, float))
        return IKResult(self.success, self.q.copy(), "ok" if self.success else "singular", 0.0, 0.0, 1)


def _nearest(q, success: bool = True):
    from bidemosyn.robot.ik import IKResult

    return IKResult(success, np.asarray(q, float), "ok" if success else "singular", 0.0, 0.0, 1)


# a 6-joint wrist: (roll, angle, rotate) and (roll + pi, -angle, rotate + pi) reach the same TCP
DEMO_PREV = np.array([0.0, -0.96, 1.16, 0.0, -0.3, 0.0])
DEMO_HERE = np.array([-0.23, -0.45, 0.93, 0.2, 0.6, -0.37])
PREV = np.array([-0.47, -0.95, 1.16, -1.1, -0.64, 1.07])
DEMO_BRANCH = np.array([-0.38, -0.43, 0.91, 0.39, 0.66, -0.74])
FLIPPED = np.array([-0.38, -0.43, 0.91, 0.39 - np.pi, -0.66, -0.74 + np.pi])


def test_follow_demo_takes_the_demos_branch_when_its_motion_is_the_demos():
    from bidemosyn.demo import Arm
    from bidemosyn.validate.branches import follow_demo, motion_deviation

    demo_motion = DEMO_HERE - DEMO_PREV
    assert motion_deviation(DEMO_BRANCH, PREV, demo_motion) < motion_deviation(FLIPPED, PREV, demo_motion)
    ik = _FixedIK(DEMO_BRANCH)
    res = follow_demo(ik, Arm.RIGHT, np.eye(4), _nearest(FLIPPED), PREV, DEMO_PREV, DEMO_HERE)
    assert np.array_equal(res.q, DEMO_BRANCH)
    assert np.array_equal(ik.refs[0], DEMO_HERE)  # continued from the demo's own joints


def test_follow_demo_keeps_the_nearest_solution_unless_another_follows_the_demo_better():
    from bidemosyn.demo import Arm
    from bidemosyn.validate.branches import SAME_BRANCH, follow_demo

    nearest = _nearest(DEMO_BRANCH)
    # the same solution (within SAME_BRANCH): the nearest one, bit for bit
    same = follow_demo(_FixedIK(DEMO_BRANCH + SAME_BRANCH / 2), Arm.RIGHT, np.eye(4), nearest, PREV, DEMO_PREV, DEMO_HERE)
    assert same is nearest
    # another branch whose motion is farther from the demo's: kept
    assert follow_demo(_FixedIK(FLIPPED), Arm.RIGHT, np.eye(4), nearest, PREV, DEMO_PREV, DEMO_HERE) is nearest
    # a full turn of the forearm is no demo motion, though both ends are the same TCP
    turned = DEMO_BRANCH + np.array([0, 0, 0, 2 * np.pi, 0, 0])
    assert follow_demo(_FixedIK(turned), Arm.RIGHT, np.eye(4), nearest, PREV, DEMO_PREV, DEMO_HERE) is nearest
    # no demo joints, or no solution from them: the nearest
    assert follow_demo(_FixedIK(FLIPPED), Arm.RIGHT, np.eye(4), nearest, PREV, None, None) is nearest
    assert follow_demo(_FixedIK(FLIPPED, False), Arm.RIGHT, np.eye(4), nearest, PREV, DEMO_PREV, DEMO_HERE) is nearest
    # the nearest failed, the demo's branch has a solution
    failed = _nearest(PREV, success=False)
    assert follow_demo(_FixedIK(FLIPPED), Arm.RIGHT, np.eye(4), failed, PREV, DEMO_PREV, DEMO_HERE).success


@pytest.mark.parametrize("past, kept", [(2e-4, False), (0.02, True)])
def test_a_hinge_just_past_its_limit_stops_there_instead_of_turning_a_full_turn(past, kept):
    """ALOHA's wrist rotate spans -pi..pi. A pose whose wrist angle lies ``past`` beyond +pi,
    solved from an angle below it, comes back from the solver one turn the other way, near
    -pi (a full turn of the hand, with a carried mug in it): :func:`unturned` takes the angle at
    the limit where the pose there is within the IK's rotation tolerance, and keeps the turned
    solution where it is not."""
    pytest.importorskip("gym_aloha", reason="gym-aloha (extra 'aloha') is not installed")
    from bidemosyn.demo import Arm
    from bidemosyn.robot.ik import IKConfig
    from bidemosyn.validate.branches import unturned

    robot = _robot("aloha")
    a = robot.arms[Arm.RIGHT]
    j = a.n - 1
    assert a.hinge[j] and a.upper[j] == pytest.approx(np.pi, abs=1e-4)
    prev = a.home.copy()
    prev[j] = a.upper[j] - 0.3
    target = prev.copy()
    target[j] = a.upper[j] + past
    T = robot.fk(Arm.RIGHT, target)
    turned = target.copy()
    turned[j] -= 2 * np.pi
    res = unturned(robot, IKConfig(), Arm.RIGHT, T, _nearest(turned), prev)
    if kept:
        assert res.q[j] == pytest.approx(turned[j])
    else:
        assert res.q[j] == pytest.approx(a.upper[j]) and res.rot_error <= IKConfig().rot_tol
        assert np.abs(res.q - prev).max() < 0.31
    assert unturned(robot, IKConfig(), Arm.RIGHT, T, _nearest(turned, success=False), prev).q[j] == pytest.approx(turned[j])


def test_an_approach_blocked_at_its_end_switches_branch_at_its_start(tmp_path, monkeypatch):
    """Baxter, pouring, a mug in the row nearest the torso: on the demo's IK branch the right
    elbow rests on the torso at the pinch above the handle, and the free branches of that
    keypose alone leave the straight approach. The branch switched at the approach's first
    keypose (reached from the start joints) comes down straight and is accepted; without
    that switch the capture is rejected at the pinch."""
    from bidemosyn.dataset import Rejection
    from bidemosyn.synthesize import SynthesisConfig
    from bidemosyn.synthesize.run import build_synthesizer
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.validate.trajectory import TrajectoryChecker
    from tests.factories import twin_scene_capture

    spec = twin_scene_capture("pouring", "baxter", 3, tmp_path / "cap")
    assert spec.placement["mug"].x < 0.1  # the cells nearest the torso
    task = get_task("pouring")
    write_demo(task, tmp_path / "demo", platform="baxter")
    syn = build_synthesizer([tmp_path / "demo"], SynthesisConfig())
    res = syn.run(tmp_path / "cap")
    assert not isinstance(res, Rejection), (res.stage, res.reason, res.detail)
    monkeypatch.setattr(TrajectoryChecker, "_earlier_branch", lambda self, *args: None)
    res = syn.run(tmp_path / "cap")
    assert isinstance(res, Rejection) and res.reason == "keypose-collision" and "right" in res.detail
