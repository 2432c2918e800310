"""Proprioception and action vectors of appendix C, in the world frame.

Per arm (``A`` in left, right):

- proprioception, 13-D: TCP position (3), the first two columns of the TCP rotation (6),
  the gravity direction expressed in the TCP frame (3), and the gripper opening (1),
  normalised to [0, 1] where 1 means fully open.
- action, 7-D, the step from keypose k-1 to keypose k: position offset ``p_k - p_{k-1}``
  (3, metres, world frame), rotation ``axis_angle(R_k R_{k-1}^T)`` (3, radians, world frame,
  left-multiplied), and the binary gripper command of keypose k (1).

Bimanual vectors concatenate left then right: state (26,), action (14,).

For an episode of K keyposes and a start state S (the robot as it stood when the scene
was captured; the first keypose when none is given) both sequences have K rows: state row k
is the state *before* action k (row 0 = S, row k = keypose k-1) and action row k is the step
into keypose k (row 0 = from S into keypose 0). A policy therefore sees only the start state
and the point cloud, and :func:`integrate_actions` from S inverts :func:`keypose_actions`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..demo import ARMS, ArmState, Keypose
from ..geometry import R_to_6d, R_to_axis_angle, axis_angle_to_R, make_T, orthonormalize, sixd_to_R

PROPRIO_DIM = 13
ACTION_DIM = 7
STATE_DIM = 2 * PROPRIO_DIM
BIMANUAL_ACTION_DIM = 2 * ACTION_DIM
GRAVITY_WORLD = np.array([0.0, 0.0, -1.0])


def arm_proprio(T_world_tcp: np.ndarray, opening: float) -> np.ndarray:
    """13-D proprioception of one arm; ``opening`` in [0, 1], 1 = fully open."""
    R = T_world_tcp[:3, :3]
    return np.concatenate([T_world_tcp[:3, 3], R_to_6d(R), R.T @ GRAVITY_WORLD, [opening]])


def keypose_state(kp: Keypose, openings: tuple[float, float] | None = None) -> np.ndarray:
    """26-D bimanual state of a keypose.

    ``openings`` gives the measured (left, right) openings; without it an open command maps
    to 1.0 and a closed one to 0.0.
    """
    if openings is None:
        openings = tuple(1.0 - float(kp.arm(a).gripper) for a in ARMS)  # type: ignore[assignment]
    return np.concatenate([arm_proprio(kp.arm(a).T_world_tcp, openings[i]) for i, a in enumerate(ARMS)])


def arm_action(prev: np.ndarray, cur: np.ndarray, gripper: int) -> np.ndarray:
    """7-D action taking TCP pose ``prev`` (4, 4) to ``cur`` (4, 4)."""
    dp = cur[:3, 3] - prev[:3, 3]
    w = R_to_axis_angle(cur[:3, :3] @ prev[:3, :3].T)
    return np.concatenate([dp, w, [float(gripper)]])


def keypose_actions(keyposes: Sequence[Keypose], start: Keypose | None = None) -> np.ndarray:
    """(K, 14) actions of a keypose sequence from ``start`` (default: the first keypose)."""
    rows = []
    for k, kp in enumerate(keyposes):
        prev = keyposes[k - 1] if k > 0 else (start if start is not None else kp)
        rows.append(
            np.concatenate([arm_action(prev.arm(a).T_world_tcp, kp.arm(a).T_world_tcp, kp.arm(a).gripper) for a in ARMS])
        )
    return np.asarray(rows)


def keypose_states(keyposes: Sequence[Keypose], start: Keypose | None = None) -> np.ndarray:
    """(K, 26) states before each action: ``start`` (default: the first keypose), then
    keyposes 0..K-2."""
    before = [start if start is not None else keyposes[0], *keyposes[:-1]]
    return np.stack([keypose_state(kp) for kp in before])


def integrate_actions(start: Keypose, actions: np.ndarray) -> list[Keypose]:
    """Keyposes reached by applying (K, 14) actions from ``start``; gripper > 0.5 = closed.

    Keypose times are the row indices (seconds are not predicted).
    """
    actions = np.asarray(actions, float)
    poses = {a: start.arm(a).T_world_tcp.copy() for a in ARMS}
    out = []
    for k, row in enumerate(actions):
        states = {}
        for i, a in enumerate(ARMS):
            act = row[i * ACTION_DIM : (i + 1) * ACTION_DIM]
            T = poses[a]
            R = orthonormalize(axis_angle_to_R(act[3:6]) @ T[:3, :3])
            poses[a] = make_T(R, T[:3, 3] + act[:3])
            states[a] = ArmState(poses[a].copy(), int(act[6] > 0.5))
        out.append(Keypose(float(k), states[ARMS[0]], states[ARMS[1]]))
    return out


def proprio_to_pose(proprio: np.ndarray) -> np.ndarray:
    """TCP pose (4, 4) from a 13-D proprioception vector (rotation re-orthonormalised)."""
    return make_T(sixd_to_R(proprio[3:9]), proprio[:3])
