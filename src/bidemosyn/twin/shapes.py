"""Geom builders on an ``MjsBody``: prisms and open polygonal tubes made of boxes.

Every builder takes the body, a frame ``T_body_shape`` (4, 4) whose local z is the shape's
axis, and appearance/contact settings. Boxes and cylinders keep MuJoCo's collision fast
and stable (no convex meshes).
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from ..geometry import R_to_quat, make_T, rot_z
from ..errors import ConfigError

GEOM = mujoco.mjtGeom


def _place(T_body_shape: np.ndarray, T_shape_geom: np.ndarray) -> tuple[list[float], list[float]]:
    T = T_body_shape @ T_shape_geom
    return T[:3, 3].tolist(), R_to_quat(T[:3, :3]).tolist()


def add_box(body: Any, T_body_geom: np.ndarray, half: tuple[float, float, float], **kw: Any) -> Any:
    """A box with half-sizes ``half`` (m) at ``T_body_geom``."""
    pos, quat = _place(T_body_geom, np.eye(4))
    return body.add_geom(type=GEOM.mjGEOM_BOX, size=list(half), pos=pos, quat=quat, **kw)


def add_prism(
    body: Any, T_body_shape: np.ndarray, sides: int, inradius: float, z0: float, z1: float, **kw: Any
) -> list[Any]:
    """A solid prism along the shape z axis from ``z0`` to ``z1``.

    ``sides == 0`` gives a cylinder of radius ``inradius``; ``sides`` in {4, 6, 8, 12} gives a
    regular polygon as the union of ``sides // 2`` boxes (a face always normal to shape +x).
    """
    half_h, zc = (z1 - z0) / 2, (z1 + z0) / 2
    if sides == 0:
        pos, quat = _place(T_body_shape, make_T(p=[0, 0, zc]))
        return [body.add_geom(type=GEOM.mjGEOM_CYLINDER, size=[inradius, half_h, 0], pos=pos, quat=quat, **kw)]
    if sides % 2 or sides < 4:
        raise ConfigError(f"prism sides must be 0 (cylinder) or an even number >= 4, got {sides}", "sides")
    half_side = inradius * np.tan(np.pi / sides)
    n_boxes = 1 if sides == 4 else sides // 2
    if "density" in kw:  # the boxes overlap: share the density so the mass stays right
        kw = dict(kw, density=kw["density"] / n_boxes)
    geoms = []
    for k in range(sides // 2):
        T = make_T(rot_z(2 * np.pi * k / sides), [0, 0, zc])
        # For squares one box covers the polygon; otherwise each box spans two opposite faces.
        half_y = inradius if sides == 4 else half_side
        geoms.append(add_box(body, T_body_shape @ T, (inradius, half_y, half_h), **kw))
        if sides == 4:
            break
    return geoms


def add_tube(
    body: Any,
    T_body_shape: np.ndarray,
    sides: int,
    inradius: float,
    wall: float,
    z0: float,
    z1: float,
    bottom: float | None = None,
    **kw: Any,
) -> list[Any]:
    """An open polygonal tube (walls of boxes) along shape z from ``z0`` to ``z1``.

    ``inradius`` is the bore's inscribed radius, ``wall`` the wall thickness. Faces are normal
    to shape +-x and +-y when ``sides`` is a multiple of 4. With ``bottom`` set, a closing plate
    of that thickness fills ``z0 .. z0 + bottom``.
    """
    if sides < 4:
        raise ConfigError(f"tube sides: a tube needs at least 4 sides, got {sides}", "sides")
    half_h, zc = (z1 - z0) / 2, (z1 + z0) / 2
    r_mid = inradius + wall / 2
    half_w = (inradius + wall) * np.tan(np.pi / sides)
    geoms = []
    for k in range(sides):
        th = 2 * np.pi * k / sides
        T = make_T(rot_z(th), [r_mid * np.cos(th), r_mid * np.sin(th), zc])
        geoms.append(add_box(body, T_body_shape @ T, (wall / 2, half_w, half_h), **kw))
    if bottom is not None:
        # A cylinder (cheap contacts for the liquid particles resting on it) where it covers
        # the bore; else the bore's own polygon: a disc under a square bore leaves its corners
        # open (mug_square: corners at 53.7 mm over a 40 mm disc let 5.5 mm drops through).
        plate = 0 if bore_covered_by_disc(sides, inradius, inradius + wall * 0.5) else sides
        geoms += add_prism(body, T_body_shape, plate, inradius + wall * 0.5, z0, z0 + bottom, **kw)
    return geoms


def bore_covered_by_disc(sides: int, inradius: float, disc_r: float) -> bool:
    """Whether a disc of radius ``disc_r`` (m) covers a regular ``sides``-gon bore of
    inscribed radius ``inradius`` (m), i.e. its corners at ``inradius / cos(pi / sides)``."""
    return inradius / np.cos(np.pi / sides) <= disc_r


def in_bore(xy: np.ndarray, sides: int, inradius: float) -> np.ndarray:
    """Which points ``xy`` (N, 2) in the tube's shape frame (m, relative to its axis) lie
    inside the bore of an ``add_tube`` with these ``sides`` and ``inradius``: a regular polygon
    whose faces are normal to the angles ``2 pi k / sides``. Returns a bool mask (N,)."""
    th = 2 * np.pi * np.arange(sides) / sides
    normals = np.stack([np.cos(th), np.sin(th)], axis=1)  # (sides, 2)
    return (np.asarray(xy, dtype=float).reshape(-1, 2) @ normals.T).max(axis=1) < inradius


def prism_width(sides: int, inradius: float, angle: float) -> float:
    """Metres across an ``add_prism`` cross-section along the direction at ``angle`` (rad) in
    its shape frame: ``2 * inradius`` for a cylinder (``sides == 0``) and across a regular
    polygon's faces (normal to the angles ``2 pi k / sides``), up to its corner-to-corner
    width between them."""
    if sides == 0:
        return 2.0 * inradius
    corners = np.pi / sides + 2 * np.pi * np.arange(sides) / sides
    return float(2.0 * inradius / np.cos(np.pi / sides) * np.max(np.cos(angle - corners)))
