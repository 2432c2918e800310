"""Contacts allowed only inside a region, and the region an open gripper closes on.

A rule such as "the open gripper may touch the object it is about to grasp" must not hold
wherever the two meet: the object's collision shape is larger than the real object (a mug's
handle block, margins), so a blanket rule hides an open finger pressing the real cup wall
next to the handle it approaches. :class:`ContactRegions` allows such a pair of bodies to
touch only at contact points inside given boxes; :func:`gripper_gap` is the box between an
open gripper's fingers, in its TCP frame: what the gripper closes on.
"""

from __future__ import annotations

from typing import NamedTuple

import mujoco
import numpy as np

from ..demo import Arm
from ..geometry import T_inv
from .model import RobotModel, collision_geoms, geom_corners, subtree



class Region(NamedTuple):
    """A box: ``T_box_world`` (4, 4), the inverse of its pose, and ``half`` (3,) extents (m)."""

    T_box_world: np.ndarray
    half: np.ndarray

    def holds(self, p_world: np.ndarray) -> bool:
        p = self.T_box_world[:3, :3] @ p_world + self.T_box_world[:3, 3]
        return bool(np.all(np.abs(p) <= self.half))


class ContactRegions:
    """Body pairs that may touch only at contact points inside their regions."""

    def __init__(self) -> None:
        self._by_pair: dict[frozenset[int], list[Region]] = {}

    def __bool__(self) -> bool:
        return bool(self._by_pair)

    def add(self, bodies_a, bodies_b, region: Region) -> None:
        for a in bodies_a:
            for b in bodies_b:
                self._by_pair.setdefault(frozenset((int(a), int(b))), []).append(region)

    def allows(self, m: mujoco.MjModel, d: mujoco.MjData, i: int) -> bool:
        """True when contact ``i`` of ``d`` joins a pair with a region holding its point."""
        c = d.contact[i]
        key = frozenset((int(m.geom_bodyid[c.geom[0]]), int(m.geom_bodyid[c.geom[1]])))
        return any(r.holds(c.pos) for r in self._by_pair.get(key, ()))


class FingerBoxes(NamedTuple):
    """The two open fingers of a gripper in its TCP frame (:func:`finger_boxes`): each
    finger's box ``(lo, hi)`` (3,) each, the first at the smaller coordinate along
    ``axis``, the closing axis (0, 1 or 2 of the TCP frame)."""

    first: tuple[np.ndarray, np.ndarray]
    second: tuple[np.ndarray, np.ndarray]
    axis: int

    @property
    def opening(self) -> float:
        """Metres between the fingers' inner faces: the open finger gap."""
        return float(self.second[0][self.axis] - self.first[1][self.axis])

    @property
    def length(self) -> float:
        """Metres: the fingers' extent along the TCP's approach axis (z)."""
        return float(max(self.first[1][2], self.second[1][2]) - min(self.first[0][2], self.second[0][2]))


