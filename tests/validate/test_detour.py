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


def test_a_detour_may_not_bring_a_lifted_object_back_to_the_table():
    from bidemosyn.demo import Arm
    from bidemosyn.geometry import make_T
    from bidemosyn.robot import RobotModel
    from bidemosyn.robot.collision import CollisionWorld
    from bidemosyn.robot.ik import IKSolver
    from bidemosyn.robot.obstacles import Obstacle
    from bidemosyn.robot.validate import TrajectoryValidator
    from bidemosyn.validate.detour import returns_to_table
    from bidemosyn.workcell import load_workcell

    wc = load_workcell("primary")
    robot = RobotModel.from_workcell(wc)
    world = CollisionWorld(robot, [Obstacle.box("a", make_T(p=[0, 0, -5.0]), [0.01] * 3)])
    validator = TrajectoryValidator(world)
    ik = IKSolver(robot)
    half = 0.01
    world.attach(Arm.LEFT, "a", make_T(p=[0.0, 0.0, 0.0]))  # a 20 mm cube centred on the TCP
    T_home = robot.fk(Arm.LEFT, robot.home(Arm.LEFT))
    clearance = wc.validation.plan_clearance

    def at(dx: float, height: float) -> np.ndarray:
        """Stacked joints with the cube's bottom ``height`` (m) above the table."""
        T = T_home.copy()
        T[0, 3] += dx
        T[2, 3] = wc.table_height + half + height
        res = ik.solve(Arm.LEFT, T, robot.home(Arm.LEFT))
        assert res.success
        return validator.space.join({Arm.LEFT: res.q, Arm.RIGHT: robot.home(Arm.RIGHT)})

    low, high, mid = at(0.0, 0.0), at(0.0, 0.15), at(0.05, 0.05)
    near = at(0.05, clearance / 2)
    assert not returns_to_table(validator, np.stack([low, high]))  # a lift-off
    assert not returns_to_table(validator, np.stack([high, low]))  # a placing
    assert not returns_to_table(validator, np.stack([low, high, mid, high]))  # down, but clear of the table
    assert returns_to_table(validator, np.stack([low, high, near, high]))  # back down to the table and up
    assert not returns_to_table(validator, np.stack([high, near, high]))  # carried from the air: may touch
    world.detach(Arm.LEFT)
    assert not returns_to_table(validator, np.stack([low, high, near, high]))  # nothing carried
