"""Mugs, the pouring tasks' liquid target: instance and builder.

A mug is a polygonal tube with a floor (a container for the liquid particles) and a
rectangular handle of three boxes towards +x.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ...geometry import make_T
from ..shapes import add_box, add_tube
from .base import CONTAINER, SOLID, Instance, ObjectHandle, check_positive


@dataclass(frozen=True)
class Mug(Instance):
    """A mug standing upright with its handle towards +x. The cup axis sits at
    ``axis_x`` in the object frame (the handle shifts the bounding box). The handle's bars
    are ``bar_w`` wide across y: a top-down pinch closes across them."""

    name: str
    sides: int
    inner_r: float
    wall: float
    height: float
    handle_reach: float
    colour: str
    category: str = "mug"
    bar_w: float = 0.012

    def __post_init__(self) -> None:
        check_positive(self.name, inner_r=self.inner_r, wall=self.wall, height=self.height, handle_reach=self.handle_reach)

    @property
    def outer_r(self) -> float:
        return self.inner_r + self.wall

    @property
    def size(self) -> tuple[float, float, float]:
        return (2 * self.outer_r + self.handle_reach, 2 * self.outer_r, self.height)

    @property
    def grasp_width(self) -> float:
        return self.bar_w

    @property
    def axis_x(self) -> float:
        return -self.handle_reach / 2


MUGS: tuple[Mug, ...] = (
    Mug("mug_round", 16, 0.040, 0.004, 0.090, 0.030, "white"),
    Mug("mug_octo", 8, 0.043, 0.004, 0.085, 0.032, "teal"),
    Mug("mug_square", 4, 0.038, 0.004, 0.095, 0.030, "red"),
)


def build_mug(spec: Any, body: Any, name: str, m: Mug, kw: dict) -> ObjectHandle:
    h = m.height
    add_tube(body, make_T(p=[m.axis_x, 0, 0]), m.sides, m.inner_r, m.wall, -h / 2, h / 2, bottom=m.wall,
             **kw, **CONTAINER)
    x_wall = m.axis_x + m.outer_r
    bar_x = x_wall + m.handle_reach - 0.005
    add_box(body, make_T(p=[bar_x, 0, 0]), (0.005, m.bar_w / 2, h / 2 - 0.012), **kw, **SOLID)
    for z in (h / 2 - 0.017, -h / 2 + 0.017):
        add_box(body, make_T(p=[(x_wall + bar_x) / 2, 0, z]), ((bar_x - x_wall) / 2, m.bar_w / 2, 0.005), **kw, **SOLID)
    return ObjectHandle(name, m, name)
