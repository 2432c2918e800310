"""Atomic execution primitives (Eq. 6): the minimal motion units of an arm in a block."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import NamedTuple

from ..demo import Arm, ArmState, Keypose
from .params import DeconstructionParams
from .motion import state_distance

CollisionFree = Callable[[Arm, Sequence[ArmState]], bool]
"""Hook of Eq. 6: True when the arm's motion through these states is collision-free.

The robot model (``bidemosyn.robot``) provides one; without it every motion is accepted.
"""


def always_free(arm: Arm, states: Sequence[ArmState]) -> bool:
    """The default hook when no robot model is at hand."""
    return True


class AEP(NamedTuple):
    """One primitive: ``arm`` goes from keypose ``first`` to ``last`` (inclusive indices)."""

    arm: str
    first: int
    last: int
    type: str  # "move" | "grasp" | "release"

    def to_json(self) -> dict:
        return {"arm": self.arm, "keyposes": [self.first, self.last], "type": self.type}


def arm_aeps(
    keyposes: Sequence[Keypose],
    arm: Arm,
    first: int,
    last: int,
    params: DeconstructionParams,
    collision_free: CollisionFree = always_free,
) -> list[AEP]:
    """Split ``arm``'s motion over keyposes ``first..last`` into AEPs.

    Greedy from the start: an AEP ends at the first keypose whose distance from its start
    reaches γ, unless that would exceed T_max or fail the collision hook, in which case it
    ends one keypose earlier (never shorter than one transition). A gripper switch is its
    own AEP. A trailing motion below γ joins the previous AEP.
    """
    states = [k.arm(arm) for k in keyposes]
    out: list[AEP] = []
    i = first
    while i < last:
        if states[i + 1].gripper != states[i].gripper:
            kind = "grasp" if states[i + 1].gripper else "release"
            out.append(AEP(arm.value, i, i + 1, kind))
            i += 1
            continue
        j = i + 1
        while (
            j < last
            and state_distance(states[i], states[j], params) < params.gamma
            and states[j + 1].gripper == states[j].gripper
            and keyposes[j + 1].t - keyposes[i].t <= params.t_max
            and collision_free(arm, states[i : j + 2])
        ):
            j += 1
        short = state_distance(states[i], states[j], params) < params.gamma
        if short and out and out[-1].type == "move" and out[-1].last == i:
            out[-1] = out[-1]._replace(last=j)
        else:
            out.append(AEP(arm.value, i, j, "move"))
        i = j
    return [a for a in out if state_distance(states[a.first], states[a.last], params) > params.zeta or a.type != "move"]
