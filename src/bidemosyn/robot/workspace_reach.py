"""Which part of the workcell's workspace each arm reaches top-down (``robot check``).

The twin places task objects anywhere in ``workspace`` and a user re-places them anywhere
there, so both arms must reach all of it with the TCP pointing down (docs/robots.md). A
grid point of the workspace counts as reached by an arm when, at every TCP height of
:attr:`ReachConfig.heights_m` above the table top, some yaw of :attr:`ReachConfig.yaws_deg`
has a collision-free IK solution within the joint limits. A workspace larger than the arms'
reach shows up here as a share below 1 and the box of the missed points, before any demo
fails on it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ..demo import ARMS, Arm
from ..errors import ConfigError
from .collision import CollisionWorld
from .ik import IKConfig, IKSolver
from .model import RobotModel


@dataclass(frozen=True)
class ReachConfig:
    """The probe of :func:`workspace_reach`."""

    spacing_m: float = field(default=0.05, metadata={"help": "Grid spacing of the probed workspace points (m)."})
    heights_m: tuple[float, ...] = field(
        default=(0.05, 0.15),
        metadata={"help": "TCP heights above the table top (m) every point must be reached at: a grasp near the "
                          "table top and a lift of 0.1 m."})
    yaws_deg: tuple[float, ...] = field(
        default=(0.0, 45.0, 90.0, 135.0),
        metadata={"help": "Yaws of the down-pointing TCP about the world z axis (deg); any one of them will do."})
    ik_seeds: int = field(
        default=20, metadata={"help": "IK seeds per pose (the last reached pose's joints first, then home and random ones)."})

    def __post_init__(self) -> None:
        if not self.spacing_m > 0:
            raise ConfigError(f"ReachConfig.spacing_m must be > 0 m, got {self.spacing_m}", "spacing_m")
        if self.ik_seeds < 1:
            raise ConfigError(f"ReachConfig.ik_seeds must be at least 1, got {self.ik_seeds}", "ik_seeds")
        if not self.heights_m or not self.yaws_deg:
            raise ConfigError("ReachConfig.heights_m and ReachConfig.yaws_deg need at least one value each", "heights_m")


class ArmReach(NamedTuple):
    """One arm's top-down reach of its own half of the workspace (the side of the workspace
    centre, in x, where its base stands, the centre line included): where the twin's
    two-object tasks put the object this arm grasps first.

    Attributes:
        own_half_share: reached points / probed points.
        points_xy: (M, 2) the probed grid points of the half (world x, y; m).
        reached: (M,) bool, True where the arm reaches the point.
    """

    own_half_share: float
    points_xy: np.ndarray
    reached: np.ndarray

    def missed_box(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(min (2,), max (2,)) world x/y corners of the missed points; None when none is missed."""
        missed = self.points_xy[~self.reached]
        return (missed.min(axis=0), missed.max(axis=0)) if len(missed) else None


class WorkspaceReach(NamedTuple):
    """Both arms' reach: ``arms`` (:class:`ArmReach` per arm) and ``either_share``, the share
    of the whole workspace grid that some arm reaches (a single-object task's object can be
    anywhere)."""

    arms: dict[Arm, ArmReach]
    either_share: float

    def summary(self) -> dict[str, float]:
        """The shares as ``robot check --json`` prints them: ``<arm>_own_half`` and ``either``."""
        out = {f"{arm.value}_own_half": round(r.own_half_share, 4) for arm, r in self.arms.items()}
        out["either"] = round(self.either_share, 4)
        return out


def workspace_grid(robot: RobotModel, spacing: float) -> np.ndarray:
    """(N, 2) world x/y points covering the workspace rectangle, its edges included."""
    ws = robot.workcell.workspace
    axes = []
    for c, s in zip(ws.center, ws.size):
        n = max(2, int(np.ceil(s / spacing)) + 1)
        axes.append(np.linspace(c - s / 2, c + s / 2, n))
    gx, gy = np.meshgrid(*axes, indexing="ij")
    return np.stack([gx.ravel(), gy.ravel()], axis=1)


def down_pose(x: float, y: float, z: float, yaw: float) -> np.ndarray:
    """(4, 4) TCP pose at (x, y, z) with its z axis pointing down and its x axis (the fingers'
    closing direction) at ``yaw`` (rad) about the world z axis."""
    c, s = np.cos(yaw), np.sin(yaw)
    T = np.eye(4)
    T[:3, 0] = (c, s, 0.0)
    T[:3, 2] = (0.0, 0.0, -1.0)
    T[:3, 1] = np.cross(T[:3, 2], T[:3, 0])
    T[:3, 3] = (x, y, z)
    return T


def workspace_reach(robot: RobotModel, world: CollisionWorld, config: ReachConfig = ReachConfig()) -> WorkspaceReach:
    """Probe each arm over its own half of the workspace grid (the other arm at home), then
    the other arm at the points it missed (for ``either_share``). Each IK starts from the
    last reached pose's joints, so a reached point costs about one descent."""
    ik = IKSolver(robot, IKConfig(n_seeds=config.ik_seeds))
    points = workspace_grid(robot, config.spacing_m)
    cx = robot.workcell.workspace.center[0]
    reached: dict[Arm, np.ndarray] = {}
    own: dict[Arm, np.ndarray] = {}
    for arm in ARMS:
        side = robot.arms[arm].T_world_base[0, 3] - cx
        own[arm] = (points[:, 0] - cx) * side >= 0
        reached[arm] = _probe(robot, world, ik, arm, points, own[arm], config)
    either = np.zeros(len(points), bool)
    for arm in ARMS:
        either |= own[arm] & reached[arm]
    for arm in ARMS:  # the points the other arm missed in its half, or that lie in neither half
        todo = ~either & ~(own[arm] & ~reached[arm])
        either |= _probe(robot, world, ik, arm, points, todo, config)
    arms = {a: ArmReach(float(reached[a][own[a]].mean()), points[own[a]], reached[a][own[a]]) for a in ARMS}
    return WorkspaceReach(arms, float(either.mean()))


def _probe(robot: RobotModel, world: CollisionWorld, ik: IKSolver, arm: Arm, points: np.ndarray, which: np.ndarray,
           config: ReachConfig) -> np.ndarray:
    """(N,) bool: True at the ``which`` points that ``arm`` reaches top-down at every height."""
    a = robot.arms[arm]
    table = robot.workcell.table_height
    yaws = np.deg2rad(config.yaws_deg)
    last = [a.home]

    def solves(T_world_tcp: np.ndarray) -> bool:
        if np.linalg.norm(T_world_tcp[:3, 3] - a.T_world_base[:3, 3]) > a.reach:
            return False  # beyond the arm's length: no seed can reach it
        res = ik.solve(arm, T_world_tcp, q_ref=last[0], is_free=lambda q: world.is_free({arm: q}))
        if res.success and a.within_limits(res.q):
            last[0] = res.q
            return True
        return False

    out = np.zeros(len(points), bool)
    for i in np.flatnonzero(which):
        x, y = points[i]
        out[i] = all(any(solves(down_pose(x, y, table + h, yaw)) for yaw in yaws) for h in config.heights_m)
    return out
