"""Every built-in workcell generated from example-robot-data: loads, compiles, home above the
table, camera view, robot check figures."""

from __future__ import annotations

import pytest

from bidemosyn.demo import ARMS, Arm

from .conftest import assert_camera_sees_workspace_and_home_grippers, assert_check_figures, at_home, load_or_skip

NAMES = ("baxter", "panda-pair", "ur5-pair")


@pytest.mark.parametrize("name", NAMES)
def test_loads_compiles_and_home_points_down_above_the_table(name: str) -> None:
    from bidemosyn.robot import CollisionWorld, RobotModel

    load_or_skip(name)
    robot = RobotModel.from_workcell(name)
    for a in ARMS:
        T = robot.fk(a, robot.home(a))
        assert T[2, 3] > 0.15 and T[:3, 2] @ [0, 0, -1] > 0.95
        assert robot.arms[a].gripper_open.size == 2
    assert robot.fk(Arm.LEFT, robot.home(Arm.LEFT))[0, 3] < 0 < robot.fk(Arm.RIGHT, robot.home(Arm.RIGHT))[0, 3]
    assert CollisionWorld(robot).is_free({a: robot.home(a) for a in ARMS})
    wc, m, _ = at_home(name)
    assert m.geom("table") is not None and m.nu >= 2 * len(wc.arms["left"].joints) + 2


@pytest.mark.parametrize("name", NAMES)
def test_camera_sees_the_workspace_corners_and_the_home_grippers(name: str) -> None:
    assert_camera_sees_workspace_and_home_grippers(name)


@pytest.mark.parametrize("name", NAMES)
def test_robot_check_figures_on_a_small_sample(name: str) -> None:
    assert_check_figures(name)
