"""Clutter: objects of categories no twin task uses, placed around the task objects as
distractors (:mod:`bidemosyn.twin.distractors`). A carton lying flat, a drink can, a cup
of another size than any task's (an upright :class:`~.cup.Cup`), a crumpled paper ball and
a screwdriver lying on its side: instances and builders, with real collision geometry
(boxes and cylinders, as every twin object).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...errors import ConfigError
from ...geometry import make_T, rot_x, rot_y, rot_z
from ..shapes import add_box, add_prism
from .base import SOLID, Instance, ObjectHandle, check_positive
from .cup import Cup


@dataclass(frozen=True)
class Carton(Instance):
    """A closed carton lying flat: ``length`` along x, ``width`` along y, ``height`` (m)."""

    name: str
    length: float
    width: float
    height: float
    colour: str
    category: str = "carton"

    def __post_init__(self) -> None:
        check_positive(self.name, length=self.length, width=self.width, height=self.height)

    @property
    def size(self) -> tuple[float, float, float]:
        return (self.length, self.width, self.height)

    @property
    def grasp_width(self) -> float | None:
        return None


@dataclass(frozen=True)
class Can(Instance):
    """An upright drink can: a cylinder of ``radius`` and ``height`` (m)."""

    name: str
    radius: float
    height: float
    colour: str
    category: str = "can"

    def __post_init__(self) -> None:
        check_positive(self.name, radius=self.radius, height=self.height)

    @property
    def size(self) -> tuple[float, float, float]:
        return (2 * self.radius, 2 * self.radius, self.height)

    @property
    def grasp_width(self) -> float | None:
        return None


@dataclass(frozen=True)
class PaperBall(Instance):
    """A crumpled paper ball of about ``radius`` (m): a core box with ``lumps`` boxes turned
    about it (a crumpled outline), resting on the core's flat bottom."""

    name: str
    radius: float
    lumps: int
    colour: str
    category: str = "paper_ball"
    UNSCALED = frozenset({"lumps"})

    def __post_init__(self) -> None:
        check_positive(self.name, radius=self.radius)
        if self.lumps < 1:
            raise ConfigError(f"instance {self.name!r}: lumps must be at least 1, got {self.lumps}", "lumps")

    @property
    def size(self) -> tuple[float, float, float]:
        return (2 * self.radius, 2 * self.radius, 2 * self.radius)

    @property
    def grasp_width(self) -> float | None:
        return None


@dataclass(frozen=True)
class Tool(Instance):
    """A screwdriver lying along x: a hexagonal handle (``handle_r`` inradius,
    ``handle_len``) at -x and a round shaft (``shaft_r``, ``shaft_len``) towards +x, the
    shaft's axis on the handle's (m)."""

    name: str
    handle_r: float
    handle_len: float
    shaft_r: float
    shaft_len: float
    colour: str
    category: str = "tool"

    def __post_init__(self) -> None:
        check_positive(self.name, handle_r=self.handle_r, handle_len=self.handle_len, shaft_r=self.shaft_r,
                       shaft_len=self.shaft_len)
        if self.shaft_r >= self.handle_r:
            raise ConfigError(f"instance {self.name!r}: shaft_r must be smaller than handle_r", "shaft_r")

    @property
    def size(self) -> tuple[float, float, float]:
        across_corners = 2 * self.handle_r / float(np.cos(np.pi / 6))  # the hexagon rests on a face
        return (self.handle_len + self.shaft_len, across_corners, 2 * self.handle_r)

    @property
    def grasp_width(self) -> float | None:
        return None


CARTONS: tuple[Carton, ...] = (
    Carton("carton_tea", 0.125, 0.070, 0.055, "green"),
    Carton("carton_flat", 0.140, 0.090, 0.035, "yellow"),
)
CANS: tuple[Can, ...] = (
    Can("can_soda", 0.033, 0.115, "orange"),
    Can("can_short", 0.038, 0.075, "purple"),
)
CLUTTER_CUPS: tuple[Cup, ...] = (
    Cup("cup_espresso", 12, 0.024, 0.003, 0.055, "white", False),
    Cup("cup_beaker", 8, 0.031, 0.003, 0.090, "teal", False),
)
PAPER_BALLS: tuple[PaperBall, ...] = (
    PaperBall("paper_ball", 0.028, 4, "white"),
    PaperBall("paper_ball_small", 0.022, 3, "yellow"),
)
TOOLS: tuple[Tool, ...] = (
    Tool("screwdriver", 0.013, 0.095, 0.0035, 0.090, "red"),
    Tool("screwdriver_stubby", 0.015, 0.070, 0.004, 0.050, "blue"),
)
CLUTTER: dict[str, tuple[Instance, ...]] = {
    "carton": CARTONS, "can": CANS, "cup": CLUTTER_CUPS, "paper_ball": PAPER_BALLS, "tool": TOOLS,
}
"""Distractor kind -> its instances (the kinds of the paper's clutter: packaging, a can, a
cup, paper balls, a tool)."""


def build_carton(spec: Any, body: Any, name: str, c: Carton, kw: dict) -> ObjectHandle:
    add_box(body, np.eye(4), (c.length / 2, c.width / 2, c.height / 2), **kw, **SOLID)
    return ObjectHandle(name, c, name)


def build_can(spec: Any, body: Any, name: str, c: Can, kw: dict) -> ObjectHandle:
    add_prism(body, np.eye(4), 0, c.radius, -c.height / 2, c.height / 2, **kw, **SOLID)
    return ObjectHandle(name, c, name)


def build_paper_ball(spec: Any, body: Any, name: str, b: PaperBall, kw: dict) -> ObjectHandle:
    """The core cube (half-size 0.6 r) rests flat; each lump (half-sizes 0.7 r, 0.55 r,
    0.45 r) is turned about the centre by angles spread evenly over the lumps, and kept
    within the ball's box (its rotated corners lie inside radius r)."""
    r = b.radius
    add_box(body, np.eye(4), (0.6 * r, 0.6 * r, 0.6 * r), **kw, **SOLID)
    half = np.array([0.7 * r, 0.55 * r, 0.45 * r])
    scale = r / float(np.linalg.norm(half))  # the turned lump's corners stay on the ball
    for k in range(b.lumps):
        a = np.pi * (k + 0.5) / b.lumps
        R = rot_z(2 * a) @ rot_y(a) @ rot_x(0.7 * a)
        add_box(body, make_T(R), tuple(half * scale), **kw, **SOLID)
    return ObjectHandle(name, b, name)


def build_tool(spec: Any, body: Any, name: str, t: Tool, kw: dict) -> ObjectHandle:
    T = make_T(rot_y(np.pi / 2))  # shape z -> object +x
    x0 = -(t.handle_len + t.shaft_len) / 2
    add_prism(body, T, 6, t.handle_r, x0, x0 + t.handle_len, **kw, **SOLID)
    add_prism(body, T, 0, t.shaft_r, x0 + t.handle_len - 0.002, -x0, **kw, **SOLID)
    return ObjectHandle(name, t, name)
