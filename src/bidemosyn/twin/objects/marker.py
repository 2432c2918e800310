"""Markers and their caps (the plug-pen pair): instances and builders.

A marker lies along +x as a polygonal or round body ending in a narrower cylindrical tip;
its cap is a closed polygonal tube lying along x, its socket open towards -x.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...errors import ConfigError
from ...geometry import make_T, rot_y
from ..shapes import add_prism, add_tube
from .base import SOLID, Instance, ObjectHandle, check_positive


@dataclass(frozen=True)
class Marker(Instance):
    """A marker body lying along +x; the narrower writing tip is at the +x end.
    ``sides`` 0 = round, else polygonal cross-section."""

    name: str
    sides: int
    body_r: float
    body_len: float
    tip_r: float
    tip_len: float
    colour: str
    category: str = "marker"

    def __post_init__(self) -> None:
        check_positive(self.name, body_r=self.body_r, body_len=self.body_len, tip_r=self.tip_r, tip_len=self.tip_len)
        if self.tip_r >= self.body_r:
            raise ConfigError(f"instance {self.name!r}: tip_r must be smaller than body_r", "tip_r")

    @property
    def size(self) -> tuple[float, float, float]:
        return (self.body_len + self.tip_len, 2 * self.body_r, 2 * self.body_r)


@dataclass(frozen=True)
class MarkerCap(Instance):
    """A pen cap lying along x with its socket (open end) facing -x; bore = inscribed radius."""

    name: str
    sides: int
    bore_r: float
    wall: float
    length: float
    colour: str
    category: str = "marker_cap"

    def __post_init__(self) -> None:
        check_positive(self.name, bore_r=self.bore_r, wall=self.wall, length=self.length)
        if self.sides % 4:
            raise ConfigError(f"instance {self.name!r}: cap sides must be a multiple of 4 (4, 8, 12)", "sides")

    @property
    def size(self) -> tuple[float, float, float]:
        r = self.bore_r + self.wall
        return (self.length, 2 * r, 2 * r)


MARKERS: tuple[Marker, ...] = (
    Marker("marker_round", 0, 0.0085, 0.115, 0.0055, 0.020, "red"),
    Marker("marker_octo", 8, 0.0095, 0.125, 0.0060, 0.022, "blue"),
    Marker("marker_square", 4, 0.0080, 0.105, 0.0050, 0.018, "green"),
    Marker("marker_thick", 0, 0.0105, 0.130, 0.0065, 0.022, "teal"),
)
MARKER_CAPS: tuple[MarkerCap, ...] = (
    MarkerCap("cap_round", 12, 0.0085, 0.0025, 0.050, "blue"),
    MarkerCap("cap_octo", 8, 0.0090, 0.0030, 0.055, "green"),
    MarkerCap("cap_square", 4, 0.0080, 0.0030, 0.046, "red"),
    MarkerCap("cap_long", 12, 0.0095, 0.0025, 0.062, "orange"),
)


def build_marker(spec: Any, body: Any, name: str, m: Marker, kw: dict) -> ObjectHandle:
    length = m.body_len + m.tip_len
    T = make_T(rot_y(np.pi / 2))  # shape z -> object +x
    x0 = -length / 2
    add_prism(body, T, m.sides, m.body_r, x0, x0 + m.body_len, **kw, **SOLID)
    add_prism(body, T, 0, m.tip_r, x0 + m.body_len - 0.002, length / 2, **kw, **SOLID)
    return ObjectHandle(name, m, name)


def build_marker_cap(spec: Any, body: Any, name: str, c: MarkerCap, kw: dict) -> ObjectHandle:
    T = make_T(rot_y(-np.pi / 2))  # shape z -> object -x: the closed end (z0) sits at +x
    add_tube(body, T, c.sides, c.bore_r, c.wall, -c.length / 2, c.length / 2, bottom=c.wall, **kw, **SOLID)
    return ObjectHandle(name, c, name)
