"""Spoons and shovels, the reorient task's object: instance and builder, a handle box and a
polygonal scoop (an open tube with a floor) opening towards -z.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...errors import ConfigError
from ...geometry import make_T, rot_x
from ..shapes import add_box, add_tube
from .base import SOLID, Instance, ObjectHandle, check_positive


@dataclass(frozen=True)
class Spoon(Instance):
    """A spoon or shovel lying concave-down: a handle along -x and a polygonal scoop
    (``sides``, half-width ``bowl_r``, depth ``depth``) at the +x end, opening towards -z."""

    name: str
    sides: int
    bowl_r: float
    depth: float
    wall: float
    handle_len: float
    handle_w: float
    handle_t: float
    colour: str
    category: str = "spoon"

    def __post_init__(self) -> None:
        check_positive(self.name, bowl_r=self.bowl_r, depth=self.depth, wall=self.wall, handle_len=self.handle_len,
                       handle_w=self.handle_w, handle_t=self.handle_t)
        if self.handle_t > self.depth or self.handle_w > 2 * self.bowl_r:
            raise ConfigError(f"instance {self.name!r}: the handle must be thinner and narrower than the scoop", "handle_w")
        if self.handle_len < 2 * (self.bowl_r + self.wall) + 0.03:
            raise ConfigError(f"instance {self.name!r}: handle_len too short; the centre must lie on the handle", "handle_len")

    @property
    def grasp_width(self) -> float:
        """A top-down pinch closes across the handle."""
        return self.handle_w

    @property
    def bowl_len(self) -> float:
        return 2 * (self.bowl_r + self.wall)

    @property
    def size(self) -> tuple[float, float, float]:
        return (self.handle_len + self.bowl_len, self.bowl_len, self.depth)


SPOONS: tuple[Spoon, ...] = (
    Spoon("spoon_round", 12, 0.022, 0.016, 0.003, 0.150, 0.018, 0.010, "orange"),
    Spoon("spoon_octo", 8, 0.020, 0.014, 0.003, 0.140, 0.016, 0.009, "blue"),
    Spoon("shovel_square", 4, 0.024, 0.018, 0.003, 0.160, 0.020, 0.010, "red"),
    Spoon("shovel_long", 4, 0.021, 0.015, 0.003, 0.175, 0.018, 0.011, "green"),
)


def build_spoon(spec: Any, body: Any, name: str, s: Spoon, kw: dict) -> ObjectHandle:
    length, h = s.size[0], s.depth
    xb = length / 2 - s.bowl_len / 2
    add_tube(body, make_T(rot_x(np.pi), [xb, 0, 0]), s.sides, s.bowl_r, s.wall, -h / 2, h / 2, bottom=s.wall,
             **kw, **SOLID)
    x0, x1 = -length / 2, xb - s.bowl_r
    add_box(body, make_T(p=[(x0 + x1) / 2, 0, -h / 2 + s.handle_t / 2]),
            ((x1 - x0) / 2, s.handle_w / 2, s.handle_t / 2), **kw, **SOLID)
    return ObjectHandle(name, s, name)
