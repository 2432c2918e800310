"""Semantic labels: every arm motion is *variable* or *invariant* and has an anchor frame.

Default rules (section IV-A of the paper), applied per arm and transition while
tracking each object's state (still where it was placed, or carried):

- ``first-grasp-approach``, ``first-grasp``, ``first-grasp-lift``: the first approach, grasp
  and the one lift right after it of an object from where it was placed. Variable, anchored
  to that object. An arm whose own objects are all taken makes its first contact on the
  object the other arm holds (the cap of a held bottle) under the same rules. A gripper that
  closes within ``contact_radius`` of the other gripper while that one carries an object
  acts on that object, not on its own next one.
- ``act-on-placed``: a motion acting on an object that stays put (twisting the cap of a
  standing bottle, a re-grasp there). Invariant, anchored to that object.
- ``lift-off``: the holder's motion that first carries an object away from its placement
  (after a non-lift action on it). Invariant, anchored to the object (it starts there).
  Pushing down on a placed object (pressing) and retracting from it never carries it.
- ``carry``, ``handover``, ``regrasp``, ``release``, ``retreat``: motions with carried objects
  or none. Invariant, anchored to ``world`` (or to the object while it is still placed). A
  retreat is an open-gripper motion backing up (upward) right after a release, or the
  motions after an arm's last release.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ..demo import DemoObject, Keypose
from ..geometry import rotation_angle
from .motion import Kind, active_arms, transition_kind
from .params import DeconstructionParams

WORLD = "world"
VARIABLE, INVARIANT = "variable", "invariant"


class ArmLabel(NamedTuple):
    """``label`` variable|invariant, ``anchor`` world|object, the deciding ``rule``, and
    ``obj``: the object the arm's gripper holds, grips or approaches (None if none)."""

    label: str
    anchor: str
    rule: str
    obj: str | None = None


class Transition(NamedTuple):
    """Transition ``index`` -> ``index + 1``: its kind and the label of each moving arm."""

    index: int
    kind: Kind | None
    arms: dict[str, ArmLabel]


@dataclass
class _World:
    """Object bookkeeping while the demo is replayed symbolically.

    ``holding[arm]``: the object the arm grasped and carries; ``contact[arm]``: an object the
    arm grips while the other arm holds it (a cap on a held bottle); ``lifting[arm]``: the
    arm has just made a first grasp (its next motion may be the lift).
    """

    objects: list[DemoObject]
    placed: dict[str, bool] = field(default_factory=dict)
    grasped_once: set[str] = field(default_factory=set)
    touched_once: set[str] = field(default_factory=set)
    holding: dict[str, str | None] = field(default_factory=lambda: {"left": None, "right": None})
    contact: dict[str, str | None] = field(default_factory=lambda: {"left": None, "right": None})
    lifting: dict[str, bool] = field(default_factory=lambda: {"left": False, "right": False})
    pressing: dict[str, bool] = field(default_factory=lambda: {"left": False, "right": False})
    last_object: dict[str, str | None] = field(default_factory=lambda: {"left": None, "right": None})

    def __post_init__(self) -> None:
        for o in self.objects:
            self.placed[o.name] = True

    def next_own(self, arm: str) -> str | None:
        for o in self.objects:
            if o.arm.value == arm and o.name not in self.grasped_once:
                return o.name
        return None

    def anchor_of(self, name: str | None) -> str:
        return name if name is not None and self.placed.get(name, False) else WORLD


def label_transitions(
    keyposes: list[Keypose], objects: list[DemoObject], params: DeconstructionParams
) -> list[Transition]:
    """Kind and per-arm labels of every transition i -> i+1."""
    world = _World(objects)
    labels: list[dict[str, ArmLabel]] = [dict() for _ in range(len(keyposes) - 1)]
    kinds = [transition_kind(keyposes[i], keyposes[i + 1], params) for i in range(len(keyposes) - 1)]
    pending: dict[str, list[int]] = {"left": [], "right": []}  # open-gripper motions awaiting a close

    for i, kind in enumerate(kinds):
        k0, k1 = keyposes[i], keyposes[i + 1]
        for arm in active_arms(kind):
            g0, g1 = k0.arm(arm).gripper, k1.arm(arm).gripper
            if g0 == 0 and g1 == 0:
                if _retreats(world, arm, k0, k1, labels, i, params):
                    labels[i][arm] = ArmLabel(INVARIANT, world.anchor_of(world.last_object[arm]), "retreat")
                else:
                    pending[arm].append(i)
                continue
            if g0 == 0 and g1 == 1:
                other = "right" if arm == "left" else "left"
                gap = np.linalg.norm(k1.arm(arm).T_world_tcp[:3, 3] - k1.arm(other).T_world_tcp[:3, 3])
                lab = _on_close(world, arm, near_other=bool(gap < params.contact_radius))
                for j in pending[arm]:
                    rule = "first-grasp-approach" if lab.rule == "first-grasp" else lab.rule
                    labels[j][arm] = ArmLabel(lab.label, lab.anchor, rule, lab.obj)  # heading for it
                pending[arm] = []
                labels[i][arm] = lab
                continue
            labels[i][arm] = _while_closed(world, arm, k0, k1, opening=g1 == 0, params=params)
    for arm in ("left", "right"):  # open motions after the arm's last close: retreats
        for j in pending[arm]:
            labels[j][arm] = ArmLabel(INVARIANT, world.anchor_of(world.last_object[arm]), "retreat")
    return [Transition(i, kinds[i], labels[i]) for i in range(len(kinds))]


