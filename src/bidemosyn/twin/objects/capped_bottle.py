"""Capped bottles, upright and lying on their side: instances, builders and the cap's thread.

The cap is a child body on a thread: six scalar joints whose equality constraints lock it
coaxial and couple rise to counter-clockwise rotation (``slide_z = pitch * hinge_z / 2 pi``).
:mod:`bidemosyn.twin.thread` releases the constraints once the thread has run out; nothing
else ever touches them. A lying bottle is the same bottle, thread included, inside a rigid
child frame turned so that the bottle's axis is the object's +x.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, ClassVar

import mujoco
import numpy as np

from ...errors import UnknownNameError
from ...geometry import R_to_quat, make_T, rot_y
from ..shapes import add_prism
from .base import SOLID, Instance, ObjectHandle, check_graspable, check_positive, rgba

CAP_GAP = 0.0015  # the seated cap floats this far above the neck: the thread carries it
CAP_JOINTS = ("slide_x", "slide_y", "slide_z", "hinge_z", "hinge_x", "hinge_y")


@dataclass(frozen=True)
class CappedBottle(Instance):
    """A closed bottle standing upright; the cap sits on the neck on a thread of ``turns``
    counter-clockwise turns (viewed from above) and ``pitch`` metres of rise per turn."""

    name: str
    sides: int
    radius: float
    height: float
    neck_r: float
    neck_h: float
    cap_r: float
    cap_h: float
    colour: str
    cap_colour: str
    turns: float = 1.0
    pitch: float = 0.004
    category: str = "capped_bottle"
    UNSCALED: ClassVar[frozenset[str]] = frozenset({"turns"})  # a count

    def __post_init__(self) -> None:
        check_positive(self.name, radius=self.radius, height=self.height, neck_r=self.neck_r, neck_h=self.neck_h,
                       cap_r=self.cap_r, cap_h=self.cap_h, turns=self.turns, pitch=self.pitch)
        check_graspable(self.name, 2 * self.radius)

    @property
    def total_h(self) -> float:
        return self.height + self.neck_h + self.cap_h

    @property
    def size(self) -> tuple[float, float, float]:
        return (2 * self.radius, 2 * self.radius, self.total_h)

    @property
    def cap_seat_z(self) -> float:
        """z of the seated cap's centre in the object frame."""
        return -self.total_h / 2 + self.height + self.neck_h + self.cap_h / 2


@dataclass(frozen=True)
class LyingBottle(Instance):
    """A capped bottle (``bottle``, the name of one of :data:`CAPPED_BOTTLES`) lying on its
    side with the cap towards +x, its lengths multiplied by ``scale``."""

    name: str
    bottle: str
    category: str = "lying_bottle"
    scale: float = 1.0

    @property
    def upright(self) -> CappedBottle:
        if self.bottle not in _CAPPED_BY_NAME:
            raise UnknownNameError("capped bottle instance", self.bottle, _CAPPED_BY_NAME)
        return _CAPPED_BY_NAME[self.bottle].scaled(self.scale)  # type: ignore[return-value]

    @property
    def colour(self) -> str:
        return self.upright.colour

    @property
    def size(self) -> tuple[float, float, float]:
        b = self.upright
        return (b.total_h, 2 * b.radius, 2 * b.radius)


CAPPED_BOTTLES: tuple[CappedBottle, ...] = (
    CappedBottle("cbottle_round", 0, 0.031, 0.150, 0.012, 0.015, 0.0150, 0.020, "blue", "white"),
    CappedBottle("cbottle_square", 4, 0.024, 0.140, 0.011, 0.014, 0.0140, 0.018, "green", "red"),
    CappedBottle("cbottle_octo", 8, 0.030, 0.165, 0.013, 0.016, 0.0160, 0.022, "orange", "yellow"),
    CappedBottle("cbottle_tall", 0, 0.028, 0.180, 0.011, 0.015, 0.0145, 0.020, "white", "blue"),
)
_CAPPED_BY_NAME = {b.name: b for b in CAPPED_BOTTLES}
LYING_BOTTLES: tuple[LyingBottle, ...] = (
    LyingBottle("lbottle_round", "cbottle_round"),
    LyingBottle("lbottle_square", "cbottle_square"),
    LyingBottle("lbottle_octo", "cbottle_octo"),
    LyingBottle("lbottle_tall", "cbottle_tall"),
)


