"""Sampled test material for any workcell: task-like TCP poses and named blocked scenes.

Everything is placed relative to the workcell's workspace rectangle (left arm in the x < 0
half, right arm in the other), so the same code serves every platform.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..demo import Arm
from ..errors import UnknownNameError
from ..geometry import make_T, rot_x, rot_y, rot_z
from ..workcell import Workcell
from .obstacles import Obstacle

BLOCKED_SCENES = ("wall", "pillar")
"""``wall``: a low wide box between two grasp-height keyposes (go over it);
``pillar``: a tall narrow column between them (go around it)."""


def half_workspace(workcell: Workcell, arm: Arm) -> tuple[np.ndarray, np.ndarray]:
    """(lo (2,), hi (2,)) x/y bounds of the arm's half of the workspace."""
    c, s = np.asarray(workcell.workspace.center), np.asarray(workcell.workspace.size)
    lo, hi = c - s / 2, c + s / 2
    if arm is Arm.LEFT:
        hi = np.array([c[0], hi[1]])
    else:
        lo = np.array([c[0], lo[1]])
    return lo, hi


def tcp_pose(rng: np.random.Generator, workcell: Workcell, arm: Arm, z=(0.08, 0.3), margin: float = 0.05) -> np.ndarray:
    """A task-like T_world_tcp (4, 4): above the arm's half of the workspace, approach axis
    pointing down within 30 deg, random yaw within 90 deg."""
    lo, hi = half_workspace(workcell, arm)
    xy = rng.uniform(lo + margin, hi - margin)
    p = np.array([xy[0], xy[1], workcell.table_height + rng.uniform(*z)])
    R = rot_z(rng.uniform(-np.pi / 2, np.pi / 2)) @ rot_y(rng.uniform(-np.pi / 6, np.pi / 6)) @ rot_x(np.pi)
    return make_T(R, p)


def tcp_walk(
    rng: np.random.Generator, workcell: Workcell, arm: Arm, k: int, step: float = 0.12, turn: float = np.pi / 6
) -> list[np.ndarray]:
    """``k`` task-like TCP poses (4, 4), each within ``step`` metres and ``turn`` radians of
    yaw of the previous one (keyposes of one demonstration move moderately)."""
    lo, hi = half_workspace(workcell, arm)
    T = tcp_pose(rng, workcell, arm)
    out = [T]
    for _ in range(k - 1):
        p = T[:3, 3] + rng.uniform(-step, step, 3) * np.array([1.0, 1.0, 0.5])
        p[:2] = np.clip(p[:2], lo + 0.05, hi - 0.05)
        p[2] = np.clip(p[2], workcell.table_height + 0.06, workcell.table_height + 0.35)
        T = make_T(rot_z(rng.uniform(-turn, turn)) @ T[:3, :3], p)
        out.append(T)
    return out


class BlockedScene(NamedTuple):
    """Two TCP poses (4, 4) of ``arm`` and an obstacle on the straight way between them."""

    name: str
    arm: Arm
    T_start: np.ndarray
    T_goal: np.ndarray
    obstacle: Obstacle


def blocked_scene(name: str, rng: np.random.Generator, workcell: Workcell, arm: Arm) -> BlockedScene:
    """A randomised instance of the named blocked scene in ``arm``'s half of the workspace."""
    lo, hi = half_workspace(workcell, arm)
    cx = rng.uniform(lo[0] + 0.1, hi[0] - 0.1)
    cy = 0.5 * (lo[1] + hi[1]) + rng.uniform(-0.03, 0.03)
    dy = rng.uniform(0.16, 0.2)
    z0 = workcell.table_height
    down = rot_z(rng.uniform(-0.3, 0.3)) @ rot_x(np.pi)
    T_start = make_T(down, [cx, cy - dy, z0 + 0.1])
    T_goal = make_T(down, [cx, cy + dy, z0 + 0.1])
    if name == "wall":
        half = [0.1, 0.02, rng.uniform(0.09, 0.12)]
    elif name == "pillar":
        half = [0.04, 0.04, rng.uniform(0.3, 0.4)]
    else:
        raise UnknownNameError("blocked scene", name, BLOCKED_SCENES)
    box = Obstacle.box(name, make_T(np.eye(3), [cx, cy, z0 + half[2]]), half)
    return BlockedScene(name, arm, T_start, T_goal, box)