def _retreats(world: _World, arm: str, k0: Keypose, k1: Keypose, labels, i: int, params: DeconstructionParams) -> bool:
    """An open-gripper motion that backs up right after a release (or another retreat)."""
    prev = next((labels[j][arm] for j in range(i - 1, -1, -1) if arm in labels[j]), None)
    if prev is None or prev.rule not in ("release", "retreat"):
        return False
    dp = k1.arm(arm).T_world_tcp[:3, 3] - k0.arm(arm).T_world_tcp[:3, 3]
    return bool(dp[2] >= params.lift_ratio * np.linalg.norm(dp))


def _on_close(world: _World, arm: str, near_other: bool) -> ArmLabel:
    """The gripper of ``arm`` closes: decide what it grasps.

    In order: the arm's next own object (a first grasp), unless it closes next to the
    other arm while that arm carries something (``near_other``); the object it last
    released, if still placed (a re-grasp there); the object the other arm holds (a first
    contact, an action on it, or a handover once it is carried); the object it last released.
    """
    other = "right" if arm == "left" else "left"
    own = world.next_own(arm)
    by_other = world.holding[other] or world.contact[other]
    if by_other is not None and near_other and not world.placed[by_other]:
        own = None  # it closes at the object the other arm carries (the cap of a lifted bottle)
    if own is not None:
        world.grasped_once.add(own)
        world.touched_once.add(arm)
        world.holding[arm], world.last_object[arm] = own, own
        world.lifting[arm] = True
        return ArmLabel(VARIABLE, own, "first-grasp", own)
    last = world.last_object[arm]
    target = last if last is not None and world.placed[last] else (by_other or last)
    if target is None:
        return ArmLabel(INVARIANT, WORLD, "grasp-without-object")
    world.last_object[arm] = target
    if target == by_other:
        world.contact[arm] = target
        if not world.placed[target]:
            return ArmLabel(INVARIANT, WORLD, "handover", target)
        if arm not in world.touched_once:
            world.touched_once.add(arm)
            return ArmLabel(VARIABLE, target, "first-grasp", target)
        return ArmLabel(INVARIANT, target, "act-on-placed", target)
    world.holding[arm] = target
    return ArmLabel(INVARIANT, world.anchor_of(target), "regrasp", target)


def _on_open(world: _World, arm: str) -> ArmLabel:
    """The gripper of ``arm`` opens: it releases what it holds or touches."""
    other = "right" if arm == "left" else "left"
    world.lifting[arm] = False
    obj = world.holding[arm] or world.contact[arm]
    anchor = world.anchor_of(obj)
    if world.holding[arm] is not None and world.contact[other] == obj:
        world.holding[other], world.contact[other] = obj, None  # a handover completes
    world.holding[arm] = world.contact[arm] = None
    return ArmLabel(INVARIANT, anchor, "release", obj)


def _while_closed(
    world: _World, arm: str, k0: Keypose, k1: Keypose, *, opening: bool, params: DeconstructionParams
) -> ArmLabel:
    """A motion of ``arm`` that starts with its gripper closed (``opening``: it releases)."""
    if opening:
        return _on_open(world, arm)
    held = world.holding[arm]
    if held is None:  # gripping an object the other arm holds, or nothing
        touched = world.contact[arm]
        if touched is not None and world.placed[touched]:
            return ArmLabel(INVARIANT, touched, "act-on-placed", touched)
        return ArmLabel(INVARIANT, WORLD, "carry", touched)
    dp = k1.arm(arm).T_world_tcp[:3, 3] - k0.arm(arm).T_world_tcp[:3, 3]
    dist = float(np.linalg.norm(dp))
    turn = rotation_angle(k0.arm(arm).T_world_tcp[:3, :3].T @ k1.arm(arm).T_world_tcp[:3, :3])
    is_lift = dist > params.zeta and dp[2] >= params.lift_ratio * dist and turn <= params.lift_max_rotation
    was_lifting, world.lifting[arm] = world.lifting[arm], False
    if was_lifting and is_lift:  # the one lift right after the first grasp
        world.placed[held] = False  # the lift takes it off its placement
        return ArmLabel(VARIABLE, held, "first-grasp-lift", held)
    if world.placed[held]:
        down = dp[2] <= -params.lift_ratio * dist
        if down or world.pressing[arm]:  # pushing down on it (pressing) and retracting
            world.pressing[arm] = down
            return ArmLabel(INVARIANT, held, "act-on-placed", held)
        if dist > params.carry_tol:
            world.placed[held] = False
            return ArmLabel(INVARIANT, held, "lift-off", held)
        return ArmLabel(INVARIANT, held, "act-on-placed", held)
    return ArmLabel(INVARIANT, WORLD, "carry", held)
