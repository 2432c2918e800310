"""Small helpers for writing scripted demos: gripper frames and keypose builders.

TCP frames: z is the approach direction (out of the flange), the fingers close along x.
``down(arm, p, yaw)`` is a top-down grasp whose fingers close across an object lying at
``yaw``; each arm uses the wrist roll nearest its home pose.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...demo import ArmState, Keypose
from ...geometry import make_T, rot_x, rot_y, rot_z
from .base import Anchor

# x_tcp, y_tcp, z_tcp as columns; fingers close along world y for yaw 0
_DOWN = {
    "left": np.column_stack([[0, -1, 0], [-1, 0, 0], [0, 0, -1]]).astype(float),
    "right": np.column_stack([[0, 1, 0], [1, 0, 0], [0, 0, -1]]).astype(float),
}
WORLD = Anchor("world")


def down(arm: str, p: np.ndarray, yaw: float = 0.0) -> np.ndarray:
    """Top-down TCP pose (4, 4) at ``p`` (3,), fingers closing across world y rotated by ``yaw``."""
    return make_T(rot_z(yaw) @ _DOWN[arm], p)


def side(arm: str, p: np.ndarray, toward: float, tilt: float = 0.0) -> np.ndarray:
    """Horizontal TCP pose (4, 4) at ``p`` approaching along world yaw ``toward`` (rad),
    fingers closing horizontally; ``tilt`` then rolls the tool about world x by that angle."""
    z = np.array([np.cos(toward), np.sin(toward), 0.0])
    x = np.array([-np.sin(toward), np.cos(toward), 0.0]) * (1 if arm == "left" else -1)
    y = np.cross(z, x)
    return make_T(rot_x(tilt) @ np.column_stack([x, y, z]), p)


def approach_y(scene: Any, arm: str) -> float:
    """+1 or -1: the world-y direction in which ``arm``'s horizontal side pinches approach.

    The scripts approach along +y, from the camera side, which suits arms on the table's
    short edges (the primary platform). An arm whose base stands behind the workspace's far
    edge (the humanoid's torso) approaches along -y instead, from its own side: reaching
    round to the camera side would lay its forearm on the table."""
    ws = scene.workcell.workspace
    base_y = scene.body_pose(scene.workcell.arms[arm].base_body)[1, 3]
    return -1.0 if base_y > ws.center[1] + ws.size[1] / 2 else 1.0


def task_origin(scene: Any) -> np.ndarray:
    """(3,) The point every script's fixed places are given from: the workspace centre on the
    table top (world). It is the world origin on the twin's platforms (primary, humanoid),
    so their scripts are unchanged; on another workcell the places move with its workspace."""
    wc = scene.workcell
    return np.array([wc.workspace.center[0], wc.workspace.center[1], wc.table_height], float)


def at(scene: Any, p: np.ndarray) -> np.ndarray:
    """A script's fixed place ``p`` ((2,) x/y or (3,) x/y/z, relative to :func:`task_origin`)
    in the world frame."""
    p = np.asarray(p, float)
    return task_origin(scene)[: p.size] + p


def kp(t: float, left: np.ndarray, lg: int, right: np.ndarray, rg: int) -> Keypose:
    return Keypose(float(t), ArmState(left, int(lg)), ArmState(right, int(rg)))


def lifted(T: np.ndarray, dz: float) -> np.ndarray:
    """``T`` moved up by ``dz`` metres in the world frame."""
    out = T.copy()
    out[2, 3] += dz
    return out


def backed(T: np.ndarray, d: float) -> np.ndarray:
    """``T`` moved ``d`` metres back along its own approach axis (TCP z)."""
    out = T.copy()
    out[:3, 3] -= d * T[:3, 2]
    return out


def shifted(T: np.ndarray, d: np.ndarray) -> np.ndarray:
    out = T.copy()
    out[:3, 3] += np.asarray(d, float)
    return out


__all__ = ["WORLD", "approach_y", "at", "task_origin", "backed", "down", "side", "kp", "lifted", "shifted", "rot_x", "rot_y", "rot_z"]
