"""A planned detour may not bring two task objects into contact unless they touch at its
ends (``synthesize.detour.before_plan``; ``CollisionWorld.forbid_for_now``)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")


def test_objects_may_touch_on_a_detour_only_where_they_touch_at_its_ends():
    from bidemosyn.demo import Arm
    from bidemosyn.geometry import make_T
    from bidemosyn.robot import RobotModel
    from bidemosyn.robot.collision import CollisionWorld
    from bidemosyn.robot.obstacles import Obstacle
    from bidemosyn.robot.validate import TrajectoryValidator
    from bidemosyn.validate.detour import before_plan
    from bidemosyn.workcell import load_workcell

    robot = RobotModel.from_workcell(load_workcell("primary"))
    obstacles = [Obstacle.box(n, make_T(p=[0, 0, -5.0 - i]), [0.01] * 3) for i, n in enumerate(("a", "b"))]
    world = CollisionWorld(robot, obstacles, allow=[("a", "b")])
    validator = TrajectoryValidator(world)
    q = {a: robot.home(a) for a in Arm}
    T_tcp = robot.fk(Arm.LEFT, q[Arm.LEFT])
    world.attach(Arm.LEFT, "a", make_T(p=[0.0, 0.0, 0.0]))  # carried between the fingers
    x = validator.space.join(q)
    states = np.stack([x, x])

    world.set_box("b", T_tcp @ make_T(p=[0.0, 0.0, 0.3]), [0.02] * 3)  # apart at the ends
    assert validator.valid(x)
    before_plan(validator, [("a", "b")], states)
    world.set_box("b", T_tcp @ make_T(p=[0.0, 0.0, 0.015]), [0.02] * 3)  # met on the way
    assert not validator.valid(x)  # forbidden on this detour
    world.forbid_for_now()
    assert validator.valid(x)  # the task objects' own rule again

    before_plan(validator, [("a", "b")], states)  # touching at the ends: a pour, an insertion
    assert validator.valid(x)
