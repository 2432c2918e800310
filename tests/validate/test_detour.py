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
    from bidemosyn.validate.detour import returns_to_table

    wc, world, validator, at = _lifted_cube_world(half=0.01, fingers_round=False)  # a 20 mm cube on the TCP
    clearance = wc.validation.plan_clearance

    low, high, mid = at(0.0, 0.0), at(0.0, 0.15), at(0.05, 0.05)
    near = at(0.05, clearance / 2)
    assert not returns_to_table(validator, np.stack([low, high]))  # a lift-off
    assert not returns_to_table(validator, np.stack([high, low]))  # a placing
    assert not returns_to_table(validator, np.stack([low, high, mid, high]))  # down, but clear of the table
    assert returns_to_table(validator, np.stack([low, high, near, high]))  # back down to the table and up
    assert not returns_to_table(validator, np.stack([high, near, high]))  # carried from the air: may touch
    world.detach(Arm.LEFT)
    assert not returns_to_table(validator, np.stack([low, high, near, high]))  # nothing carried


def _lifted_cube_world(half: float = 0.04, fingers_round: bool = True):
    """(workcell, world, validator, at) with a cube of half size ``half`` (m) carried by the
    primary's left arm, centred on its TCP: ``fingers_round``, the gripper open round it and the
    cube turned upright while the TCP points down; ``at(dx, height, R)`` the stacked joints
    with the cube's bottom ``height`` (m) above the table."""
    from bidemosyn.demo import Arm
    from bidemosyn.geometry import make_T, rot_x
    from bidemosyn.robot import RobotModel
    from bidemosyn.robot.collision import CollisionWorld
    from bidemosyn.robot.ik import IKSolver
    from bidemosyn.robot.obstacles import Obstacle
    from bidemosyn.robot.validate import TrajectoryValidator
    from bidemosyn.workcell import load_workcell

    wc = load_workcell("primary")
    robot = RobotModel.from_workcell(wc)
    world = CollisionWorld(robot, [Obstacle.box("a", make_T(p=[0, 0, -5.0]), [half] * 3)])
    validator = TrajectoryValidator(world)
    ik = IKSolver(robot)
    if fingers_round:
        world.set_gripper(Arm.LEFT, 1.0)
    world.attach(Arm.LEFT, "a", make_T(rot_x(np.pi)) if fingers_round else make_T(p=[0.0, 0.0, 0.0]))
    T_home = robot.fk(Arm.LEFT, robot.home(Arm.LEFT))

    def at(dx: float, height: float, R=None) -> np.ndarray:
        """Stacked joints with the cube's bottom ``height`` (m) above the table (``R``: the TCP turned)."""
        T = T_home.copy()
        if R is not None:
            T[:3, :3] = T[:3, :3] @ R
        T[0, 3] += dx
        T[2, 3] = wc.table_height + half + height
        res = ik.solve(Arm.LEFT, T, robot.home(Arm.LEFT))
        assert res.success
        return validator.space.join({Arm.LEFT: res.q, Arm.RIGHT: robot.home(Arm.RIGHT)})

    return wc, world, validator, at


def test_a_detour_carries_an_object_held_in_the_air_no_lower_than_its_lower_end():
    """A plan between two poses that both hold the carried object above the table's
    ``plan_clearance`` goes no lower than the lower of the two (a hovering mug lowered onto
    the table on the way leaves the fingers); a detour from the table (a lift-off) may
    touch it."""
    from bidemosyn.demo import Arm
    from bidemosyn.validate.detour import before_plan, carried_heights

    wc, world, validator, at = _lifted_cube_world()
    clearance = wc.validation.plan_clearance
    low, mid, high, dip = at(0.0, 0.0), at(0.0, 0.05), at(0.0, 0.15), at(0.05, 0.03)
    assert carried_heights(validator, high)["a"] == pytest.approx(0.15, abs=0.002)
    assert validator.valid(dip)
    before_plan(validator, [], np.stack([high, mid]))
    assert validator.valid(mid) and validator.valid(high)  # its own ends pass
    assert not validator.valid(dip)  # below the lower end on this plan
    assert ("a", "height-limit") in world.check(validator.space.split(dip)).pairs
    world.limit_height(Arm.LEFT, None)
    world.set_clearance(0.0)
    assert validator.valid(dip)
    before_plan(validator, [], np.stack([low, high]))
    assert validator.valid(dip)  # a lift-off's object starts on the table
    world.set_clearance(0.0)


