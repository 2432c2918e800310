"""The open gripper's gap region (``robot.regions``): an object between the fingers may touch
only the pads' inner faces; the rest of the object's shape, such as a mug's cup wall beside
the handle it approaches, is still checked."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from bidemosyn.demo import Arm  # noqa: E402
from bidemosyn.geometry import make_T  # noqa: E402


def _free(primary_world, T_world_obj, half, shape, pairs=(), regions=()) -> bool:
    primary_world.set_object("obj", T_world_obj, shape, half)
    primary_world.allow_for_now(list(pairs), list(regions))
    q = {a: primary_world.robot.home(a) for a in Arm}
    return primary_world.is_free(q)


def _gap_at_left_tcp(primary_world):
    from bidemosyn.robot.regions import gripper_gap, region_at

    T_tcp = primary_world.robot.fk(Arm.LEFT, primary_world.robot.home(Arm.LEFT))
    return T_tcp, region_at(gripper_gap(primary_world.robot, Arm.LEFT), T_tcp)


def test_the_gap_is_between_the_open_finger_pads(primary_world):
    from bidemosyn.robot.regions import gripper_gap

    gap = gripper_gap(primary_world.robot, Arm.LEFT)
    assert np.isclose(gap.half[0], 0.041)  # the open pads' inner faces at +-40 mm, plus 1 mm
    assert np.isclose(gap.half[1], 0.011)  # the pads' width


def test_an_object_between_the_fingers_may_touch_their_inner_faces_only(primary_world):
    T_tcp, gap = _gap_at_left_tcp(primary_world)
    region = [("left_gripper", "obj", gap)]
    between = T_tcp @ make_T(p=[0.0, 0.0, 0.0])  # 0.5 mm into both inner faces
    assert not _free(primary_world, between, [0.0405, 0.005, 0.005], "box")
    assert _free(primary_world, between, [0.0405, 0.005, 0.005], "box", regions=region)
    outside = T_tcp @ make_T(p=[0.052 + 0.0095, 0.0, 0.0])  # 0.5 mm into pad a's outer face
    assert not _free(primary_world, outside, [0.01, 0.005, 0.005], "box", regions=region)
    assert _free(primary_world, outside, [0.01, 0.005, 0.005], "box", pairs=[("left_gripper", "obj")])  # the old rule


def _mug_at(T_tcp, handle_x: float):
    """A mug (box 126 x 94 x 50 mm) whose handle block is between the open fingers (the
    mug's y along the closing axis), with the TCP at ``handle_x`` (mug frame) along it."""
    R = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # mug x, y, z in the TCP frame
    return T_tcp @ make_T(R, [0.0, -handle_x, -0.015]), np.array([0.063, 0.047, 0.025])


def test_cup_wall_beside_the_handle_is_checked_on_the_approach(primary_world):
    T_tcp, gap = _gap_at_left_tcp(primary_world)
    region = [("left_gripper", "obj", gap)]
    T_far, half = _mug_at(T_tcp, 0.045)  # grasped out on the handle: the cup clears the pads
    assert _free(primary_world, T_far, half, "mug", regions=region)
    T_near, half = _mug_at(T_tcp, 0.012)  # near the handle's root: the cup wall meets the pads
    assert not _free(primary_world, T_near, half, "mug")
    assert _free(primary_world, T_near, half, "mug", pairs=[("left_gripper", "obj")])  # hidden before
    assert not _free(primary_world, T_near, half, "mug", regions=region)




@pytest.mark.parametrize("name, opening", [("primary", 0.08), ("humanoid", 0.075), ("panda", 0.08)])
def test_the_finger_gap_is_read_from_the_models_finger_geoms(name, opening, robot_of):
    """The open opening between the fingers' inner faces, measured from the compiled model,
    is each gripper's known opening (primary 80 mm, humanoid 75 mm: docs/robot.md; the
    Panda hand 80 mm) and equals the workcell's ``gripper_max_opening``."""
    from bidemosyn.robot.regions import finger_boxes

    robot = robot_of(name)
    for a in Arm:
        f = finger_boxes(robot, a)
        assert f.opening == pytest.approx(opening, abs=5e-4)
        assert f.opening == pytest.approx(robot.workcell.arms[a.value].gripper_max_opening, abs=5e-4)
        assert f.length > 0.04


@pytest.mark.parametrize("name", ["primary", "panda"])
def test_the_finger_gap_and_length_scale_with_the_gripper(name, robot_of):
    from bidemosyn.robot.regions import finger_boxes
    from tests.factories import scaled_robot

    robot = robot_of(name)
    small = scaled_robot(robot, 0.5)
    f, g = finger_boxes(robot, Arm.LEFT), finger_boxes(small, Arm.LEFT)
    assert g.opening == pytest.approx(0.5 * f.opening, rel=1e-6)
    assert g.length == pytest.approx(0.5 * f.length, rel=1e-6)
    assert g.axis == f.axis


def test_a_finger_base_that_reaches_across_does_not_close_the_gap():
    """Baxter's finger bases reach behind the other finger (their boxes cross the midplane):
    the gap is between the geoms on each finger's own side, 57.7 mm on its left hand."""
    from bidemosyn.errors import MissingExtraError
    from bidemosyn.robot.model import RobotModel
    from bidemosyn.robot.regions import finger_boxes, gripper_gap
    from bidemosyn.workcell import load_workcell

    try:
        robot = RobotModel.from_workcell(load_workcell("baxter"))
    except MissingExtraError as exc:
        pytest.skip(str(exc))
    f = finger_boxes(robot, Arm.LEFT)
    assert f.opening == pytest.approx(0.0577, abs=5e-4)
    assert np.all(gripper_gap(robot, Arm.LEFT).half > 0)


def test_the_gap_and_the_ik_weight_follow_the_workcells_validation_section(primary) -> None:
    """``validation.contact_depth`` (m) widens the open-finger gap into each finger, and
    ``validation.ik_rot_weight`` (m/rad) is the IK's descent weight unless the config sets one."""
    import dataclasses

    from bidemosyn.robot import IKConfig, IKSolver, RobotModel
    from bidemosyn.robot.loading import load_spec
    from bidemosyn.robot.regions import finger_boxes, gripper_gap
    from bidemosyn.workcell import ValidationLimits

    wc = dataclasses.replace(primary.workcell, validation=ValidationLimits(contact_depth=0.003, ik_rot_weight=0.5))
    tuned = RobotModel(wc, load_spec(wc))
    axis = finger_boxes(primary, Arm.LEFT).axis
    wide, default = gripper_gap(tuned, Arm.LEFT).half[axis], gripper_gap(primary, Arm.LEFT).half[axis]
    assert wide - default == pytest.approx(0.002, abs=1e-9)  # 2 mm more on each side, as a half extent
    assert IKSolver(tuned).rot_weight == 0.5 and IKSolver(primary).rot_weight == 0.3
    assert IKSolver(tuned, IKConfig(rot_weight=0.1)).rot_weight == 0.1
