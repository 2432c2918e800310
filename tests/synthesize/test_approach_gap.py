"""On the last approach an open gripper may touch the object it is about to grasp only in
the gap between its fingers (``robot.regions``, ``synthesize.grasp_window``): the rest of
the object's shape is still checked. The mug's cup wall pressing an open finger pad beside
the handle it approaches was allowed before (the whole mug was), and pushed the real mug."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from bidemosyn.demo import Arm, ArmState, Keypose  # noqa: E402
from bidemosyn.geometry import make_T  # noqa: E402


@pytest.fixture(scope="module")
def world():
    from bidemosyn.robot import RobotModel
    from bidemosyn.robot.collision import CollisionWorld
    from bidemosyn.robot.obstacles import Obstacle
    from bidemosyn.workcell import load_workcell

    robot = RobotModel.from_workcell(load_workcell("primary"))
    w = CollisionWorld(robot, [Obstacle.box("obj", make_T(p=[0, 0, -5.0]), [0.01] * 3)])
    for a in Arm:
        w.set_gripper(a, 0.0)
    return w


def _free(world, T_world_obj, half, shape, pairs=(), regions=()) -> bool:
    world.set_object("obj", T_world_obj, shape, half)
    world.allow_for_now(list(pairs), list(regions))
    q = {a: world.robot.home(a) for a in Arm}
    return world.is_free(q)


def _gap_at_left_tcp(world):
    from bidemosyn.robot.regions import gripper_gap, region_at

    T_tcp = world.robot.fk(Arm.LEFT, world.robot.home(Arm.LEFT))
    return T_tcp, region_at(gripper_gap(world.robot, Arm.LEFT), T_tcp)


def test_the_gap_is_between_the_open_finger_pads(world):
    from bidemosyn.robot.regions import gripper_gap

    gap = gripper_gap(world.robot, Arm.LEFT)
    assert np.isclose(gap.half[0], 0.041)  # the open pads' inner faces at +-40 mm, plus 1 mm
    assert np.isclose(gap.half[1], 0.011)  # the pads' width


def test_an_object_between_the_fingers_may_touch_their_inner_faces_only(world):
    T_tcp, gap = _gap_at_left_tcp(world)
    region = [("left_gripper", "obj", gap)]
    between = T_tcp @ make_T(p=[0.0, 0.0, 0.0])  # 0.5 mm into both inner faces
    assert not _free(world, between, [0.0405, 0.005, 0.005], "box")
    assert _free(world, between, [0.0405, 0.005, 0.005], "box", regions=region)
    outside = T_tcp @ make_T(p=[0.052 + 0.0095, 0.0, 0.0])  # 0.5 mm into pad a's outer face
    assert not _free(world, outside, [0.01, 0.005, 0.005], "box", regions=region)
    assert _free(world, outside, [0.01, 0.005, 0.005], "box", pairs=[("left_gripper", "obj")])  # the old rule


def _mug_at(T_tcp, handle_x: float):
    """A mug (box 126 x 94 x 50 mm) whose handle block is between the open fingers (the
    mug's y along the closing axis), with the TCP at ``handle_x`` (mug frame) along it."""
    R = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # mug x, y, z in the TCP frame
    return T_tcp @ make_T(R, [0.0, -handle_x, -0.015]), np.array([0.063, 0.047, 0.025])


def test_cup_wall_beside_the_handle_is_checked_on_the_approach(world):
    T_tcp, gap = _gap_at_left_tcp(world)
    region = [("left_gripper", "obj", gap)]
    T_far, half = _mug_at(T_tcp, 0.045)  # grasped out on the handle: the cup clears the pads
    assert _free(world, T_far, half, "mug", regions=region)
    T_near, half = _mug_at(T_tcp, 0.012)  # near the handle's root: the cup wall meets the pads
    assert not _free(world, T_near, half, "mug")
    assert _free(world, T_near, half, "mug", pairs=[("left_gripper", "obj")])  # hidden before
    assert not _free(world, T_near, half, "mug", regions=region)


def test_only_the_last_approach_is_limited_to_the_gap(world):
    from bidemosyn.robot.regions import gripper_gap
    from bidemosyn.validate.grasp_window import grasp_contacts

    T_close = make_T(p=[0.1, 0.2, 0.3])
    grips = [0, 0, 0, 1, 1, 0, 0]  # approach, last approach, close, hold, open, retreat
    kps = [Keypose(float(k), ArmState(T_close if k >= 2 else np.eye(4), g), ArmState(np.eye(4), 0))
           for k, g in enumerate(grips)]
    acted = {"left": ["obj"], "right": []}
    gaps = {a: gripper_gap(world.robot, a) for a in Arm}
    last = grasp_contacts(kps, 1, acted, gaps)
    assert last.pairs == [] and [(a, b) for a, b, _ in last.regions] == [("left_gripper", "obj")]
    assert last.regions[0][2].holds(T_close[:3, 3])  # the gap at the keypose where it closes
    for k in (2, 3, 4, 5):  # closing, holding, opening, retreat: the whole object
        assert grasp_contacts(kps, k, acted, gaps).pairs == [("left_gripper", "obj")]
    assert grasp_contacts(kps, 1, acted, None).pairs == [("left_gripper", "obj")]  # no fingers: as before
    # an object the other arm holds (a cap on the bottle in the other hand): the whole object
    assert grasp_contacts(kps, 1, acted, gaps, held={"left": None, "right": "obj"}).pairs == [("left_gripper", "obj")]
