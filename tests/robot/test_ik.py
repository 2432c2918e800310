"""IK round trips and rejection reasons on all three platforms."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from bidemosyn.demo import ARMS, Arm
from bidemosyn.geometry import make_T, rot_x
from bidemosyn.robot import CollisionWorld, IKConfig, IKSolver, RobotModel


def _targets(robot: RobotModel, n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    ik, world = IKSolver(robot), CollisionWorld(robot)
    out = []
    while len(out) < n:
        arm = ARMS[len(out) % 2]
        a = robot.arms[arm]
        q = a.random_q(rng)
        if ik.manipulability(a, q) > 0.005 and world.is_free({arm: q}):
            out.append((arm, q, robot.fk(arm, q)))
    return out


def test_ik_round_trip(robot: RobotModel) -> None:
    ik = IKSolver(robot)
    ok = 0
    for arm, _, T in _targets(robot, 30):
        res = ik.solve(arm, T)
        if res.success:
            T2 = robot.fk(arm, res.q)
            assert np.linalg.norm(T2[:3, 3] - T[:3, 3]) < 1e-3
            assert np.degrees(np.arccos(np.clip((np.trace(T2[:3, :3].T @ T[:3, :3]) - 1) / 2, -1, 1))) < 0.5
            assert robot.arms[arm].within_limits(res.q)
            ok += 1
    assert ok >= 29


def test_ik_prefers_the_reference_configuration(primary: RobotModel) -> None:
    ik = IKSolver(primary)
    for arm, q, T in _targets(primary, 10, seed=3):
        res = ik.solve(arm, T, q_ref=q + 0.05)
        assert res.success
        assert np.max(np.abs(res.q - q)) < 1e-2, "a nearby reference must yield the nearby solution"


def test_out_of_reach_is_unreachable(robot: RobotModel) -> None:
    res = IKSolver(robot).solve(Arm.LEFT, make_T(np.eye(3), [0.0, 0.0, 2.5]))
    assert not res.success and res.reason == "unreachable"


def test_pose_only_reachable_past_a_limit_is_joint_limit(robot: RobotModel) -> None:
    a = robot.arms[Arm.LEFT]
    # limits narrowed to +-0.3 rad around home; the target needs two joints 0.8 rad past them
    narrow = replace(a, lower=np.maximum(a.home - 0.3, a.lower), upper=np.minimum(a.home + 0.3, a.upper))
    q = a.home.copy()
    q[0] += 0.8
    q[1] -= 0.8
    T = robot.fk(Arm.LEFT, q)
    robot.arms[Arm.LEFT] = narrow
    try:
        res = IKSolver(robot, IKConfig(n_seeds=8)).solve(Arm.LEFT, T)
    finally:
        robot.arms[Arm.LEFT] = a
    assert not res.success and res.reason == "joint-limit"
    assert narrow.within_limits(res.q), "the best attempt stays inside the limits"


@pytest.mark.parametrize("name", ["primary", "humanoid"])
def test_singular_configuration_is_rejected(name: str) -> None:
    robot = RobotModel.from_workcell(name)
    ik = IKSolver(robot)
    a = robot.arms[Arm.LEFT]
    q = np.zeros(a.n)  # straight up: elbow and wrist singular in every IK solution of this pose
    assert ik.manipulability(a, q) < ik.config.min_manipulability
    res = ik.solve(Arm.LEFT, robot.fk(Arm.LEFT, q))
    assert not res.success and res.reason == "singular"


def test_manipulability_threshold_applies_to_any_arm(robot: RobotModel) -> None:
    arm, _, T = _targets(robot, 1, seed=5)[0]
    assert IKSolver(robot).solve(arm, T).success
    res = IKSolver(robot, IKConfig(min_manipulability=10.0, n_seeds=4)).solve(arm, T)
    assert not res.success and res.reason == "singular"


def test_colliding_solution_is_rejected(robot: RobotModel) -> None:
    world = CollisionWorld(robot)
    T = make_T(rot_x(np.pi), [-0.2, 0.0, 0.0])  # TCP at the table top: fingertips in the table
    ik = IKSolver(robot)
    free = ik.solve(Arm.LEFT, T)
    assert free.success, "without the collision filter the pose is reachable"
    res = ik.solve(Arm.LEFT, T, is_free=lambda q: world.is_free({Arm.LEFT: q}))
    assert not res.success and res.reason == "collision"
    assert "table" in {n for pair in world.check({Arm.LEFT: free.q}).pairs for n in pair}
