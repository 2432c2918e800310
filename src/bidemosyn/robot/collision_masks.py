"""Collision bitmasks of the collision world, and its allowed-contact look-up table.

MuJoCo computes a contact only between geoms whose ``contype`` / ``conaffinity`` masks
match. The masks keep the work small: arm links (contype 1) collide with everything; a
gripper's geoms (contype 4 left, 8 right) with the links, the table, resting objects, the
other gripper and what the other arm carries; resting objects (contype 2, conaffinity 0)
only with the robot; a carried object (contype 16 left, 32 right) with the links, the table, the other
objects, the other gripper and its load (the table's contacts with a carried object are
allowed up to a depth, :class:`~.collision.CollisionWorld`). The pairs the masks leave out
(within one gripper, a gripper and what it carries) are allowed contacts, so
leaving them out changes no answer; it only spares MuJoCo their narrow phase (the fingers
around a carried object are most of the contacts).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import mujoco
import numpy as np

from ..demo import ARMS, Arm

ROBOT, OBJECT, ALL = 1, 2, 3
GRIP = {Arm.LEFT: 4, Arm.RIGHT: 8}  # contype of a gripper's geoms
CARRIED = {Arm.LEFT: 16, Arm.RIGHT: 32}  # contype of the object that arm carries
EVERYTHING = ALL | GRIP[Arm.LEFT] | GRIP[Arm.RIGHT] | CARRIED[Arm.LEFT] | CARRIED[Arm.RIGHT]


def assign_masks(m: mujoco.MjModel, robot_bodies: frozenset[int], gripper_bodies: Mapping[Arm, frozenset[int]],
                 object_bodies: Iterable[int], margin: float) -> None:
    """Write every collidable geom's masks (and ``margin``, m) into ``m``: robot links,
    grippers, resting objects and the fixed scene (table) as described above."""
    objects = set(object_bodies)
    for g in range(m.ngeom):
        b = int(m.geom_bodyid[g])
        if m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0:
            continue
        grip = next((a for a in ARMS if b in gripper_bodies[a]), None)
        if b in robot_bodies and grip is not None:  # not with itself nor with what it carries
            m.geom_contype[g] = GRIP[grip]
            m.geom_conaffinity[g] = ALL | GRIP[grip.other] | CARRIED[grip.other]
        elif b in robot_bodies:
            m.geom_contype[g], m.geom_conaffinity[g] = ROBOT, EVERYTHING
        elif b in objects:
            m.geom_contype[g], m.geom_conaffinity[g] = OBJECT, 0
        else:  # the fixed scene
            m.geom_contype[g], m.geom_conaffinity[g] = ROBOT, ROBOT | CARRIED[Arm.LEFT] | CARRIED[Arm.RIGHT]
        m.geom_margin[g] = margin


def set_object_masks(m: mujoco.MjModel, object_geoms: Mapping[str, np.ndarray],
                     carried: Mapping[Arm, str | None]) -> None:
    """Masks of the obstacles' geoms: resting, except those ``carried`` (arm -> name)."""
    for g in object_geoms.values():
        m.geom_contype[g], m.geom_conaffinity[g] = OBJECT, 0
    for a, name in carried.items():
        if name is not None:  # not with its gripper: allowed contacts, never computed
            g = object_geoms[name]
            m.geom_contype[g], m.geom_conaffinity[g] = CARRIED[a], OBJECT | GRIP[a.other] | CARRIED[a.other]


def geom_table(m: mujoco.MjModel, allowed: Iterable[frozenset[int]]) -> np.ndarray:
    """(ngeom, ngeom) bool, read-only: True where the bodies of two geoms form an
    ``allowed`` pair of body ids (a one-body set: that body with itself)."""
    bodies = np.zeros((m.nbody, m.nbody), bool)  # allowed body pairs, both orders
    for pair in allowed:
        b1, b2 = tuple(pair) if len(pair) == 2 else (next(iter(pair)),) * 2
        bodies[b1, b2] = bodies[b2, b1] = True
    gb = m.geom_bodyid
    table = bodies[gb[:, None], gb[None, :]]
    table.flags.writeable = False
    return table
