"""The ACT scripted policies' keyposes (approach, grasp, lift, meet) as TCP keyposes of the
``aloha`` workcell, for given object poses.

gym-aloha ships no scripted policy; ACT's (``scripted_policy.py``) drives mocap bodies
welded to the gripper links. Its keyposes are re-stated here for the TCP between the finger
pads: each gripper pitched 60 degrees down toward its object (as ACT's ±60 degree pick
quaternions), fingers closing across the object's width, approach 8 cm above the grasp,
close, lift to a meeting point at the table's centre line, then

* ``insertion``: the socket held at (-0.06, 0.5, 0.15) along world x, the peg 3 cm off its
  open end, then pushed 2.5 cm into it (the pin inside starts 2 cm deep) in 5 straight steps;
* ``transfer-cube``: the cube held at (0, 0.5, 0.2) by the right gripper; the left gripper,
  level and closing vertically, comes in from -x and takes the cube's -x edge with its
  fingertips (the pads are 6 cm wide: 3 mm stay between the two grippers' fingers once both
  are closed), closes, the right opens and backs off.

Grasps follow each object's yaw (modulo its symmetry); the meeting poses are fixed in the
world, and each object's pose there is reached through its grasp (``T_obj_tcp``), so a
turned object is straightened in the air as in the demo. Gripper commands are bidemosyn's
(0 open, 1 closed). Times are the ACT schedule's (50 Hz steps / 50), for information only.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ...geometry import T_inv, make_T, pose7_to_T, quat_to_R, rot_z

PITCH = np.deg2rad(60.0)      # grasps: approach tilted this far below the horizontal
APPROACH_DZ = 0.08            # m above the grasp
INSERT_STEPS = 5              # keyposes on the 5.5 cm push: joint-space moves between them stay
                              # within a millimetre of the straight line the peg needs
FINGER_CLEARANCE = 0.010     # m between the table and the open fingers' lowest point at a grasp
FINGER_DROP = 0.0235          # m: the open fingers' lowest point below the TCP at PITCH


class ArmTarget(NamedTuple):
    T_world_tcp: np.ndarray  # (4, 4)
    gripper: int             # 0 open, 1 closed


class ScriptKeypose(NamedTuple):
    t: float
    left: ArmTarget | None   # None: the arm's home pose (resolved by the IK stage)
    right: ArmTarget | None


def grasp_frame(arm: str, yaw: float, pitch: float = PITCH) -> np.ndarray:
    """R_world_tcp (3, 3): z (approach) toward the other arm's side turned by ``yaw`` and
    tilted ``pitch`` down; x (closing) horizontal across it."""
    s = 1.0 if arm == "left" else -1.0
    h = np.array([s * np.cos(yaw), s * np.sin(yaw), 0.0])
    z = np.cos(pitch) * h + np.array([0.0, 0.0, -np.sin(pitch)])
    x = s * np.array([-np.sin(yaw), np.cos(yaw), 0.0])
    return np.column_stack([x, np.cross(z, x), z])


def object_yaw(pose7: np.ndarray, period: float) -> float:
    """Yaw (rad) of an object about world z, reduced to (-period/2, period/2]."""
    R = quat_to_R(pose7[3:])
    yaw = float(np.arctan2(R[1, 0], R[0, 0]))
    return float((yaw + period / 2) % period - period / 2)


def _grasp(arm: str, pose7: np.ndarray, height: float, along: float, period: float) -> np.ndarray:
    """T_world_tcp of a grasp ``along`` metres along the object's x axis from its centre, the
    TCP so high that the fingertips stay above the table (object ``height``)."""
    yaw = object_yaw(pose7, period)
    R_obj = rot_z(yaw)
    p = np.asarray(pose7[:3], float) + R_obj @ np.array([along, 0.0, 0.0])
    p[2] = pose7[2] - height / 2 + FINGER_DROP + FINGER_CLEARANCE
    return make_T(grasp_frame(arm, yaw), p)


def _lifted(T: np.ndarray, dz: float) -> np.ndarray:
    out = T.copy()
    out[2, 3] += dz
    return out


def _between(T0: np.ndarray, T1: np.ndarray, f: float) -> np.ndarray:
    """The pose ``f`` of the way along the straight line from T0 to T1 (same orientation)."""
    out = T0.copy()
    out[:3, 3] = (1 - f) * T0[:3, 3] + f * T1[:3, 3]
    return out


def _carry(T_world_tcp_grasp: np.ndarray, pose7_grasp: np.ndarray, T_world_obj_target: np.ndarray) -> np.ndarray:
    """TCP pose that puts the grasped object at ``T_world_obj_target`` (rigid grasp)."""
    T_obj_tcp = T_inv(pose7_to_T(pose7_grasp)) @ T_world_tcp_grasp
    return T_world_obj_target @ T_obj_tcp


def insertion_keyposes(poses: dict[str, np.ndarray]) -> list[ScriptKeypose]:
    """ACT's InsertionPolicy: left takes the socket, right the peg, they meet, the peg goes in."""
    peg, socket = poses["peg"], poses["socket"]
    gl = _grasp("left", socket, 0.044, -0.03, np.pi)     # the socket's -x half; +x end stays open
    gr = _grasp("right", peg, 0.02, 0.03, np.pi)         # the peg's +x half; -x end goes in
    socket_at = make_T(np.eye(3), [-0.06, 0.5, 0.15])
    peg_pre = make_T(np.eye(3), [-0.06 + 0.06 + 0.03 + 0.06, 0.5, 0.15])
    peg_in = make_T(np.eye(3), [-0.06 + 0.06 - 0.025 + 0.06, 0.5, 0.15])
    L_meet = _carry(gl, socket, socket_at)
    R_pre, R_in = _carry(gr, peg, peg_pre), _carry(gr, peg, peg_in)
    return [
        ScriptKeypose(0.0, None, None),
        ScriptKeypose(2.4, ArmTarget(_lifted(gl, APPROACH_DZ), 0), ArmTarget(_lifted(gr, APPROACH_DZ), 0)),
        ScriptKeypose(3.4, ArmTarget(gl, 0), ArmTarget(gr, 0)),
        ScriptKeypose(4.4, ArmTarget(gl, 1), ArmTarget(gr, 1)),
        ScriptKeypose(5.0, ArmTarget(_lifted(gl, 0.08), 1), ArmTarget(_lifted(gr, 0.08), 1)),
        ScriptKeypose(5.7, ArmTarget(L_meet, 1), ArmTarget(R_pre, 1)),
    ] + [ScriptKeypose(5.7 + 1.1 * f, ArmTarget(L_meet, 1), ArmTarget(_between(R_pre, R_in, f), 1))
         for f in np.arange(1, INSERT_STEPS + 1) / INSERT_STEPS]


