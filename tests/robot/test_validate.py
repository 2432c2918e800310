"""Path validation at a fixed resolution and RRT-Connect around blocked segments."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.demo import Arm
from bidemosyn.robot import CollisionWorld, IKSolver, PlannerConfig, RobotModel, TrajectoryValidator, interpolate
from bidemosyn.robot.path import check_order, first_invalid
from bidemosyn.robot.scenes import blocked_scene


def test_interpolation_respects_the_resolution() -> None:
    qa, qb = np.zeros(3), np.array([0.5, -0.1, 0.0])
    states = interpolate(qa, qb, np.radians(2))
    assert np.allclose(states[0], qa) and np.allclose(states[-1], qb)
    assert np.max(np.abs(np.diff(states, axis=0))) <= np.radians(2) + 1e-12
    assert len(states) == int(np.ceil(0.5 / np.radians(2))) + 1
    order = check_order(17)
    assert sorted(order.tolist()) == list(range(17)) and order[:3].tolist() == [0, 16, 8]


def test_first_invalid_finds_the_bad_state() -> None:
    states = np.linspace(0, 1, 50)[:, None]
    assert first_invalid(states, lambda x: x[0] < 2) == -1
    i = first_invalid(states, lambda x: not 0.3 < x[0] < 0.35)
    assert 0.3 < states[i, 0] < 0.35


def _blocked(robot: RobotModel, name: str, arm: Arm, seed: int):
    rng = np.random.default_rng(seed)
    ik = IKSolver(robot)
    for _ in range(20):
        scene = blocked_scene(name, rng, robot.workcell, arm)
        world = CollisionWorld(robot, [scene.obstacle])
        free = lambda q: world.is_free({arm: q})  # noqa: E731
        s = ik.solve(arm, scene.T_start, is_free=free)
        g = ik.solve(arm, scene.T_goal, q_ref=s.q, is_free=free)
        v = TrajectoryValidator(world, PlannerConfig(timeout=2.0))
        x0, x1 = v.space.join({arm: s.q}), v.space.join({arm: g.q})
        if s.success and g.success and not TrajectoryValidator(world, replan=False).segment(x0, x1).free:
            return v, x0, x1
    pytest.skip("no blocked instance found")


@pytest.mark.parametrize("name", ["wall", "pillar"])
def test_planning_around_an_obstacle(robot: RobotModel, name: str) -> None:
    v, x0, x1 = _blocked(robot, name, Arm.LEFT if name == "wall" else Arm.RIGHT, seed=1)
    straight = TrajectoryValidator(v.world, replan=False).validate(np.stack([x0, x1]))
    assert not straight.success and straight.reason == "collision" and straight.failed_segment == 0
    assert any(name in pair for pair in straight.segments[0].pairs)
    res = v.validate(np.stack([x0, x1]))
    assert res.success and res.segments[0].planned, res.reason
    assert np.allclose(res.path[0], x0) and np.allclose(res.path[-1], x1)
    dense = np.concatenate([interpolate(a, b, np.radians(1)) for a, b in zip(res.path[:-1], res.path[1:])])
    assert all(v.valid(x) for x in dense), "every state of the planned path must be collision-free"


def test_free_trajectory_validates_straight(primary: RobotModel) -> None:
    world = CollisionWorld(primary)
    ik = IKSolver(primary)
    from bidemosyn.geometry import make_T, rot_x

    wps, prev = [], {a: primary.home(a) for a in (Arm.LEFT, Arm.RIGHT)}
    for y in (-0.1, 0.0, 0.1, 0.15):
        q = {}
        for arm, x in ((Arm.LEFT, -0.2), (Arm.RIGHT, 0.2)):
            q[arm] = ik.solve(arm, make_T(rot_x(np.pi), [x, y, 0.2]), q_ref=prev[arm]).q
        wps.append(np.concatenate([q[Arm.LEFT], q[Arm.RIGHT]]))
        prev = q
    res = TrajectoryValidator(world).validate(np.stack(wps))
    assert res.success and not any(s.planned for s in res.segments)
    assert len(res.path) == 4


def test_keypose_in_collision_is_reported(primary: RobotModel) -> None:
    world = CollisionWorld(primary)
    v = TrajectoryValidator(world)
    from bidemosyn.geometry import make_T, rot_x

    bad = IKSolver(primary).solve(Arm.LEFT, make_T(rot_x(np.pi), [-0.2, 0, -0.03])).q
    res = v.validate(np.stack([v.space.home(), v.space.join({Arm.LEFT: bad})]))
    assert not res.success and res.reason == "keypose-collision"
    with pytest.raises(ValueError, match=r"\(K, 12\)"):
        v.validate(np.zeros((3, 5)))


def test_planning_detours_through_dimensions_that_start_and_goal_share():
    """The wall blocks every path that keeps y at 0: the detour must move y too."""
    from bidemosyn.robot import PlannerConfig, plan

    lo, hi = -np.ones(2) * 3, np.ones(2) * 3

    def valid(x):
        return not (abs(x[0]) < 0.5 and abs(x[1]) < 1)

    res = plan(np.array([-1.0, 0.0]), np.array([1.0, 0.0]), lo, hi, valid, PlannerConfig(timeout=2.0, max_checks=20000))
    assert res.success and np.max(np.abs(res.path[:, 1])) >= 1.0
    frozen = plan(np.array([-1.0, 0.0, 0.5]), np.array([1.0, 0.0, 0.5]), -np.ones(3) * 3, np.ones(3) * 3,
                  lambda x: valid(x) and x[2] == 0.5, PlannerConfig(max_checks=20000), groups=[slice(0, 2), slice(2, 3)])
    assert frozen.success and np.all(frozen.path[:, 2] == 0.5)  # a still group stays still
