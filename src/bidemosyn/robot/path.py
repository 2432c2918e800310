"""Joint-space paths of both arms: the stacked configuration vector and interpolation.

A dual-arm configuration is one vector ``[q_left (n_l), q_right (n_r)]``; paths are
(M, n_l + n_r) arrays of waypoints. ``RESOLUTION`` is the largest joint change between two
checked states of a straight segment.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numpy as np

from ..demo import ARMS, Arm
from .model import RobotModel

RESOLUTION = math.radians(2.0)
"""Largest joint change (rad) between two checked states. An angle bounds how far a gripper
or a carried object turns between checks, whatever the arm's size; the translation of a
long arm's links is bounded as well by :func:`check_resolution`."""


def check_resolution(robot: RobotModel, sweep: float | None = None) -> float:
    """The checking resolution (rad per joint) of ``robot``: at most :data:`RESOLUTION` and
    at most ``sweep / reach`` (``sweep``: metres, default the workcell's
    ``validation.check_sweep``; ``reach``: the longer arm's reach bound), so that one step
    of one joint moves no point of the arm much farther than ``sweep``."""
    sweep = robot.workcell.validation.check_sweep if sweep is None else float(sweep)
    reach = max(a.reach for a in robot.arms.values())
    return min(RESOLUTION, sweep / reach)


class DualArmSpace:
    """Splits and joins stacked dual-arm configurations of a :class:`RobotModel`."""

    def __init__(self, robot: RobotModel):
        self.robot = robot
        n = [robot.arms[a].n for a in ARMS]
        self.slices = {ARMS[0]: slice(0, n[0]), ARMS[1]: slice(n[0], n[0] + n[1])}
        self.dim = n[0] + n[1]
        self.lower = np.concatenate([robot.arms[a].lower for a in ARMS])
        self.upper = np.concatenate([robot.arms[a].upper for a in ARMS])

    def join(self, q: dict[Arm, np.ndarray]) -> np.ndarray:
        """(dim,) stacked vector; arms missing from ``q`` are at home."""
        return np.concatenate([np.asarray(q[a], float) if a in q else self.robot.arms[a].home for a in ARMS])

    def split(self, x: np.ndarray) -> dict[Arm, np.ndarray]:
        return {a: x[s] for a, s in self.slices.items()}

    def home(self) -> np.ndarray:
        return self.join({})


def interpolate(qa: np.ndarray, qb: np.ndarray, resolution: float = RESOLUTION) -> np.ndarray:
    """(M, dim) states from ``qa`` to ``qb`` inclusive, no joint moving more than
    ``resolution`` between neighbours."""
    qa, qb = np.asarray(qa, float), np.asarray(qb, float)
    steps = max(1, int(math.ceil(float(np.max(np.abs(qb - qa))) / resolution - 1e-9)))
    t = np.linspace(0.0, 1.0, steps + 1)[:, None]
    return qa + t * (qb - qa)


@functools.lru_cache(maxsize=256)
def check_order(m: int) -> np.ndarray:
    """Indices 0..m-1 in coarse-to-fine (bisection) order, so collisions show up early
    (cached per ``m``: read-only)."""
    out = np.arange(m) if m <= 2 else np.asarray(_bisection_order(m))
    out.flags.writeable = False
    return out


def _bisection_order(m: int) -> list[int]:
    order, seen = [0, m - 1], {0, m - 1}
    step = m - 1
    while step > 1:
        half = step / 2
        for k in np.arange(half, m - 1, step):
            i = int(round(k))
            if i not in seen:
                seen.add(i)
                order.append(i)
        step = half
    return order + [i for i in range(m) if i not in seen]


def first_invalid(states: np.ndarray, valid: Callable[[np.ndarray], bool]) -> int:
    """Index of a state of ``states`` (M, dim) that fails ``valid``, or -1 if all pass."""
    for i in check_order(len(states)):
        if not valid(states[i]):
            return int(i)
    return -1
