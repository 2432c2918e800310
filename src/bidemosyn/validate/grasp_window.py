"""Where an open or closing gripper may touch the objects its arm acts on (validation).

Around a grasp the gripper meets the object it grasps, and the validator must allow that;
elsewhere an open gripper must keep clear (an open finger sweeping through an object pushes
it in the twin). While the gripper is closed at an end of a segment (closing, holding,
opening) and on the retreat after a release any contact with those objects is allowed. On
the last approach (it closes at the keypose after next) the gripper is open and moves
toward the object: there the contact is allowed only at points inside the gap between its
open fingers at the grasp (:func:`~bidemosyn.robot.regions.gripper_gap`), the part of the
object it closes on. Allowing the whole object there would hide open finger pads pressing
the real object beside the grasp (e.g. the corner of a square bottle outside its collision
shape). An object the other gripper holds keeps the whole object: the cap that the right
arm twists off the bottle in the left hand is part of the bottle, whose shape spans the
narrow neck and cap at the body's width (the open fingers round the cap are inside it). So
does the retreat: in unscrew+pouring the cap is dropped into the mug, and the open fingers
leave the mug's (solid) collision shape, not the real hollow cup.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import NamedTuple

from ..demo import ARMS, Arm, Keypose
from ..robot.regions import Region, region_at


class GraspContacts(NamedTuple):
    """``pairs``: (gripper, object) allowed anywhere; ``regions``: (gripper, object, region
    (world frame)) allowed only at contact points inside the region."""

    pairs: list[tuple[str, str]]
    regions: list[tuple[str, str, Region]]


def grasp_contacts(keyposes: list[Keypose], k: int, acted: Mapping[str, list[str]],
                   gaps: Mapping[Arm, Region] | None = None,
                   straight: Callable[[Arm], bool] = lambda a: True,
                   held: Mapping[str, str | None] | None = None) -> GraspContacts:
    """The contacts of each arm's gripper with the objects it acts on (``acted``) allowed on
    segment ``k`` -> ``k + 1``, while its TCP moves straight there (``straight(arm)``): any
    contact when the gripper is closed at either end or retreats after a release; on the
    last approach to an object that the other arm does not hold (``held``: arm -> object),
    only inside its open fingers' gap ``gaps[arm]`` (TCP frame) at the keypose where it
    closes. Without ``gaps`` (a gripper with no two fingers) anywhere there too."""
    pairs: list[tuple[str, str]] = []
    regions: list[tuple[str, str, Region]] = []
    for a in ARMS:
        g0, g1 = keyposes[k].arm(a).gripper, keyposes[k + 1].arm(a).gripper
        approach = k + 2 < len(keyposes) and keyposes[k + 2].arm(a).gripper
        retreat = k > 0 and keyposes[k - 1].arm(a).gripper
        if not (g0 or g1 or approach or retreat) or not straight(a):
            continue
        named = [(f"{a.value}_gripper", o) for o in acted[a.value]]
        if g0 or g1 or not approach or gaps is None:
            pairs += named
            continue
        other = (held or {}).get(a.other.value)
        pairs += [(grip, o) for grip, o in named if o == other]
        at = region_at(gaps[a], keyposes[k + 2].arm(a).T_world_tcp)
        regions += [(grip, o, at) for grip, o in named if o != other]
    return GraspContacts(pairs, regions)
