"""Thresholds of ``validate.trajectory`` that come from the gripper's measured size."""

from __future__ import annotations

import pytest

pytest.importorskip("mujoco")


@pytest.mark.parametrize("name", ["primary", "panda-pair"])
def test_the_grasp_reach_follows_the_gripper_size(name):
    """30 mm for primary's 80 mm gripper with 81 mm fingers; the Panda hand's shorter fingers
    (54 mm) reach less; a copy scaled by 0.6 reaches 0.6 times as far."""
    from bidemosyn.demo import Arm
    from bidemosyn.robot import RobotModel
    from bidemosyn.robot.regions import gripper_size
    from bidemosyn.validate.trajectory import GRASP_REACH, grasp_reach
    from tests.factories import scaled_robot

    if name == "panda-pair":
        pytest.importorskip("cmeel", reason="example-robot-data (extra 'robots') is not installed")
    robot = RobotModel.from_workcell(name)
    size = gripper_size(robot, Arm.LEFT)
    assert grasp_reach(robot, Arm.LEFT) == pytest.approx(GRASP_REACH * min(size) / 2)
    if name == "primary":
        assert grasp_reach(robot, Arm.LEFT) == pytest.approx(0.03, abs=1e-6)
    else:
        assert grasp_reach(robot, Arm.LEFT) == pytest.approx(0.75 * 0.0542 / 2, abs=5e-4)
    assert grasp_reach(scaled_robot(robot, 0.6), Arm.LEFT) == pytest.approx(0.6 * grasp_reach(robot, Arm.LEFT), rel=1e-6)


def test_the_first_move_from_the_start_joints_is_checked():
    """The straight joint move from home to keypose 0, which the robot makes before the
    episode's path begins: free in an empty scene, the first colliding pair where an
    obstacle stands halfway along it."""
    import numpy as np

    from bidemosyn.demo import ARMS, Arm
    from bidemosyn.geometry import make_T
    from bidemosyn.robot import RobotModel
    from bidemosyn.validate.trajectory import TrajectoryChecker

    robot = RobotModel.from_workcell("primary")
    checker = TrajectoryChecker(robot)
    world, validator = checker._world(("post",), ())
    home = {a: robot.home(a) for a in ARMS}
    goal = {**home, Arm.LEFT: home[Arm.LEFT] + np.array([0.6, 0.3, -0.3, 0.2, 0.0, 0.0])[: robot.arms[Arm.LEFT].n]}
    x0 = validator.space.join(goal)
    world.set_box("post", make_T(p=[0, 0, -10.0]), [0.01] * 3)
    assert checker._first_move_collision(x0, validator, None) is None
    mid = validator.space.split((validator.space.join(home) + x0) / 2)
    p_mid = robot.fk(Arm.LEFT, mid[Arm.LEFT])[:3, 3]
    world.set_box("post", make_T(p=p_mid), [0.03] * 3)
    hit = checker._first_move_collision(x0, validator, None)
    assert hit is not None and "post" in hit and any(n.startswith("left_") for n in hit), hit


def test_the_dense_path_passes_through_every_keypose_joints_after_a_first_move_branch(monkeypatch):
    """Keypose 0's branch choice for the first move re-solves the later keyposes from it; the
    segment into keypose 1 goes to their new joints, so that the dense trajectory passes
    through the joints stored with every keypose (the twin's replay follows it keypose by
    keypose)."""
    import numpy as np

    from bidemosyn.deconstruct import deconstruct
    from bidemosyn.demo import ARMS
    from bidemosyn.robot import RobotModel
    from bidemosyn.validate.trajectory import TrajectoryChecker
    from tests.factories import DemoBuilder

    b = DemoBuilder([("bottle", "left")], task="test")
    b.move("left", dp=(0.05, 0.05, -0.05)).move("left", dp=(0.05, 0.0, 0.0)).move("left", dp=(0.0, 0.05, 0.05))
    demo = b.build()
    robot = RobotModel.from_workcell("primary")
    checker = TrajectoryChecker(robot)

    def turned_branch(self, keyposes, joints, validator, q_start):  # a branch whose re-solve moves keypose 1
        for k in range(1, len(joints)):
            joints[k] = {**joints[k], "left": joints[k]["left"] + np.eye(robot.arms[ARMS[0]].n)[-1] * 0.1}
        return validator.space.join({a: joints[0][a.value] for a in ARMS})

    monkeypatch.setattr(TrajectoryChecker, "_first_move_collision", lambda self, x0, validator, q_start: ("a", "b"))
    monkeypatch.setattr(TrajectoryChecker, "_first_move_branch", turned_branch)
    res = checker.check(demo.keyposes, deconstruct(demo), {})
    assert res.ok, (res.stage, res.reason, res.detail)
    dense = np.asarray(res.dense, float)
    for kp in res.keyposes:
        x = np.concatenate([kp.arm(a).joints for a in ARMS])
        assert np.abs(dense - x).max(axis=1).min() < 1e-5


def test_the_checkers_worlds_keep_the_workcells_arm_clearance():
    """Every collision world of the checker keeps ``validation.arm_clearance`` between the
    arms: a keypose whose arms pass a few millimetres apart (unscrew's left forearm by the
    twisting hand, 0.4 mm in an accepted episode that collided in the replay) is not free."""
    from bidemosyn.robot import RobotModel
    from bidemosyn.validate.trajectory import TrajectoryChecker

    robot = RobotModel.from_workcell("primary")
    world, _ = TrajectoryChecker(robot)._world(("bottle",), ())
    assert world.arm_clearance == robot.workcell.validation.arm_clearance > 0