def test_a_carried_object_tilts_on_a_motion_no_more_than_at_its_ends_plus_a_margin():
    """A straight joint move that rolls a carried object over on the way (a wrist turning
    a full turn through its range) spills it: its tilt is bounded by its ends' tilts plus
    ``CARRY_TILT_MARGIN``."""
    from bidemosyn.geometry import rot_y
    from bidemosyn.validate.detour import CARRY_TILT_MARGIN, limit_carried_tilts

    wc, world, validator, at = _lifted_cube_world()
    up, side = at(0.0, 0.15), at(0.0, 0.15, rot_y(np.pi / 2))
    slight = at(0.0, 0.15, rot_y(CARRY_TILT_MARGIN / 2))
    limit_carried_tilts(world, validator.space, up, up)
    assert validator.valid(slight) and not validator.valid(side)
    limit_carried_tilts(world, validator.space, up, side)  # a pour tilts it on purpose
    assert validator.valid(side)


def test_only_the_named_objects_keep_level():
    """``names`` (the objects that rest upright, containers) are the ones bounded: a lying
    marker may roll on the way, and a detour planned for it is not held to its ends' tilt (the straight segment's bound,
    which :func:`before_plan` leaves in place)."""
    from bidemosyn.geometry import rot_y
    from bidemosyn.validate.detour import before_plan, limit_carried_tilts

    wc, world, validator, at = _lifted_cube_world()
    up, side = at(0.0, 0.15), at(0.0, 0.15, rot_y(np.pi / 2))
    limit_carried_tilts(world, validator.space, up, up, names={"mug"})
    assert validator.valid(side)  # "a" is not named: free to turn
    limit_carried_tilts(world, validator.space, up, up, names={"a"})
    assert not validator.valid(side)
    from bidemosyn.demo import Arm

    before_plan(validator, [], np.stack([up, up]))  # the straight segment's bound holds on the plan
    assert not validator.valid(side)
    world.limit_tilt(Arm.LEFT, None)
    before_plan(validator, [], np.stack([up, up]))  # it sets no tilt bound of its own
    assert validator.valid(side)


def test_no_detour_replaces_a_segment_that_pours():
    """A carried upright object tilted more than ``CARRY_TILT_MARGIN`` at either end of a
    segment is being poured (:func:`pours`): only the straight segment keeps its stream where
    the demo poured it. Upright at both ends (within the margin) a detour may carry it; a
    lying object (not named) never pours."""
    from bidemosyn.demo import Arm
    from bidemosyn.geometry import rot_y
    from bidemosyn.validate.detour import CARRY_TILT_MARGIN, pours

    wc, world, validator, at = _lifted_cube_world()
    up, slight = at(0.0, 0.15), at(0.0, 0.15, rot_y(CARRY_TILT_MARGIN / 2))
    tilted = at(0.0, 0.15, rot_y(2 * CARRY_TILT_MARGIN))
    space = validator.space
    assert not pours(world, space, up, slight)
    assert pours(world, space, up, tilted) and pours(world, space, tilted, up)
    assert pours(world, space, tilted, tilted, names={"a"})
    assert not pours(world, space, tilted, tilted, names={"mug"})  # "a" is not an upright object
    world.detach(Arm.LEFT)
    assert not pours(world, space, tilted, tilted)  # nothing carried