def finger_boxes(robot: RobotModel, arm: Arm) -> FingerBoxes:
    """``arm``'s open fingers measured from the compiled model: the boxes round each finger
    joint's collision geoms (and those of the bodies below it), in the TCP frame, with the
    arm at home and the fingers at :attr:`~bidemosyn.robot.model.ArmModel.gripper_open`.
    Needs at least two finger bodies (gripper joints)."""
    m, a = robot.model, robot.arms[Arm(arm)]
    if len(a.gripper_qpos_adr) < 2:
        raise ValueError(f"{Arm(arm).value} arm: a gripper gap needs two finger joints, got {len(a.gripper_qpos_adr)}")
    d = mujoco.MjData(m)
    d.qpos[: len(robot.qpos0)] = robot.qpos0
    d.qpos[a.qpos_adr] = a.home
    d.qpos[a.gripper_qpos_adr] = a.gripper_open
    mujoco.mj_kinematics(m, d)
    R_tcp, p_tcp = d.site_xmat[a.tcp_site].reshape(3, 3), d.site_xpos[a.tcp_site]
    joints = [j for j in range(m.njnt) if int(m.jnt_qposadr[j]) in set(a.gripper_qpos_adr.tolist())]
    boxes, parts = [], []
    for j in joints:
        geoms = collision_geoms(m, subtree(m, int(m.jnt_bodyid[j])))
        each = [(geom_corners(m, d, g) - p_tcp) @ R_tcp for g in geoms] or \
            [((d.xpos[int(m.jnt_bodyid[j])] - p_tcp) @ R_tcp)[None]]
        pts = np.concatenate(each)
        boxes.append((pts.min(axis=0), pts.max(axis=0)))
        parts.append([(e.min(axis=0), e.max(axis=0)) for e in each])
    (lo0, hi0), (lo1, hi1) = boxes[:2]
    axis = int(np.argmax(np.abs((lo1 + hi1) - (lo0 + hi0))))  # the closing axis
    p0, p1 = parts[:2]
    if (lo0 + hi0)[axis] > (lo1 + hi1)[axis]:
        (lo0, hi0), (lo1, hi1), p0, p1 = (lo1, hi1), (lo0, hi0), p1, p0
    # the inner faces: of the geoms on their own finger's side of the midplane (a finger's
    # base that reaches across behind the other, as Baxter's do, pinches nothing)
    mid = ((lo0 + hi0)[axis] + (lo1 + hi1)[axis]) / 4
    own0 = [h[axis] for lo, h in p0 if h[axis] <= mid]
    own1 = [lo[axis] for lo, h in p1 if lo[axis] >= mid]
    if own0 and own1:
        hi0, lo1 = hi0.copy(), lo1.copy()
        hi0[axis], lo1[axis] = max(own0), min(own1)
    return FingerBoxes((lo0, hi0), (lo1, hi1), axis)


class GripperSize(NamedTuple):
    """An open gripper's size in metres (:func:`gripper_size`): ``opening`` between the
    fingers' inner faces and ``length`` of the fingers along the approach axis."""

    opening: float
    length: float


def gripper_size(robot: RobotModel, arm: Arm) -> GripperSize:
    """The open opening and finger length of ``arm``'s gripper, measured from the model
    (:func:`finger_boxes`, cached per robot and arm). A gripper without two finger joints
    has no finger geometry to measure: its opening is the workcell's
    ``gripper_max_opening`` and its length is taken equal to it."""
    key = (id(robot), Arm(arm))
    hit = _SIZES.get(key)
    if hit is None or hit[0] is not robot:
        if len(robot.arms[Arm(arm)].gripper_qpos_adr) >= 2:
            f = finger_boxes(robot, arm)
            size = GripperSize(f.opening, f.length)
        else:
            w = float(robot.workcell.arms[Arm(arm).value].gripper_max_opening)
            size = GripperSize(w, w)
        hit = _SIZES[key] = (robot, size)
    return hit[1]


_SIZES: dict[tuple[int, Arm], tuple[RobotModel, GripperSize]] = {}


def gripper_gap(robot: RobotModel, arm: Arm, tol: float | None = None) -> Region:
    """The box between ``arm``'s open fingers in its TCP frame (a :class:`Region` whose
    ``T_box_world`` maps TCP coordinates): along the closing axis (where the two fingers lie
    apart) from one finger's inner face to the other's, plus ``tol`` (m; None: the
    workcell's ``validation.contact_depth``); across it, the extent of the fingers' geoms
    (:func:`finger_boxes`). Needs at least two finger bodies (gripper joints)."""
    if tol is None:
        tol = robot.workcell.validation.contact_depth
    f = finger_boxes(robot, arm)
    (lo0, hi0), (lo1, hi1), axis = f.first, f.second, f.axis
    lo, hi = np.minimum(lo0, lo1), np.maximum(hi0, hi1)
    lo[axis], hi[axis] = hi0[axis] - tol, lo1[axis] + tol  # inner face to inner face
    T = np.eye(4)
    T[:3, 3] = -(lo + hi) / 2  # TCP -> box centre
    return Region(T, (hi - lo) / 2)


def region_at(gap: Region, T_world_tcp: np.ndarray) -> Region:
    """``gap`` (TCP frame, :func:`gripper_gap`) placed at the TCP pose ``T_world_tcp`` (4, 4)."""
    return Region(gap.T_box_world @ T_inv(T_world_tcp), gap.half)
