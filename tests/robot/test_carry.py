"""A carried object may be held to a tilt limit: a detour must not tip a full bottle over."""

from __future__ import annotations

import numpy as np

from bidemosyn.demo import Arm
from bidemosyn.geometry import T_inv, make_T, rot_x, rot_y
from bidemosyn.robot import CollisionWorld, IKSolver, Obstacle, RobotModel


def _q(robot: RobotModel, T_world_tcp: np.ndarray) -> np.ndarray:
    res = IKSolver(robot).solve(Arm.LEFT, T_world_tcp)
    assert res.success, res
    return res.q


def test_tilt_limit_binds_only_a_carried_object(primary: RobotModel) -> None:
    T_world_bottle = make_T(np.eye(3), [-0.2, 0.0, 0.3])
    ob = Obstacle.box("bottle", T_world_bottle, [0.03, 0.03, 0.08])
    world = CollisionWorld(primary, [ob], allow=[("left_gripper", "bottle")])
    T_hold = make_T(rot_x(np.pi), [-0.2, 0.0, 0.35])  # gripper pointing down onto the bottle's top
    upright = _q(primary, T_hold)
    tipped = _q(primary, make_T(rot_y(np.deg2rad(40)) @ rot_x(np.pi), [-0.2, 0.0, 0.35]))
    world.limit_tilt(Arm.LEFT, np.deg2rad(20))
    assert world.is_free({Arm.LEFT: tipped}), "no object carried: the limit does not apply"
    world.attach(Arm.LEFT, "bottle", T_inv(T_hold) @ T_world_bottle)
    tilt = world.carried_tilt({Arm.LEFT: tipped})[Arm.LEFT]
    assert abs(np.rad2deg(tilt) - 40.0) < 0.5
    assert world.carried_tilt({Arm.LEFT: upright})[Arm.LEFT] < 1e-3  # IK tolerance
    assert world.is_free({Arm.LEFT: upright})
    assert not world.is_free({Arm.LEFT: tipped})
    assert ("bottle", "tilt-limit") in world.check({Arm.LEFT: tipped}).pairs
    world.limit_tilt(Arm.LEFT, None)
    assert world.is_free({Arm.LEFT: tipped})


def test_carried_object_pose_is_tcp_pose_times_grasp(primary: RobotModel) -> None:
    """The carried object's free joint follows ``fk(q) @ T_tcp_obj`` exactly (to rounding),
    for a grasp that is neither upright nor centred."""
    ob = Obstacle.box("bottle", make_T(np.eye(3), [-0.2, 0.0, 0.3]), [0.03, 0.03, 0.08])
    world = CollisionWorld(primary, [ob])
    T_tcp_obj = make_T(rot_y(0.4) @ rot_x(1.1), [0.01, -0.02, 0.05])
    world.attach(Arm.LEFT, "bottle", T_tcp_obj)
    q = _q(primary, make_T(rot_y(np.deg2rad(30)) @ rot_x(np.pi), [-0.25, 0.05, 0.35]))
    world.is_free({Arm.LEFT: q})
    world.detach(Arm.LEFT)  # rests where the last check put it
    T_expected = primary.fk(Arm.LEFT, q) @ T_tcp_obj
    T_got = world.obstacles["bottle"].T_world_obj
    assert np.allclose(T_got, T_expected, atol=1e-9)
    tilt = np.arccos(np.clip(T_expected[2, 2], -1.0, 1.0))
    world.attach(Arm.LEFT, "bottle", T_tcp_obj)
    assert abs(world.carried_tilt({Arm.LEFT: q})[Arm.LEFT] - tilt) < 1e-9
