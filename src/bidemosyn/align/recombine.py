"""Alignment of a demo to a new scene (Eq. 11 and Eq. 12) and recombination of blocks.

Each arm's state at keypose k > 0 is set by the label of the transition k-1 -> k that brought
the arm there (``Deconstruction.transitions``); an arm that does not move on that
transition keeps its adapted state from keypose k-1. The start state (keypose 0) belongs
to the block of the arm's first motion. Then:

- anchored to object ``o``: ``T_world_tcp' = T_demo_capture[o] · T_world_tcp`` (Eq. 11),
  plus the instance offset of Eq. 12 (below); once the arm holds ``o`` (a lift, a twist)
  the offset of its grasp is kept, since the object is rigid in the hand;
- anchored to ``world``: the demo's pose, except that while the arm carries an object whose
  grasp was adapted, the TCP is corrected so that the *object* follows its demo path
  (``carry_compensation``; with an exact alignment the correction is the identity): its
  origin, or, for objects the demo brings into contact while both are carried (an
  insertion), their contact point moved by Eq. 12 (:mod:`bidemosyn.align.contact`); and
  an arm acting on an object the other arm carries follows that object with Eq. 12;
- a carry run that ends at an object still standing where it was placed (a cup brought
  under a bottle's spout) follows that object: Eq. 11 and 12 of the goal object on the
  compensated carry pose (``carry_targets``).

Eq. 12 reads ``s' = s + λ(Δl, Δw, Δh)``. Taken literally it adds box-size differences to a
position; here it is applied per object axis in proportion to where the TCP sits in the
demo object's box: ``p_obj' = p_obj + λ · Δsize/2 · clip(p_obj / (size_demo/2), -1, 1)``,
so a grasp at the top of a bottle that is 4 cm taller rises by 2 cm beyond the centre's
own 2 cm, and a grasp at mid-height moves with the centre only.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..deconstruct import WORLD, Deconstruction
from ..demo import ARMS, ArmState, Keypose
from ..geometry import T_inv, make_T
from .carry_targets import carry_targets
from .contact import carry_offsets
from .offsets import instance_offset
from .transform import T_demo_capture
from .types import AlignParams, ObjectPose


def align_keyposes(
    keyposes: list[Keypose],
    deco: Deconstruction,
    demo_objects: Mapping[str, ObjectPose],
    capture_objects: Mapping[str, ObjectPose],
    params: AlignParams = AlignParams(),
    carry_objects: Mapping[str, ObjectPose] | None = None,
) -> list[Keypose]:
    """Adapted keyposes (world frame) for a scene whose objects are at ``capture_objects``.

    ``carry_objects`` (default ``capture_objects``): the frames that carried objects keep on
    their demo path, and that an arm acting on an object the other arm carries follows. An
    axially symmetric object grasped at a turn about its axis (``capture_objects`` turned)
    either keeps the turned frame on the path (the default: in the air the gripper is where
    the demo's was) or, given the unturned frames here, the perceived one (the gripper stays
    turned about the object's axis all along the carry).

    Raises KeyError when an anchor object has no pose in either mapping.
    """
    carry_objects = capture_objects if carry_objects is None else carry_objects
    targets = carry_targets(keyposes, deco, demo_objects)
    missing = ({lab.anchor for t in deco.transitions for lab in t.arms.values() if lab.anchor != WORLD}
               | set(targets.values())) - (set(demo_objects) & set(capture_objects))
    if missing:
        raise KeyError(f"no pose for anchor object(s) {sorted(missing)}")
    T_dc = {n: T_demo_capture(demo_objects[n], capture_objects[n]) for n in capture_objects if n in demo_objects}
    # carried objects follow their demo path at the point where they meet another (align_contact)
    T_dc_carry = {n: T_demo_capture(demo_objects[n], carry_objects[n]) for n in carry_objects if n in demo_objects}
    for n, d in carry_offsets(keyposes, deco, demo_objects, carry_objects, params.lam).items():
        T_dc_carry[n] = carry_objects[n].T_world_obj @ make_T(p=-d) @ T_inv(demo_objects[n].T_world_obj)

    def anchored(T_world_tcp: np.ndarray, o: str) -> np.ndarray:
        return instance_offset(T_dc[o] @ T_world_tcp, demo_objects[o], capture_objects[o], params.lam)

    out = [_aligned_start(keyposes[0], deco, anchored)]
    # carried[arm] = (object, T_world_tcp demo at grasp, T_world_tcp adapted at grasp)
    carried: dict[str, tuple[str, np.ndarray, np.ndarray] | None] = {a.value: None for a in ARMS}
    for k in range(1, len(keyposes)):
        states = []
        for arm in ARMS:
            a = arm.value
            demo_state = keyposes[k].arm(arm)
            prev = out[k - 1].arm(arm)
            lab = deco.arm_label(k - 1, a)
            if lab is None:
                T = prev.T_world_tcp
            elif lab.anchor != WORLD:
                held = carried[a]
                if held is not None and held[0] == lab.anchor and keyposes[k - 1].arm(arm).gripper == 1:
                    # the object is rigid in the hand: keep the grasp's offset (lift, twist)
                    T = T_dc[lab.anchor] @ demo_state.T_world_tcp @ _carry_correction(held[1], held[2], held[0], T_dc)
                else:
                    T = anchored(demo_state.T_world_tcp, lab.anchor)
                if lab.label == "variable" and demo_state.gripper == 1 and keyposes[k - 1].arm(arm).gripper == 0:
                    carried[a] = (lab.anchor, demo_state.T_world_tcp, T)
            else:
                T = demo_state.T_world_tcp
                if params.carry_compensation and carried[a] is not None and demo_state.gripper == 1:
                    _, T_grasp_demo, T_grasp_cap = carried[a]
                    T = T @ _carry_correction(T_grasp_demo, T_grasp_cap, carried[a][0], T_dc_carry)
                goal = targets.get((k, a))
                if goal is not None and carried[a] is not None:  # a carry to a placed object follows it
                    T = anchored(T, goal)
            if demo_state.gripper == 0 and keyposes[k - 1].arm(arm).gripper == 1:
                carried[a] = None
            states.append(ArmState(T, demo_state.gripper))
        states = _act_on_carried(keyposes, k, deco, states, carried, demo_objects, capture_objects, carry_objects,
                                 params.lam)
        out.append(Keypose(keyposes[k].t, states[0], states[1]))
    return out


def _act_on_carried(keyposes, k, deco, states, carried, demo_objects, capture_objects, carry_objects,
                    lam) -> list[ArmState]:
    """An arm acting on an object the *other* arm carries (twisting the cap of a lifted
    bottle, taking it in a handover) follows that object's adapted pose (its frame of
    ``carry_objects``), with Eq. 12."""
    out = list(states)
    for i, arm in enumerate(ARMS):
        lab = deco.arm_label(k - 1, arm.value)
        held = carried[arm.other.value]
        if lab is None or lab.anchor != WORLD or lab.obj is None or held is None or held[0] != lab.obj:
            continue
        o, T_grasp_demo, T_grasp_cap = held
        j = 1 - i
        T_obj_demo = keyposes[k].arm(arm.other).T_world_tcp @ T_inv(T_grasp_demo) @ demo_objects[o].T_world_obj
        T_obj_cap = states[j].T_world_tcp @ T_inv(T_grasp_cap) @ carry_objects[o].T_world_obj
        T_obj_tcp = T_inv(T_obj_demo) @ keyposes[k].arm(arm).T_world_tcp
        here = ObjectPose(T_obj_cap, capture_objects[o].size)
        T = instance_offset(T_obj_cap @ T_obj_tcp, ObjectPose(T_obj_demo, demo_objects[o].size), here, lam)
        out[i] = ArmState(T, states[i].gripper)
    return out


def _aligned_start(k0: Keypose, deco: Deconstruction, anchored) -> Keypose:
    """The first keypose: each arm's start state belongs to the block of its first motion,
    so it follows that block's object when the block is variable (a demo that starts at
    a pre-grasp pose); a start before a world-anchored or invariant motion stays, and so
    does the start of an arm that waits while the other arm moves first (a rest pose)."""
    states = []
    for arm in ARMS:
        st = k0.arm(arm)
        i = next((t.index for t in deco.transitions if arm.value in t.arms), None)
        first = deco.transitions[i].arms[arm.value] if i is not None else None
        waited = i is not None and any(arm.other.value in t.arms for t in deco.transitions[:i])
        T = st.T_world_tcp
        if first is not None and first.label == "variable" and first.anchor != WORLD and not waited:
            T = anchored(T, first.anchor)
        states.append(ArmState(T, st.gripper))
    return Keypose(k0.t, states[0], states[1])


def _carry_correction(T_grasp_demo: np.ndarray, T_grasp_cap: np.ndarray, obj: str, T_dc: Mapping[str, np.ndarray]) -> np.ndarray:
    """TCP-frame correction ``C`` keeping a carried object on its demo path.

    The object sits at ``T_tcp_obj = T_grasp⁻¹ · T_world_obj`` in the gripper. Requiring
    ``T_world_tcp' · T_tcp_obj(capture) = T_world_tcp · T_tcp_obj(demo)`` gives
    ``T_world_tcp' = T_world_tcp · C`` with ``C = (T_demo_capture · T_grasp_demo)⁻¹ · T_grasp_capture``,
    the identity when the grasp was aligned by Eq. 11 alone.
    """
    expected = T_dc[obj] @ T_grasp_demo  # the grasp with Eq. 11 only
    return T_inv(expected) @ T_grasp_cap


def identity_alignment(keyposes: list[Keypose]) -> list[Keypose]:
    """The ``--no-align`` ablation: the demo keyposes unchanged."""
    return [Keypose(k.t, ArmState(k.left.T_world_tcp, k.left.gripper), ArmState(k.right.T_world_tcp, k.right.gripper)) for k in keyposes]


