"""Add task objects to an ``MjSpec``: one free body per object, built from its instance.

Collision bits: robot, table and solid objects use bit 0; liquid particles use bit 1 only,
so they touch the containers (which carry both bits) and each other, never the robot.
A capped bottle's cap is a child body on a thread: six scalar joints whose equality
constraints lock it coaxial and couple rise to counter-clockwise rotation
(``slide_z = pitch * hinge_z / 2 pi``). :mod:`bidemosyn.twin.thread` releases the
constraints once the thread has run out; nothing else ever touches them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from ..geometry import R_to_quat, make_T, rot_y
from .instances import Bottle, CappedBottle, Instance, Marker, MarkerCap, Mug, rgba
from .shapes import add_box, add_prism, add_tube

SOLID = {"contype": 1, "conaffinity": 1}
CONTAINER = {"contype": 3, "conaffinity": 3}
OBJECT_FRICTION = [1.2, 0.02, 0.002]
DENSITY = {"marker": 700.0, "marker_cap": 700.0, "bottle": 900.0, "mug": 900.0, "capped_bottle": 350.0}
CAP_GAP = 0.0015  # the seated cap floats this far above the neck: the thread carries it
CAP_JOINTS = ("slide_x", "slide_y", "slide_z", "hinge_z", "hinge_x", "hinge_y")


@dataclass(frozen=True)
class ObjectHandle:
    """A task object in a compiled scene: ``body`` is the MuJoCo body name; ``parts`` maps
    part names (e.g. ``cap``) to their body names and ``joints`` names element groups."""

    name: str
    instance: Instance
    body: str
    parts: dict[str, str] = field(default_factory=dict)
    joints: dict[str, str] = field(default_factory=dict)


def add_object(spec: Any, name: str, instance: Instance, T_world_obj: np.ndarray) -> ObjectHandle:
    """Add ``instance`` as a free body called ``name`` at ``T_world_obj`` (4, 4)."""
    body = spec.worldbody.add_body(
        name=name, pos=T_world_obj[:3, 3].tolist(), quat=R_to_quat(T_world_obj[:3, :3]).tolist()
    )
    body.add_freejoint(name=f"{name}_free")
    kw = {"rgba": rgba(instance.colour), "friction": OBJECT_FRICTION, "condim": 4,
          "density": DENSITY[instance.category]}
    if isinstance(instance, Marker):
        _marker(body, instance, kw)
    elif isinstance(instance, MarkerCap):
        _marker_cap(body, instance, kw)
    elif isinstance(instance, Bottle):
        add_tube(body, make_T(), instance.sides, instance.inner_r, instance.wall,
                 -instance.height / 2, instance.height / 2, bottom=instance.wall, **kw, **CONTAINER)
    elif isinstance(instance, Mug):
        _mug(body, instance, kw)
    elif isinstance(instance, CappedBottle):
        return _capped_bottle(spec, body, name, instance, kw)
    else:  # pragma: no cover - the Instance union is closed
        raise TypeError(f"no builder for {type(instance).__name__}")
    return ObjectHandle(name, instance, name)


def _marker(body: Any, m: Marker, kw: dict) -> None:
    length = m.body_len + m.tip_len
    T = make_T(rot_y(np.pi / 2))  # shape z -> object +x
    x0 = -length / 2
    add_prism(body, T, m.sides, m.body_r, x0, x0 + m.body_len, **kw, **SOLID)
    add_prism(body, T, 0, m.tip_r, x0 + m.body_len - 0.002, length / 2, **kw, **SOLID)


def _marker_cap(body: Any, c: MarkerCap, kw: dict) -> None:
    T = make_T(rot_y(-np.pi / 2))  # shape z -> object -x: the closed end (z0) sits at +x
    add_tube(body, T, c.sides, c.bore_r, c.wall, -c.length / 2, c.length / 2, bottom=c.wall, **kw, **SOLID)


def _mug(body: Any, m: Mug, kw: dict) -> None:
    h = m.height
    add_tube(body, make_T(p=[m.axis_x, 0, 0]), m.sides, m.inner_r, m.wall, -h / 2, h / 2, bottom=m.wall,
             **kw, **CONTAINER)
    x_wall = m.axis_x + m.outer_r
    bar_x = x_wall + m.handle_reach - 0.005
    add_box(body, make_T(p=[bar_x, 0, 0]), (0.005, 0.006, h / 2 - 0.012), **kw, **SOLID)
    for z in (h / 2 - 0.017, -h / 2 + 0.017):
        add_box(body, make_T(p=[(x_wall + bar_x) / 2, 0, z]), ((bar_x - x_wall) / 2, 0.006, 0.005), **kw, **SOLID)


def _capped_bottle(spec: Any, body: Any, name: str, b: CappedBottle, kw: dict) -> ObjectHandle:
    z0 = -b.total_h / 2
    shell = add_prism(body, make_T(), b.sides, b.radius, z0, z0 + b.height, **kw, **SOLID)
    shell += add_prism(body, make_T(), 0, b.neck_r, z0 + b.height - 0.001, z0 + b.height + b.neck_h, **kw, **SOLID)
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
    cap_geoms = add_prism(cap, make_T(), 12, b.cap_r, -b.cap_h / 2, b.cap_h / 2, **cap_kw, **SOLID)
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


def add_particles(spec: Any, p_world: np.ndarray, radius: float, prefix: str = "drop") -> list[str]:
    """Liquid as ``len(p_world)`` spheres at ``p_world`` (N, 3): bit-1 collisions, frictionless,
    so each needs only three slide joints (rotation of a frictionless sphere never matters)."""
    names = []
    for k, p in enumerate(np.asarray(p_world, float)):
        name = f"{prefix}{k}"
        body = spec.worldbody.add_body(name=name, pos=p.tolist())
        for axis in ([1, 0, 0], [0, 1, 0], [0, 0, 1]):
            body.add_joint(type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis)
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[radius, 0, 0], rgba=[0.45, 0.7, 1.0, 0.9],
                      contype=2, conaffinity=2, condim=1, priority=2, density=1000.0, solref=[0.01, 1.0])
        names.append(name)
    return names
