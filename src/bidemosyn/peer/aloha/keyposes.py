"""Scripted TCP keyposes -> bidemosyn keyposes with joints, through the ``aloha`` workcell's IK
(each keypose nearest the previous one's joints; an arm given as None stays where it was)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ...demo import ArmState, Keypose
from ...errors import BiDemoSynError
from ...robot.ik import IKConfig, IKSolver
from ...robot.model import RobotModel
from .scripted import ScriptKeypose

WORKCELL = "aloha"
# the scripted grasps are 60 degrees pitched, where the ViperX's manipulability is ~4e-3:
# the oracle accepts any converged solution (the synthesis keeps its own thresholds)
IK_CONFIG = IKConfig(min_singular_value=0.0, n_seeds=40)


class ScriptIKError(BiDemoSynError):
    """A scripted keypose has no IK solution (the scene is out of the arms' reach)."""


class KeyposeSolver:
    """The ``aloha`` robot model and an IK solver, built once."""

    def __init__(self, robot: RobotModel | None = None):
        self.robot = robot or RobotModel.from_workcell(WORKCELL)
        self.ik = IKSolver(self.robot, IK_CONFIG)

    def solve(self, script: Sequence[ScriptKeypose], start: dict[str, np.ndarray] | None = None) -> list[Keypose]:
        """Keyposes with TCP poses and joints; ``start`` (arm -> joints) is keypose 0's
        configuration for arms given as None (default: home)."""
        q = {arm: np.asarray((start or {}).get(arm, self.robot.home(arm)), float) for arm in ("left", "right")}
        grip = {"left": 0, "right": 0}
        out = []
        for k, kp in enumerate(script):
            states = {}
            for arm in ("left", "right"):
                target = getattr(kp, arm)
                if target is not None:
                    res = self.ik.solve(arm, target.T_world_tcp, q_ref=q[arm])
                    if not res.success:
                        raise ScriptIKError(f"keypose {k}: no IK for the {arm} arm ({res.reason})")
                    q[arm], grip[arm] = res.q, int(target.gripper)
                states[arm] = ArmState(self.robot.fk(arm, q[arm]), grip[arm], q[arm].copy())
            out.append(Keypose(float(kp.t), states["left"], states["right"]))
        return out


def joint_waypoints(keyposes: Sequence[Keypose]) -> tuple[np.ndarray, np.ndarray]:
    """(K, 12) joints (left then right) and (K, 2) gripper commands of keyposes with joints."""
    q = np.array([np.concatenate([kp.left.joints, kp.right.joints]) for kp in keyposes], float)
    g = np.array([[kp.left.gripper, kp.right.gripper] for kp in keyposes], float)
    return q, g
