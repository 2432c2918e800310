"""The arms' joint servos in the twin for a robot that the twin did not design.

A robot file written for another simulator states its own actuator gains, chosen for that
simulator (ALOHA's wrists: kp 10-50 N m/rad, with 30 N m of joint friction standing in for
damping), and a URDF states none (:mod:`bidemosyn.robot.loading` adds a default). A real
arm's position servos hold their joint firmly, so the twin gives every arm joint of such a
workcell a position servo whose stiffness is derived from the model and :class:`ServoConfig`:

* **stiffness**: ``kp_j = tcp_stiffness * r_j**2 + tcp_rot_stiffness`` (N m/rad), at least
  the file's own, where ``r_j`` (m) bounds joint ``j``'s lever arm to the TCP in every pose:
  the length of the chain from its axis through the later joints to the TCP, at home;
* **inertia**: the joint's armature (the servo's reflected rotor inertia) is raised where
  the explicit spring would be stiff for the time step: to ``kp_j * dt**2 / omega_dt**2``;
* **damping**: ``kv_j = 2 damping_ratio sqrt(kp_j M_jj)`` with the joint-space inertia
  ``M_jj`` at home (armature included);
* **friction**: the joint's dry friction (``frictionloss``) is dropped: a servo's position
  loop holds its target against it, which a pure spring would leave ``frictionloss / kp``
  off (ALOHA's wrists: 38 mrad, 5 mm at the TCP).

The twin's own platforms (``twin/assets``, written by :mod:`.workcells`) keep the servos
their generator states.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from ..workcell import Workcell, builtin_workcells


@dataclass(frozen=True)
class ServoConfig:
    """How firmly a generated servo holds its joint."""

    tcp_stiffness: float = 20000.0
    """N/m: the translational stiffness at the TCP that each joint alone gives at least
    (20 N at the TCP moves it by at most 1 mm per joint)."""
    tcp_rot_stiffness: float = 200.0
    """N m/rad: the rotational stiffness at the TCP that each joint alone gives at least
    (1 N m turns the hand by at most 5 mrad per joint)."""
    omega_dt: float = 0.3
    """rad per time step: the servo's undamped natural frequency times the time step at
    most (the armature is raised to keep it there; explicit springs go unstable near 2)."""
    damping_ratio: float = 1.0
    """1: critically damped at home."""


def uses_generated_servos(workcell: Workcell) -> bool:
    """True for every workcell but the twin's own platforms (``twin/assets``)."""
    own = {p.resolve() for p in builtin_workcells().values()}
    return workcell.path.resolve() not in own


def lever_arms(model: Any, data: Any, dofs: np.ndarray, tcp_site: int) -> np.ndarray:
    """(J,) m: for each of an arm's joints (``dofs``, base to tip, kinematics of ``data``
    computed), the length of the chain from the joint's axis through the later joints'
    anchors to the TCP: a bound on the joint's lever arm to the TCP in any pose."""
    anchors = [data.xanchor[model.dof_jntid[d]] for d in dofs] + [data.site_xpos[tcp_site]]
    out = np.zeros(len(dofs))
    for k, dof in enumerate(dofs):
        axis = data.xaxis[model.dof_jntid[dof]]
        v = anchors[k + 1] - anchors[k]
        length = float(np.linalg.norm(v - axis * (v @ axis)))  # off the axis to the next anchor
        length += sum(float(np.linalg.norm(anchors[i + 1] - anchors[i])) for i in range(k + 1, len(dofs)))
        out[k] = length
    return out


def set_arm_servos(model: Any, workcell: Workcell, arms: dict[str, Any], config: ServoConfig | None = None) -> None:
    """Give the arm joints' position actuators of compiled ``model`` the servo of
    :class:`ServoConfig` (in place; ``arms``: :class:`~.scene_model.ArmIndex` per arm).
    Call before the arms move: the model's constants are recomputed."""
    cfg = config or ServoConfig()
    data = mujoco.MjData(model)
    for side, idx in arms.items():
        data.qpos[idx.qadr] = workcell.arms[side].home
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    dt = float(model.opt.timestep)
    for idx in arms.values():
        r = lever_arms(model, data, idx.dadr, idx.tcp_site)
        for act, dof, r_j in zip(idx.actuators, idx.dadr, r):
            if model.actuator_biastype[act] != mujoco.mjtBias.mjBIAS_AFFINE:
                continue  # not a position servo
            kp = max(float(model.actuator_gainprm[act, 0]), cfg.tcp_stiffness * r_j**2 + cfg.tcp_rot_stiffness)
            model.actuator_gainprm[act, 0] = kp
            model.actuator_biasprm[act, 1] = -kp
            model.actuator_forcelimited[act] = 0
            model.dof_armature[dof] = max(float(model.dof_armature[dof]), kp * dt**2 / cfg.omega_dt**2)
            model.dof_frictionloss[dof] = 0.0
    mujoco.mj_setConst(model, data)
    for side, idx in arms.items():
        data.qpos[idx.qadr] = workcell.arms[side].home
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    mujoco.mj_crb(model, data)
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M)
    for idx in arms.values():
        for act, dof in zip(idx.actuators, idx.dadr):
            if model.actuator_biastype[act] != mujoco.mjtBias.mjBIAS_AFFINE:
                continue
            kp = float(model.actuator_gainprm[act, 0])
            model.actuator_biasprm[act, 2] = -2.0 * cfg.damping_ratio * np.sqrt(kp * M[dof, dof])
