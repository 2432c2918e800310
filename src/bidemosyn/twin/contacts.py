"""Classify contacts in a twin scene: which ones a real controller must treat as failures.

Unexpected collisions are: arm (non-finger) against the table, left arm against right arm,
an arm against itself (other than its two fingers),
fingers pressing the table hard, and an arm link (not a finger) pushing an object hard.
An open gripper's finger pushing an object hard counts too; while a gripper is closed, its
hand (fingers, housing, flange) may touch objects: that is the grasp and what it carries.
Distractors (objects no prompt names, which nothing grasps) may not be touched at all: any
contact of the robot (``arm-distractor``) or of a task object (``object-distractor``) with
one is a collision.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import mujoco
import numpy as np

from .scene_model import Scene
from ..errors import ConfigError


@dataclass(frozen=True)
class CollisionLimits:
    """Normal-force thresholds (N) above which a contact counts as a collision."""

    link_object: float = 8.0
    finger_table: float = 25.0
    open_finger_object: float = 15.0

    def __post_init__(self) -> None:
        if min(self.link_object, self.finger_table, self.open_finger_object) <= 0:
            raise ConfigError("CollisionLimits: collision force limits must be positive (newtons), got "
                              f"{self.link_object}, {self.finger_table}, {self.open_finger_object}", "link_object")


class Collision(NamedTuple):
    kind: str
    geom1: str
    geom2: str
    force: float


class ContactClassifier:
    """Precomputed geom classes of one scene."""

    def __init__(self, scene: Scene, limits: CollisionLimits | None = None):
        m = scene.model
        self.scene = scene
        self.limits = limits or CollisionLimits()
        self.side = np.full(m.ngeom, "", dtype=object)
        self.finger = np.zeros(m.ngeom, bool)
        self.hand = np.zeros(m.ngeom, bool)
        for arm, idx in scene.arms.items():
            for g in idx.geoms:
                self.side[g] = arm
            for g in idx.finger_geoms:
                self.finger[g] = True
            for g in idx.hand_geoms:
                self.hand[g] = True
        root = m.body_rootid[m.geom_bodyid]
        object_roots = {m.body(h.body).id for h in scene.objects.values()}
        self.is_object = np.array([r in object_roots for r in root])
        clutter_roots = {m.body(h.body).id for h in scene.distractors.values()}
        self.is_distractor = np.array([r in clutter_roots for r in root])
        self._clutter = bool(clutter_roots)
        self.table = scene.table_geom
        self._force = np.zeros(6)

    def first_collision(self, open_arms: frozenset[str] = frozenset()) -> Collision | None:
        """The first unexpected collision among the current contacts, if any; ``open_arms``
        are the arms whose gripper is commanded open."""
        m, d = self.scene.model, self.scene.data
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom[0]), int(c.geom[1])
            s1, s2 = self.side[g1], self.side[g2]
            if not s1 and not s2:
                if self._clutter and ((self.is_distractor[g1] and self.is_object[g2])
                                      or (self.is_distractor[g2] and self.is_object[g1])):
                    return self._hit("object-distractor", g1, g2, i)
                continue
            if s1 and s2:
                if s1 != s2:
                    return self._hit("arm-arm", g1, g2, i)
                if not (self.finger[g1] and self.finger[g2]):  # fingers may touch each other
                    return self._hit("arm-self", g1, g2, i)
                continue
            arm_g, other = (g1, g2) if s1 else (g2, g1)
            finger = self.finger[arm_g]
            if other == self.table:
                if not finger:
                    return self._hit("arm-table", arm_g, other, i)
                mujoco.mj_contactForce(m, d, i, self._force)
                if self._force[0] > self.limits.finger_table:
                    return self._hit("finger-table", arm_g, other, i)
            elif self._clutter and self.is_distractor[other]:
                return self._hit("arm-distractor", arm_g, other, i)
            elif self.is_object[other]:
                if self.hand[arm_g] and self.side[arm_g] not in open_arms:
                    continue  # a closed hand touching objects: the grasp (or what it carries)
                mujoco.mj_contactForce(m, d, i, self._force)
                if not finger and self._force[0] > self.limits.link_object:
                    return self._hit("arm-object", arm_g, other, i)
                if finger and self._force[0] > self.limits.open_finger_object:
                    return self._hit("open-finger-object", arm_g, other, i)
        return None

    def _hit(self, kind: str, g1: int, g2: int, i: int) -> Collision:
        m, d = self.scene.model, self.scene.data
        mujoco.mj_contactForce(m, d, i, self._force)
        name = lambda g: m.geom(g).name or f"geom{g}"  # noqa: E731
        return Collision(kind, name(g1), name(g2), float(self._force[0]))
