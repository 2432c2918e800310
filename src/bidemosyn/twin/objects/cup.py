"""Handle-free cups (upside down for inserting, upright tumblers for pressing): instance
and builder, an open polygonal tube with a floor.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...geometry import make_T, rot_x
from ..shapes import add_tube
from .base import CONTAINER, Instance, ObjectHandle, check_graspable, check_positive


@dataclass(frozen=True)
class Cup(Instance):
    """A handle-free cup (an open polygonal tube with a floor), resting upside down (opening
    towards object -z) or, with ``upside_down=False``, upright (opening towards +z)."""

    name: str
    sides: int
    inner_r: float
    wall: float
    height: float
    colour: str
    upside_down: bool = True
    category: str = "cup"

    def __post_init__(self) -> None:
        check_positive(self.name, inner_r=self.inner_r, wall=self.wall, height=self.height)
        check_graspable(self.name, 2 * (self.inner_r + self.wall))

    @property
    def outer_r(self) -> float:
        return self.inner_r + self.wall

    @property
    def size(self) -> tuple[float, float, float]:
        return (2 * self.outer_r, 2 * self.outer_r, self.height)


CUPS: tuple[Cup, ...] = (
    Cup("cup_round", 12, 0.0140, 0.003, 0.085, "white"),
    Cup("cup_octo", 8, 0.0145, 0.003, 0.080, "red"),
    Cup("cup_square", 4, 0.0140, 0.003, 0.090, "teal"),
    Cup("cup_wide", 12, 0.0160, 0.003, 0.075, "blue"),
    Cup("tumbler_round", 12, 0.020, 0.003, 0.080, "yellow", False),
    Cup("tumbler_octo", 8, 0.021, 0.003, 0.075, "purple", False),
    Cup("tumbler_square", 4, 0.017, 0.003, 0.085, "green", False),
    Cup("tumbler_tall", 12, 0.019, 0.003, 0.100, "orange", False),
)


def build_cup(spec: Any, body: Any, name: str, c: Cup, kw: dict) -> ObjectHandle:
    add_tube(body, make_T(rot_x(np.pi) if c.upside_down else np.eye(3)), c.sides, c.inner_r, c.wall,
             -c.height / 2, c.height / 2, bottom=c.wall, **kw, **CONTAINER)
    return ObjectHandle(name, c, name)
