"""Carried objects of the collision world: their poses follow the gripper, their tilt.

A carried obstacle keeps its free joint; per check its qpos pose is the pose of the TCP's
body times the grasp expressed in that body's frame (one ``mju_mulPose`` after kinematics).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import mujoco
import numpy as np

from ..demo import Arm


class CarryView(NamedTuple):
    """What placing one carried object needs per check: ``arm``; views of the position (3,)
    and quaternion (4,) of its TCP's body in ``data``; the object's pose in that body's frame
    (position (3,), quaternion (4,)); views of the object's qpos position and quaternion."""

    arm: Arm
    p_world_body: np.ndarray
    q_world_body: np.ndarray
    p_body_obj: np.ndarray
    q_body_obj: np.ndarray
    qpos_pos: np.ndarray
    qpos_quat: np.ndarray


def carry_view(m: mujoco.MjModel, d: mujoco.MjData, arm: Arm, tcp_site: int, qpos_adr: int,
               T_tcp_obj: np.ndarray) -> CarryView:
    """The :class:`CarryView` of an object whose free joint starts at ``qpos_adr``, held at
    ``T_tcp_obj`` (4, 4) by ``arm``'s TCP site ``tcp_site`` (the views follow ``d``)."""
    body = int(m.site_bodyid[tcp_site])
    quat_tcp_obj = np.zeros(4)
    mujoco.mju_mat2Quat(quat_tcp_obj, np.ascontiguousarray(T_tcp_obj[:3, :3]).ravel())
    p_body_obj, q_body_obj = np.zeros(3), np.zeros(4)
    mujoco.mju_mulPose(p_body_obj, q_body_obj, m.site_pos[tcp_site], m.site_quat[tcp_site],
                       np.ascontiguousarray(T_tcp_obj[:3, 3]), quat_tcp_obj)
    return CarryView(arm, d.xpos[body], d.xquat[body], p_body_obj, q_body_obj,
                     d.qpos[qpos_adr : qpos_adr + 3], d.qpos[qpos_adr + 3 : qpos_adr + 7])


def place_carried(views: list[CarryView]) -> None:
    """Write each carried object's pose into qpos (after kinematics of the arms)."""
    for _, p_world_body, q_world_body, p_body_obj, q_body_obj, q_pos, q_quat in views:
        mujoco.mju_mulPose(q_pos, q_quat, p_world_body, q_world_body, p_body_obj, q_body_obj)


def up_cos(quat: np.ndarray) -> float:
    """Cosine of the angle between world up and the z axis of the frame with unit
    orientation ``quat`` (4,) (w, x, y, z): the rotation matrix's element (2, 2)."""
    x, y = float(quat[1]), float(quat[2])
    return 1.0 - 2.0 * (x * x + y * y)


def tilt(quat: np.ndarray) -> float:
    """Angle (rad) between world up and the z axis of the frame with orientation ``quat``."""
    return math.acos(max(-1.0, min(1.0, up_cos(quat))))