def build_capped_bottle(spec: Any, body: Any, name: str, b: CappedBottle, kw: dict) -> ObjectHandle:
    z0 = -b.total_h / 2
    shell = add_prism(body, make_T(), b.sides, b.radius, z0, z0 + b.height, **kw, **SOLID)
    shell += add_prism(body, make_T(), 0, b.neck_r, z0 + b.height - 0.001, z0 + b.height + b.neck_h, **kw, **SOLID)
    return add_cap_thread(spec, body, name, b, kw, shell)


def build_lying_bottle(spec: Any, body: Any, name: str, lb: LyingBottle, kw: dict) -> ObjectHandle:
    core = body.add_body(name=f"{name}_core", quat=R_to_quat(rot_y(np.pi / 2)).tolist())
    handle = build_capped_bottle(spec, core, name, lb.upright, dict(kw, rgba=rgba(lb.colour)))
    return replace(handle, instance=lb)


def add_cap_thread(spec: Any, body: Any, name: str, b: CappedBottle, kw: dict, shell: list,
                   cap_contact: dict = SOLID) -> ObjectHandle:
    """The cap of ``b`` on its thread, as a child body of ``body`` whose ``shell`` geoms it rests on."""
    cap = body.add_body(name=f"{name}_cap", pos=[0, 0, b.cap_seat_z + CAP_GAP])
    joints = {}
    for jname in CAP_JOINTS:
        kind, axis = jname.split("_")
        vec = {"x": [1, 0, 0], "y": [0, 1, 0], "z": [0, 0, 1]}[axis]
        jtype = mujoco.mjtJoint.mjJNT_SLIDE if kind == "slide" else mujoco.mjtJoint.mjJNT_HINGE
        full = f"{name}_cap_{jname}"
        j = cap.add_joint(name=full, type=jtype, axis=vec, armature=1e-4, damping=[0.002, 0, 0])
        if jname == "hinge_z":  # cannot be screwed tighter than seated; a snug thread
            unit = 180 / np.pi if spec.compiler.degree else 1.0  # follow the robot file's angle unit
            j.range = [-0.03 * unit, 60.0 * unit]
            j.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            j.frictionloss = 0.03
            j.damping = [0.01, 0, 0]
        joints[jname] = full
    cap_kw = dict(kw, rgba=rgba(b.cap_colour), density=600.0)
    cap_geoms = add_prism(cap, make_T(), 12, b.cap_r, -b.cap_h / 2, b.cap_h / 2, **cap_kw, **cap_contact)
    # Parent-child contacts are filtered by MuJoCo; explicit pairs let a loose cap rest on the bottle.
    for i, g in enumerate(shell):
        g.name = f"{name}_shell{i}"
    for i, g in enumerate(cap_geoms):
        g.name = f"{name}_capgeom{i}"
        for sg in shell:
            spec.add_pair(geomname1=g.name, geomname2=sg.name, condim=3, friction=[1, 1, 0.005, 0.0001, 0.0001])
    lead = b.pitch / (2 * np.pi)
    for jname in ("slide_x", "slide_y", "hinge_x", "hinge_y", "slide_z"):
        coef = [0.0, lead, 0, 0, 0] if jname == "slide_z" else [0.0] * 5
        eq = spec.add_equality(name=f"{name}_thread_{jname}", type=mujoco.mjtEq.mjEQ_JOINT,
                               name1=joints[jname], name2=joints["hinge_z"] if jname == "slide_z" else "")
        data = np.zeros(len(eq.data))
        data[:5] = coef
        eq.data = data
        eq.solref = [0.004, 1.0]
    return ObjectHandle(name, b, name, parts={"cap": f"{name}_cap"}, joints=joints)
