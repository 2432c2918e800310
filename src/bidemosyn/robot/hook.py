"""The ``CollisionFree`` hook of the deconstruction (Eq. 6) backed by IK and collision checks."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ..demo import Arm, ArmState
from ..workcell import Workcell
from .collision import CollisionWorld
from .ik import IKConfig, IKSolver
from .model import RobotModel
from .obstacles import Obstacle
from .path import check_resolution, first_invalid, interpolate

CollisionFreeHook = Callable[[Arm, Sequence[ArmState]], bool]


def make_collision_free_hook(
    workcell: Workcell | str | RobotModel,
    obstacles: Sequence[Obstacle] = (),
    resolution: float | None = None,
    ik: IKConfig = IKConfig(),
) -> CollisionFreeHook:
    """A callable ``collision_free(arm, states) -> bool`` for the deconstruction.

    It solves collision-aware IK for every state (each seeded from the previous solution,
    or from the state's recorded joints), then checks the straight joint-space motion from
    the first to the last state, the motion a merged primitive would make, at
    ``resolution`` (rad; default the robot's :func:`~bidemosyn.robot.path.check_resolution`).
    The other arm is not part of the check (the hook does not know where it is); table,
    scene ``obstacles`` and self-collision are. Unreachable states make the motion
    infeasible (False).
    """
    robot = workcell if isinstance(workcell, RobotModel) else RobotModel.from_workcell(workcell)
    resolution = check_resolution(robot) if resolution is None else resolution
    worlds = {}
    for arm in robot.arms:
        ignore = f"{arm.other.value}_arm"  # every contact of the other arm is allowed
        allow = [(ignore, f"{arm.value}_arm"), (ignore, "table")] + [(ignore, o.name) for o in obstacles]
        worlds[arm] = CollisionWorld(robot, list(obstacles), allow=allow)
    solver = IKSolver(robot, ik)

    def collision_free(arm: Arm, states: Sequence[ArmState]) -> bool:
        arm = Arm(arm)
        a = robot.arms[arm]
        if not states:
            return True
        world = worlds[arm]
        world.set_gripper(arm, float(states[0].gripper))

        def free(q: np.ndarray) -> bool:
            return world.is_free({arm: q})

        qs: list[np.ndarray] = []
        q_ref = a.home
        for s in states:
            seed = s.joints if s.joints is not None and len(s.joints) == a.n else q_ref
            res = solver.solve(arm, s.T_world_tcp, q_ref=seed, is_free=free)
            if not res.success:  # unreachable, past the limits, singular, or colliding
                return False
            qs.append(res.q)
            q_ref = res.q
        return first_invalid(interpolate(qs[0], qs[-1], resolution), free) < 0

    return collision_free
