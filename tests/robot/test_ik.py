"""IK round trips and rejection reasons on all three platforms."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from bidemosyn.demo import ARMS, Arm
from bidemosyn.geometry import make_T, rot_x
from bidemosyn.robot import CollisionWorld, IKConfig, IKSolver, RobotModel
from tests.factories import scaled_robot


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
    assert ik.singular_value(a, q) < ik.min_singular_value
    res = ik.solve(Arm.LEFT, robot.fk(Arm.LEFT, q))
    assert not res.success and res.reason == "singular"
    assert res.singular_value < res.threshold == robot.workcell.validation.min_singular_value
    assert "min_singular_value" in res.detail


def test_singularity_threshold_applies_to_any_arm(robot: RobotModel) -> None:
    arm, _, T = _targets(robot, 1, seed=5)[0]
    assert IKSolver(robot).solve(arm, T).success
    res = IKSolver(robot, IKConfig(min_singular_value=10.0, n_seeds=4)).solve(arm, T)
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


@pytest.mark.parametrize("name", ["primary", "panda"])
def test_singular_value_is_invariant_to_scaling_the_robot(name: str, robot_of) -> None:
    """The singularity measure of a pose is the same for the robot and for a copy scaled to
    half its size (Yoshikawa's sqrt(det J J^T), the old measure, shrinks by s^3), and the
    reach it divides by scales with the robot."""
    robot = robot_of(name)
    small = scaled_robot(robot, 0.5)
    a, b = robot.arms[Arm.LEFT], small.arms[Arm.LEFT]
    assert b.reach == pytest.approx(0.5 * a.reach, rel=1e-6)
    ik, ik_small = IKSolver(robot), IKSolver(small)
    rng = np.random.default_rng(1)
    for _ in range(20):
        q = a.random_q(rng)
        assert ik_small.singular_value(b, q) == pytest.approx(ik.singular_value(a, q), rel=1e-6, abs=1e-9)
        assert ik_small.manipulability(b, q) == pytest.approx(0.125 * ik.manipulability(a, q), rel=1e-6, abs=1e-12)


def test_the_same_pose_of_a_scaled_arm_is_judged_alike(primary: RobotModel) -> None:
    """A pose just inside the threshold stays inside on the robot scaled to 0.6 (an ALOHA-sized
    arm), where the old absolute threshold (1e-3 m^3) would call it singular."""
    small = scaled_robot(primary, 0.6)
    ik, ik_small = IKSolver(primary), IKSolver(small)
    a = primary.arms[Arm.LEFT]
    q = a.home.copy()
    q[4] = 0.12  # the wrist near its singularity (joint 5 at 0)
    sv = ik.singular_value(a, q)
    assert sv > ik.min_singular_value
    T = small.fk(Arm.LEFT, q)
    res = ik_small.solve(Arm.LEFT, T, q_ref=q)
    assert res.success and ik_small.singular_value(small.arms[Arm.LEFT], res.q) == pytest.approx(sv, rel=1e-3)
    assert ik_small.manipulability(small.arms[Arm.LEFT], res.q) < 1e-3 < ik.manipulability(a, q)


@pytest.mark.parametrize("threshold", [0.005, 0.05])
def test_the_cholesky_singularity_test_decides_as_the_svd(robot: RobotModel, threshold: float) -> None:
    """``_singular_below`` answers None only where the SVD's smallest singular value is at
    least the threshold, and otherwise returns that value itself, near singular poses too."""
    import mujoco

    ik = IKSolver(robot, IKConfig(min_singular_value=threshold))
    rng = np.random.default_rng(7)
    proved = 0
    for i in range(400):
        arm = ARMS[i % 2]
        a = robot.arms[arm]
        q = a.random_q(rng)
        if i % 3 == 0:
            q[rng.integers(a.n)] = 0.0  # an elbow or wrist straight: singular or nearly
        sv = ik.singular_value(a, q)
        ik.data.qpos[a.qpos_adr] = q
        mujoco.mj_kinematics(ik.model, ik.data)
        got = ik._singular_below(a)
        if got is None:
            assert sv >= threshold
            proved += 1
        else:
            assert got == sv
    assert proved > 0
