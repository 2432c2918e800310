"""MJCF builders for the instances of :mod:`bidemosyn.twin.instances2`, registered with
:func:`bidemosyn.twin.objects.add_object` on import.

- spoon: a handle box and a polygonal scoop (an open tube with a floor) opening towards -z;
- cup: an open polygonal tube with its floor on top (upside down);
- pump_bottle: a closed shell (its reservoir holds the liquid particles), a fixed neck and a
  pump head on a spring-loaded vertical slide carrying the spout (:mod:`bidemosyn.twin.pump`);
- lying_bottle: a capped bottle (with its thread) inside a rigid child frame turned so that
  the bottle's axis is the object's +x.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import mujoco
import numpy as np

from ..geometry import R_to_quat, make_T, rot_x, rot_y, rot_z
from .instances import rgba
from .instances2 import CappedFlask, Cup, LyingBottle, PumpBottle, Spoon
from .objects import BUILDERS, CONTAINER, DENSITY, SOLID, ObjectHandle, _capped_bottle, add_cap_thread
from .shapes import add_box, add_prism, add_tube

DENSITY.update({"spoon": 700.0, "cup": 700.0, "pump_bottle": 500.0, "lying_bottle": 350.0, "capped_flask": 700.0})
PUMP_DAMPING = 2.0  # N s/m on the pump slide


def _spoon(spec: Any, body: Any, name: str, s: Spoon, kw: dict) -> ObjectHandle:
    length, h = s.size[0], s.depth
    xb = length / 2 - s.bowl_len / 2
    add_tube(body, make_T(rot_x(np.pi), [xb, 0, 0]), s.sides, s.bowl_r, s.wall, -h / 2, h / 2, bottom=s.wall,
             **kw, **SOLID)
    x0, x1 = -length / 2, xb - s.bowl_r
    add_box(body, make_T(p=[(x0 + x1) / 2, 0, -h / 2 + s.handle_t / 2]),
            ((x1 - x0) / 2, s.handle_w / 2, s.handle_t / 2), **kw, **SOLID)
    return ObjectHandle(name, s, name)


def _cup(spec: Any, body: Any, name: str, c: Cup, kw: dict) -> ObjectHandle:
    add_tube(body, make_T(rot_x(np.pi) if c.upside_down else np.eye(3)), c.sides, c.inner_r, c.wall, -c.height / 2, c.height / 2, bottom=c.wall,
             **kw, **CONTAINER)
    return ObjectHandle(name, c, name)


def pump_layout(b: PumpBottle) -> dict[str, float]:
    """Heights (object frame z) of the pump bottle's parts: shell top, head bottom, head top."""
    z0 = -b.size[2] / 2
    return {"shell_top": z0 + b.height, "head_bottom": z0 + b.height + b.stem_h, "head_top": b.size[2] / 2}


def pump_outlet(b: PumpBottle) -> np.ndarray:
    """The spout's outlet (3,) in the pump head's body frame (the head frame is the object
    frame while the slide is at rest)."""
    z = pump_layout(b)["head_bottom"] + b.head_h / 2
    return np.array([b.axis_x - b.head_r - b.spout_len + 0.006, 0.0, z - 0.012])


def _pump_bottle(spec: Any, body: Any, name: str, b: PumpBottle, kw: dict) -> ObjectHandle:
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


def _lying_bottle(spec: Any, body: Any, name: str, lb: LyingBottle, kw: dict) -> ObjectHandle:
    core = body.add_body(name=f"{name}_core", quat=R_to_quat(rot_y(np.pi / 2)).tolist())
    handle = _capped_bottle(spec, core, name, lb.upright, dict(kw, rgba=rgba(lb.colour)))
    return replace(handle, instance=lb)


SHOULDER_H = 0.022  # a flask's conical shoulder: a flat one would trap the liquid in its corner


def _capped_flask(spec: Any, body: Any, name: str, f: CappedFlask, kw: dict) -> ObjectHandle:
    z0 = -f.total_h / 2
    top = z0 + f.height
    sides = f.sides or 12
    r_in, n_in = f.radius - f.wall, f.neck_inner_r
    add_tube(body, make_T(), sides, r_in, f.wall, z0, top - SHOULDER_H, bottom=f.wall, **kw, **CONTAINER)
    alpha = np.arctan2(r_in - n_in, SHOULDER_H)          # the slant leans inwards by alpha from vertical
    slant = np.hypot(r_in - n_in, SHOULDER_H)
    r_mid = (r_in + n_in) / 2 + f.wall / 2 * np.cos(alpha)
    shoulder = []
    for k in range(12):
        T = make_T(rot_z(2 * np.pi * k / 12)) @ make_T(rot_y(-alpha), [r_mid, 0, top - SHOULDER_H / 2])
        shoulder.append(add_box(body, T, (f.wall / 2, (f.radius + 0.002) * np.tan(np.pi / 12), slant / 2 + 0.002),
                                **kw, **CONTAINER))
    neck = add_tube(body, make_T(), 12, n_in, f.wall, top - 0.001, f.mouth_z, **kw, **CONTAINER)
    return add_cap_thread(spec, body, name, f, kw, neck, cap_contact=CONTAINER)


BUILDERS.update({CappedFlask: _capped_flask, Spoon: _spoon, Cup: _cup, PumpBottle: _pump_bottle, LyingBottle: _lying_bottle})
