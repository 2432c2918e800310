"""Open (uncapped) bottles, the pouring task's liquid source: instance, builder and the
lattice of liquid particles that fills one.

The bottle is a polygonal tube closed by a bottom plate, a container for the particles.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...geometry import make_T
from ..shapes import add_tube
from .base import CONTAINER, Instance, ObjectHandle, check_graspable, check_positive


@dataclass(frozen=True)
class Bottle(Instance):
    """An open (uncapped) bottle standing upright: a polygonal shell with a bottom plate."""

    name: str
    sides: int
    inner_r: float
    wall: float
    height: float
    colour: str
    category: str = "bottle"

    def __post_init__(self) -> None:
        check_positive(self.name, inner_r=self.inner_r, wall=self.wall, height=self.height)
        check_graspable(self.name, 2 * (self.inner_r + self.wall))

    @property
    def size(self) -> tuple[float, float, float]:
        r = self.inner_r + self.wall
        return (2 * r, 2 * r, self.height)


BOTTLES: tuple[Bottle, ...] = (
    Bottle("bottle_round", 12, 0.030, 0.003, 0.160, "teal"),
    Bottle("bottle_square", 4, 0.027, 0.003, 0.150, "orange"),
    Bottle("bottle_octo", 8, 0.032, 0.003, 0.175, "blue"),
)


def build_bottle(spec: Any, body: Any, name: str, b: Bottle, kw: dict) -> ObjectHandle:
    add_tube(body, make_T(), b.sides, b.inner_r, b.wall, -b.height / 2, b.height / 2, bottom=b.wall,
             **kw, **CONTAINER)
    return ObjectHandle(name, b, name)


def bottle_fill(bottle: Bottle, radius: float, fraction: float, max_count: int) -> np.ndarray:
    """Particle centres (N, 3) in the bottle's object frame: a layered lattice filling the
    lower ``fraction`` of the interior, at most ``max_count`` particles."""
    gap = 2 * radius + 0.001
    limit = bottle.inner_r - radius - 0.001
    n = int(np.floor(2 * limit / gap)) + 1
    offsets = (np.arange(n) - (n - 1) / 2) * gap
    ring = [(x, y) for x in offsets for y in offsets if bottle.sides == 4 or np.hypot(x, y) <= limit]
    z_bottom = -bottle.height / 2 + bottle.wall + radius + 0.0005
    z_top = -bottle.height / 2 + fraction * bottle.height
    pts = []
    z = z_bottom
    while z <= z_top and len(pts) < max_count:
        pts += [(x, y, z) for x, y in ring]
        z += gap
    return np.asarray(pts[:max_count], float)
