"""What a planned detour may not do that its straight segment may (synthesis validation).

A colliding straight segment is re-planned (RRT-Connect). The plan is a motion the demo
never made, so three rules of the straight motion are tightened on it: a carried object may
tilt at most ``CARRY_TILT_MARGIN`` more than on the straight segment (a full bottle stays
upright), the task objects may not touch each other unless they touch at the detour's
ends (a pour, an insertion), and the detour keeps the workcell's ``validation.plan_clearance`` from the objects'
shapes unless its ends are closer: a plan hugs the shapes it avoids, and a shape is only
an estimate (an octagonal mug's corners stick out of its cylinder by 2 mm), so a plan that
grazes the shape can hit the real object.
"""

from __future__ import annotations

import numpy as np

CARRY_TILT_MARGIN = float(np.deg2rad(10.0))  # rad: how much more a planned detour may tilt a carried object than the straight segment it replaces


def before_plan(validator, object_pairs: list[tuple[str, str]], states: np.ndarray) -> None:
    """Before a plan replaces the straight segment ``states`` (M, dim): the carried objects'
    tilt bound (:func:`_limit_tilts`), and the task objects may not touch each other on the
    detour unless they touch at its ends (a pour, an insertion). The demo brings them
    together on its own straight motion; a detour is a motion the demo never made, and one
    that pushes a carried object into the other turns both in the grippers."""
    world = validator.world

    def ends_free() -> bool:
        return validator.valid(states[0]) and validator.valid(states[-1])

    _limit_tilts(world, validator.space, states)
    world.forbid_for_now(object_pairs)
    world.set_clearance(world.robot.workcell.validation.plan_clearance)
    if not ends_free():
        world.set_clearance(0.0)
    if not ends_free():
        world.forbid_for_now()


def _limit_tilts(world, space, states: np.ndarray) -> None:
    """Before a plan replaces the straight segment ``states`` (M, dim), bound each carried
    object's tilt to ``CARRY_TILT_MARGIN`` beyond the largest tilt of the straight motion:
    a detour carries a full bottle upright as the demo did, instead of tipping it over."""
    most: dict = {}
    for x in states:
        for a, t in world.carried_tilt(space.split(x)).items():
            most[a] = max(most.get(a, 0.0), t)
    for a, t in most.items():
        world.limit_tilt(a, t + CARRY_TILT_MARGIN)
