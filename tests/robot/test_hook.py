"""The CollisionFree hook of the deconstruction."""

from __future__ import annotations

import numpy as np

from bidemosyn.demo import Arm, ArmState
from bidemosyn.geometry import make_T, rot_x
from bidemosyn.robot import Obstacle, RobotModel, make_collision_free_hook


def _state(p, gripper: int = 0) -> ArmState:
    return ArmState(make_T(rot_x(np.pi), p), gripper)


def test_hook_accepts_free_motion_and_rejects_blocked_or_unreachable(primary: RobotModel) -> None:
    wall = Obstacle.box("wall", make_T(np.eye(3), [-0.2, 0.0, 0.1]), [0.1, 0.02, 0.1])
    plain = make_collision_free_hook(primary)
    walled = make_collision_free_hook(primary, obstacles=[wall])
    path = [_state([-0.2, -0.15, 0.08]), _state([-0.2, 0.0, 0.12]), _state([-0.2, 0.15, 0.08])]
    assert plain(Arm.LEFT, path)
    assert not walled(Arm.LEFT, path), "the middle state sits inside the wall"
    assert not walled(Arm.LEFT, [path[0], path[2]]), "the direct motion crosses the wall"
    assert not plain(Arm.LEFT, [path[0], _state([-0.2, 0.0, 3.0])]), "unreachable state"
    assert plain(Arm.LEFT, [])


def test_hook_ignores_the_other_arm(primary: RobotModel) -> None:
    hook = make_collision_free_hook(primary)
    # the right arm at home stands where nothing of the left arm goes; both arms hooks work
    assert hook(Arm.RIGHT, [_state([0.2, -0.1, 0.1]), _state([0.2, 0.1, 0.1])])


def test_hook_from_a_workcell_name() -> None:
    hook = make_collision_free_hook("humanoid")
    assert hook(Arm.LEFT, [_state([-0.2, -0.1, 0.15]), _state([-0.15, 0.0, 0.2])])
