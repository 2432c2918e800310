"""Pump bottles (shampoo bottles), the pressing task's object: instance, builder and the
layout of its parts.

A closed shell (its reservoir holds the liquid particles), a fixed stem and a pump head on
a spring-loaded vertical slide carrying the spout; :mod:`bidemosyn.twin.pump` dispenses
the drops when the head is pressed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import mujoco
import numpy as np

from ...geometry import make_T
from ..shapes import add_box, add_prism, add_tube
from .base import CONTAINER, SOLID, Instance, ObjectHandle, check_positive, rgba

PUMP_DAMPING = 2.0  # N s/m on the pump slide


@dataclass(frozen=True)
class PumpBottle(Instance):
    """A shampoo bottle standing upright with a pump: a head of radius ``head_r`` on a
    spring-loaded slide (``travel`` m, ``stiffness`` N/m) and a spout of ``spout_len`` along -x."""

    name: str
    sides: int
    radius: float
    height: float
    head_r: float
    head_h: float
    spout_len: float
    travel: float
    stiffness: float
    colour: str
    head_colour: str
    category: str = "pump_bottle"
    UNSCALED: ClassVar[frozenset[str]] = frozenset({"stiffness"})  # N/m

    def __post_init__(self) -> None:
        check_positive(self.name, radius=self.radius, height=self.height, head_r=self.head_r, head_h=self.head_h,
                       spout_len=self.spout_len, travel=self.travel, stiffness=self.stiffness)

    @property
    def grasp_width(self) -> None:
        """None: the pump is pressed, not held."""
        return None

    @property
    def stem_h(self) -> float:
        return self.travel + 0.012

    @property
    def size(self) -> tuple[float, float, float]:
        r = max(self.radius, self.head_r)
        return (r + max(r, self.head_r + self.spout_len), 2 * r, self.height + self.stem_h + self.head_h)

    @property
    def axis_x(self) -> float:
        """x of the bottle's axis in the object frame (the spout shifts the bounding box)."""
        return self.size[0] / 2 - max(self.radius, self.head_r)


PUMP_BOTTLES: tuple[PumpBottle, ...] = (
    PumpBottle("pump_round", 0, 0.032, 0.150, 0.014, 0.016, 0.072, 0.012, 250.0, "white", "blue"),
    PumpBottle("pump_square", 4, 0.030, 0.140, 0.013, 0.015, 0.068, 0.012, 300.0, "purple", "white"),
    PumpBottle("pump_octo", 8, 0.033, 0.160, 0.015, 0.017, 0.075, 0.012, 220.0, "green", "yellow"),
    PumpBottle("pump_tall", 0, 0.030, 0.175, 0.014, 0.016, 0.070, 0.012, 270.0, "orange", "black"),
)


def pump_layout(b: PumpBottle) -> dict[str, float]:
    """Heights (object frame z) of the pump bottle's parts: shell top, head bottom, head top."""
    z0 = -b.size[2] / 2
    return {"shell_top": z0 + b.height, "head_bottom": z0 + b.height + b.stem_h, "head_top": b.size[2] / 2}


def pump_outlet(b: PumpBottle) -> np.ndarray:
    """The spout's outlet (3,) in the pump head's body frame (the head frame is the object
    frame while the slide is at rest)."""
    z = pump_layout(b)["head_bottom"] + b.head_h / 2
    return np.array([b.axis_x - b.head_r - b.spout_len + 0.006, 0.0, z - 0.012])


def build_pump_bottle(spec: Any, body: Any, name: str, b: PumpBottle, kw: dict) -> ObjectHandle:
    lay = pump_layout(b)
    z0, wall = -b.size[2] / 2, 0.003
    T_axis = make_T(p=[b.axis_x, 0, 0])
    inner = b.radius - wall
    add_tube(body, T_axis, max(b.sides, 12) if b.sides == 0 else b.sides, inner, wall, z0, lay["shell_top"],
             bottom=wall, **kw, **CONTAINER)
    add_prism(body, T_axis, 0, b.radius, lay["shell_top"] - wall, lay["shell_top"], **kw, **CONTAINER)
    add_prism(body, T_axis, 0, 0.006, lay["shell_top"], lay["head_bottom"] - b.travel - 0.002, **kw, **SOLID)
    head = body.add_body(name=f"{name}_head", pos=[0, 0, 0])
    head.add_joint(name=f"{name}_pump", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1],
                   range=[-b.travel, 0.0], limited=mujoco.mjtLimited.mjLIMITED_TRUE,
                   stiffness=b.stiffness, springref=0.004, damping=PUMP_DAMPING, armature=1e-3)
    hkw = dict(kw, rgba=rgba(b.head_colour), density=400.0)
    zc = lay["head_bottom"] + b.head_h / 2
    add_prism(head, T_axis, 0, b.head_r, lay["head_bottom"], lay["head_top"], **hkw, **SOLID)
    x_end = b.axis_x - b.head_r - b.spout_len
    add_box(head, make_T(p=[(x_end + b.axis_x - b.head_r + 0.002) / 2, 0, zc]),
            ((b.spout_len + 0.002) / 2, 0.005, 0.005), **hkw, **SOLID)
    add_box(head, make_T(p=[x_end + 0.004, 0, zc - 0.007]), (0.004, 0.005, 0.004), **hkw, **SOLID)
    return ObjectHandle(name, b, name, parts={"head": f"{name}_head"}, joints={"pump": f"{name}_pump"})
