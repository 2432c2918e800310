"""Carries that bring an object to another object still standing where it was placed.

A world-anchored carry (``carry`` label) replays the demo's path of the carried object,
which is right when it goes to a fixed point in the workspace (a pour point, a handover
point, a place on the table) or to an object the other arm carries on its own demo path.
When the carry ends *at a placed object* (a cup brought under the spout of a bottle that
stays on the table), that object is the carry's goal: the whole carry run follows it
(Eq. 11 with that object's ``T_demo_capture``), as an approach follows the object it grasps.

"At" means: at the run's last keypose the carried object's centre lies within its own
half diagonal plus ``TARGET_MARGIN`` of the other object's box. The carried object's demo
pose comes from its grasp: ``T_world_obj(k) = T_world_tcp(k) · T_world_tcp(grasp)⁻¹ · T_world_obj``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import NamedTuple

import numpy as np

from ..deconstruct import WORLD, Deconstruction
from ..demo import ARMS, Keypose
from ..geometry import T_inv

TARGET_MARGIN = 0.02  # m
LIFTS = ("first-grasp-lift", "lift-off", "carry")


class _Pose(NamedTuple):  # what this module needs of an ObjectPose
    T_world_obj: np.ndarray
    size: np.ndarray


def box_distance(p_world: np.ndarray, box: _Pose) -> float:
    """Distance (m) from a world point (3,) to an oriented box (0 inside)."""
    p = (T_inv(box.T_world_obj) @ np.append(p_world, 1.0))[:3]
    out = np.maximum(np.abs(p) - np.asarray(box.size, float) / 2, 0.0)
    return float(np.linalg.norm(out))


def carry_targets(keyposes: list[Keypose], deco: Deconstruction, demo_objects: Mapping[str, _Pose]) -> dict[tuple[int, str], str]:
    """``{(k, arm): target}`` for every keypose ``k`` reached by a carry run of ``arm`` that
    ends at a placed object ``target`` (names as in ``demo_objects``)."""
    out: dict[tuple[int, str], str] = {}
    moved: dict[str, int] = {}  # object -> first transition that takes it off its placement
    for t in deco.transitions:
        for lab in t.arms.values():
            if lab.obj is not None and lab.rule in LIFTS:
                moved.setdefault(lab.obj, t.index)
    for arm in ARMS:
        a = arm.value
        grasp: tuple[str, np.ndarray] | None = None
        run: list[int] = []  # keyposes reached by the current carry run
        for t in deco.transitions:
            lab = t.arms.get(a)
            g0, g1 = keyposes[t.index].arm(arm).gripper, keyposes[t.index + 1].arm(arm).gripper
            if lab is not None and g0 == 0 and g1 == 1 and lab.label == "variable" and lab.anchor != WORLD:
                grasp = (lab.anchor, keyposes[t.index + 1].arm(arm).T_world_tcp)
            if lab is None:
                continue  # the arm stands still: the run goes on
            if lab.rule == "carry" and lab.anchor == WORLD and grasp is not None and lab.obj == grasp[0] and g1 == 1:
                run.append(t.index + 1)
                continue
            _close_run(run, a, grasp, keyposes, arm, demo_objects, moved, out)
            run = []
            if g1 == 0:
                grasp = None
        _close_run(run, a, grasp, keyposes, arm, demo_objects, moved, out)
    return out


def _close_run(run, a, grasp, keyposes, arm, demo_objects, moved, out) -> None:
    if not run or grasp is None or grasp[0] not in demo_objects:
        return
    obj, T_grasp = grasp
    end = run[-1]
    T_obj = keyposes[end].arm(arm).T_world_tcp @ T_inv(T_grasp) @ demo_objects[obj].T_world_obj
    reach = float(np.linalg.norm(demo_objects[obj].size)) / 2 + TARGET_MARGIN
    near = [
        (box_distance(T_obj[:3, 3], p), n) for n, p in demo_objects.items()
        if n != obj and moved.get(n, len(keyposes)) >= end  # still where it was placed
    ]
    near = [x for x in near if x[0] <= reach]
    if near:
        target = min(near)[1]
        for k in run:
            out[(k, a)] = target


__all__ = ["TARGET_MARGIN", "box_distance", "carry_targets"]
