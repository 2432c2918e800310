"""The demo checked against its workcell's robot before deconstruction: every TCP within
its arm's reach (a pose farther from the arm's base than the arm is long is no pose of this
robot: other units, another workcell or a corrupt file)."""

from __future__ import annotations

import numpy as np

from ..demo import ARMS, Demonstration
from ..errors import InputError


def check_reach(demo: Demonstration, robot) -> None:
    """Raise :class:`InputError` naming ``demo.json`` and ``keyposes[i].<arm>.pose`` when a
    TCP lies farther from its arm's base than the arm's reach (``robot``: a
    :class:`~bidemosyn.robot.model.RobotModel`; the reach is an upper bound by the triangle
    inequality over the model's joints, so a reachable pose always passes)."""
    path = demo.path / "demo.json" if demo.path is not None else None
    for arm in ARMS:
        model = robot.arms[arm]
        base = model.T_world_base[:3, 3]
        for i, k in enumerate(demo.keyposes):
            dist = float(np.linalg.norm(k.arm(arm).position - base))
            if dist > model.reach * (1 + 1e-6):
                raise InputError(
                    f"the TCP is {dist:.3f} m from the {arm.value} arm's base but the arm reaches at most "
                    f"{model.reach:.3f} m (workcell {demo.workcell!r}); expected a pose in metres in the "
                    "workcell's world frame", path, f"keyposes[{i}].{arm.value}.pose")
