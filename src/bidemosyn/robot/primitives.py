"""MuJoCo geoms of a primitive obstacle shape (:data:`~.obstacles.SHAPES`).

Every primitive obstacle is two geoms in its body (the second one a copy of the first where a
shape needs only one), so that :meth:`CollisionWorld.set_object` can switch an obstacle
between shapes by writing ``geom_type``, ``geom_size``, ``geom_pos`` and ``geom_quat`` into
the compiled model: no recompilation per scene.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np
from ..errors import ConfigError

GEOMS_PER_OBJECT = 2
HANDLE_WIDTH = 0.5  # a mug's handle block is this share of the cup radius wide on each side
_Z_TO_X = np.array([np.cos(np.pi / 4), 0.0, np.sin(np.pi / 4), 0.0])  # geom z axis along body x
_IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


class Primitive(NamedTuple):
    """One geom in the object (body) frame: MuJoCo ``type``, ``size`` (3,), ``pos`` (3,),
    ``quat`` (4,) and ``aabb`` (6,): its box in its own frame (centre, half extents), and
    ``extent`` (3,): its half extents along the body axes about ``pos``."""

    type: int
    size: np.ndarray
    pos: np.ndarray
    quat: np.ndarray
    aabb: np.ndarray
    extent: np.ndarray


def _box(half, pos=(0.0, 0.0, 0.0)) -> Primitive:
    half = np.asarray(half, float)
    return Primitive(int(mujoco.mjtGeom.mjGEOM_BOX), half, np.asarray(pos, float), _IDENTITY,
                     np.concatenate([np.zeros(3), half]), half)


def _cylinder(r: float, half_len: float, pos=(0.0, 0.0, 0.0), along_x: bool = False) -> Primitive:
    extent = np.array([half_len, r, r]) if along_x else np.array([r, r, half_len])
    return Primitive(int(mujoco.mjtGeom.mjGEOM_CYLINDER), np.array([r, half_len, 0.0]), np.asarray(pos, float),
                     _Z_TO_X if along_x else _IDENTITY, np.array([0.0, 0.0, 0.0, r, r, half_len]), extent)


def shape_primitives(shape: str, half_size) -> tuple[Primitive, ...]:
    """The :data:`GEOMS_PER_OBJECT` geoms of ``shape`` inside the box of half extents
    ``half_size`` (3,) (m, object frame); see :data:`~.obstacles.SHAPES`."""
    hx, hy, hz = (float(v) for v in half_size)
    if shape == "box":
        p = _box([hx, hy, hz])
        return p, p
    if shape == "cylinder":
        p = _cylinder(max(hx, hy), hz)
        return p, p
    if shape == "cylinder_x":
        p = _cylinder(max(hy, hz), hx, along_x=True)
        return p, p
    if shape in ("mug", "mug_box"):
        r = min(hy, hx)
        axis_x = -hx + r  # the cup stands at the box's -x end, the handle reaches out to +x
        cup = _cylinder(r, hz, pos=(axis_x, 0.0, 0.0)) if shape == "mug" else _box([r, r, hz], pos=(axis_x, 0.0, 0.0))
        half_handle = max((hx - axis_x) / 2, 1e-4)
        handle = _box([half_handle, HANDLE_WIDTH * r, hz], pos=(axis_x + half_handle, 0.0, 0.0))
        return cup, handle
    raise ConfigError(f"obstacle shape must be box, cylinder, cylinder_x, mug or mug_box, got {shape!r}", "shape")


def bounds(prims: tuple[Primitive, ...]) -> np.ndarray:
    """(6,) centre and half extents (object frame) of the box around ``prims``."""
    lo = np.min([p.pos - p.extent for p in prims], axis=0)
    hi = np.max([p.pos + p.extent for p in prims], axis=0)
    return np.concatenate([(lo + hi) / 2, (hi - lo) / 2])


def add_obstacle_body(spec: mujoco.MjSpec, name: str, shape: str, half_size, points) -> None:
    """Add obstacle ``name`` to ``spec``: a free body holding the geoms of ``shape`` (a
    primitive, ``half_size`` (3,) m) or, with ``half_size`` None, the convex hull of
    ``points`` (N, 3)."""
    # an explicit inertia at the body origin: the compiler would otherwise move a free body's
    # frame to its centre of mass and principal axes, away from T_world_obj
    body = spec.worldbody.add_body(name=f"obstacle_{name}", explicitinertial=True, mass=0.1,
                                   ipos=[0, 0, 0], iquat=[1, 0, 0, 0], inertia=[1e-4, 1e-4, 1e-4])
    body.add_freejoint(name=f"obstacle_{name}_free")
    if half_size is not None:  # write_shape later rewrites these geoms in the compiled model
        for i, p in enumerate(shape_primitives(shape, half_size)):
            body.add_geom(name="" if i else f"obstacle_{name}", type=mujoco.mjtGeom(p.type), size=p.size,
                          pos=p.pos, quat=p.quat, mass=0.1)
    else:
        spec.add_mesh(name=f"obstacle_{name}_hull", uservert=np.asarray(points, float).ravel().tolist())
        body.add_geom(name=f"obstacle_{name}", type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"obstacle_{name}_hull", mass=0.1)


def write_shape(m: mujoco.MjModel, geoms, body: int, shape: str, half_size) -> None:
    """Rewrite obstacle ``body``'s ``geoms`` in the compiled model ``m`` as ``shape`` (and
    their bounding volumes, which the broad and mid phases test first): no recompile."""
    prims = shape_primitives(shape, half_size)
    for g, p in zip(geoms, prims):
        m.geom_type[g], m.geom_size[g], m.geom_pos[g], m.geom_quat[g] = p.type, p.size, p.pos, p.quat
        m.geom_sameframe[g] = 0  # the compiler's "same frame as the body" shortcut no longer holds
        m.geom_aabb[g] = p.aabb
        m.geom_rbound[g] = float(np.linalg.norm(p.aabb[3:]))
    adr, num = int(m.body_bvhadr[body]), int(m.body_bvhnum[body])  # the body's BVH: every node the union
    if adr >= 0:
        m.bvh_aabb[adr : adr + num] = bounds(prims)
