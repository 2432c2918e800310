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