def transfer_keyposes(poses: dict[str, np.ndarray]) -> list[ScriptKeypose]:
    """ACT's PickAndTransferPolicy: right picks the cube, lifts it to the middle, left takes it."""
    box = poses["box"]
    gr = _grasp("right", box, 0.04, 0.0, np.pi / 2)
    box_at = make_T(np.eye(3), [0.0, 0.5, 0.2])
    R_meet = _carry(gr, box, box_at)
    R_level = np.column_stack([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])  # z +x, fingers close vertically
    L_take = make_T(R_level, box_at[:3, 3] + [-0.0425, 0.0, 0.0])
    L_pre = make_T(R_level, box_at[:3, 3] + [-0.12, 0.0, 0.0])
    R_away = _lifted(R_meet, 0.0)
    R_away[0, 3] += 0.1
    R_away[2, 3] += 0.05
    return [
        ScriptKeypose(0.0, None, None),
        ScriptKeypose(1.8, None, ArmTarget(_lifted(gr, APPROACH_DZ), 0)),
        ScriptKeypose(2.6, None, ArmTarget(gr, 0)),
        ScriptKeypose(3.4, None, ArmTarget(gr, 1)),
        ScriptKeypose(4.0, None, ArmTarget(_lifted(gr, 0.08), 1)),
        ScriptKeypose(4.4, ArmTarget(L_pre, 0), ArmTarget(R_meet, 1)),
        ScriptKeypose(5.2, ArmTarget(L_take, 0), ArmTarget(R_meet, 1)),
        ScriptKeypose(6.2, ArmTarget(L_take, 1), ArmTarget(R_meet, 1)),
        ScriptKeypose(6.8, ArmTarget(L_take, 1), ArmTarget(R_meet, 0)),
        ScriptKeypose(7.2, ArmTarget(L_pre, 1), ArmTarget(R_away, 0)),
    ]


SCRIPTS = {"insertion": insertion_keyposes, "transfer-cube": transfer_keyposes}


def script_keyposes(task: str, poses: dict[str, np.ndarray]) -> list[ScriptKeypose]:
    """The scripted keyposes of ``task`` for objects at ``poses`` (name -> settled pose7)."""
    return SCRIPTS[task](poses)
