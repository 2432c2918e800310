"""The peer's physics: its joint-controlled scene compiled by MuJoCo, objects placed, the arms
driven by its own position actuators at its control period, judged by its own reward.

dm_control 1.0.50's ``Physics`` does not bind MuJoCo 4's model (``flex_vertedge``), so the
peer's ``get_reward(physics)`` gets :class:`RewardPhysics`: the three things it reads
(``data.ncon``, ``data.contact[i].geom1/geom2``, ``model.id2name(id, "geom")``).
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from .peer_import import peer_module
from .tasks import PeerTask

CONTROL_DT = 0.02      # s: gym_aloha.constants.DT (50 Hz)
SETTLE_S = 1.0         # s of physics before a capture: the objects come to rest on the table


class _Model:
    def __init__(self, model: mujoco.MjModel):
        self.ptr = model

    def id2name(self, i: int, kind: str) -> str | None:
        return mujoco.mj_id2name(self.ptr, mujoco.mju_str2Type(kind), int(i))


class RewardPhysics:
    """What ``gym_aloha.tasks.sim``'s ``get_reward`` reads of a dm_control Physics."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData):
        self.model, self.data = _Model(model), data


def gripper_ctrl(closed: float) -> float:
    """Left-finger target (m) of a bidemosyn gripper command (0 open, 1 closed): the peer's
    normalized position (1 open, 0 closed) unnormalized as its ``before_step`` does."""
    c = peer_module("constants")
    return float(c.unnormalize_puppet_gripper_position(1.0 - float(closed)))


class PeerScene:
    """One scene of a peer task: model, data, reward; arms at the peer's start pose."""

    def __init__(self, task: PeerTask):
        c = peer_module("constants")
        self.task = task
        self.model = mujoco.MjModel.from_xml_path(str(c.ASSETS_DIR / task.xml))
        self.data = mujoco.MjData(self.model)
        self.substeps = int(round(CONTROL_DT / self.model.opt.timestep))
        self.reward = task.reward_task()
        self.physics = RewardPhysics(self.model, self.data)
        self.start = np.asarray(c.START_ARM_POSE, float)
        self.reset()

    def reset(self, poses: dict[str, np.ndarray] | None = None) -> None:
        """Arms at the peer's start pose (ctrl too), objects at ``poses`` (name -> pose7)."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:16] = self.start
        self.data.ctrl[:] = self.start
        for name, pose in (poses or {}).items():
            obj = next(o for o in self.task.objects if o.name == name)
            adr = self.model.joint(obj.joint).qposadr[0]
            self.data.qpos[adr:adr + 7] = pose
        mujoco.mj_forward(self.model, self.data)

    def settle(self, seconds: float = SETTLE_S) -> None:
        for _ in range(int(round(seconds / CONTROL_DT))):
            self.step()

    def step(self, left: np.ndarray | None = None, right: np.ndarray | None = None,
             grip: tuple[float, float] | None = None) -> int:
        """One control period with arm joint targets (6,) and finger targets (m); the reward after it."""
        ctrl = self.data.ctrl
        if left is not None:
            ctrl[0:6] = left
        if right is not None:
            ctrl[8:14] = right
        if grip is not None:
            ctrl[6], ctrl[7] = grip[0], -grip[0]
            ctrl[14], ctrl[15] = grip[1], -grip[1]
        mujoco.mj_step(self.model, self.data, nstep=self.substeps)
        return int(self.reward.get_reward(self.physics))

    def joints(self, arm: str) -> np.ndarray:
        i = 0 if arm == "left" else 8
        return self.data.qpos[i:i + 6].copy()

    def object_pose(self, name: str) -> np.ndarray:
        """pose7 of the object's body (world)."""
        obj = next(o for o in self.task.objects if o.name == name)
        b = self.model.body(obj.body).id
        return np.concatenate([self.data.xpos[b], self.data.xquat[b]])

    def object_poses(self) -> dict[str, np.ndarray]:
        return {o.name: self.object_pose(o.name) for o in self.task.objects}


def yawed(pose7: np.ndarray, yaw: float) -> np.ndarray:
    """``pose7`` turned by ``yaw`` (rad) about the world z axis through its position."""
    q = np.zeros(4)
    mujoco.mju_mulQuat(q, np.array([np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)]), np.asarray(pose7[3:], float))
    return np.concatenate([pose7[:3], q])


def info(scene: PeerScene) -> dict[str, Any]:
    return {"task": scene.task.name, "max_reward": int(scene.reward.max_reward)}
