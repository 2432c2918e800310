"""What a planned detour may not do that its straight segment may (synthesis validation).

A colliding straight segment is re-planned (RRT-Connect). A carried object may tilt at most
``CARRY_TILT_MARGIN`` more than at the segment's ends, on the straight segment (a wrist
rolling a full turn through its range spills the bottle it pinches) and on a plan (a full
bottle stays upright). The plan is a motion the demo never made, so two more rules of the
straight motion are tightened on it: the task objects may not touch each other unless they touch at the detour's
ends (a pour, an insertion), and the detour keeps the workcell's ``validation.plan_clearance`` from the objects'
shapes unless its ends are closer: a plan hugs the shapes it avoids, and a shape is only
an estimate (an octagonal mug's corners stick out of its cylinder by 2 mm), so a plan that
grazes the shape can hit the real object.

A carried upright object (a container) that either end of the segment tilts more than
``CARRY_TILT_MARGIN`` from upright is being poured: its contents stream from its mouth,
and only the demo's own motion, the straight segment, keeps the stream where the demo
poured it (:func:`pours`). No detour replaces such a segment: a plan that swings a tilted
bottle round a wrist flip empties it beside the mug.

A carried object may touch the table (a placing, a lift-off), but on a detour whose ends
both hold it more than ``plan_clearance`` above the table it goes no lower than the lower
end (a plan that lowered a hovering mug onto the table beside the pour pulled it out of the
fingers). A detour that lifts it
off the table and above ``plan_clearance`` may not bring it back within ``plan_clearance``
of the table and lift it again (:func:`returns_to_table`): such a plan drags the object, and the fingers
round it, along the table top (a Panda turning its wrist onto another IK branch right after
a grasp next to its base lifts the marker 0.12 m, swings the hand back down and scrapes it
and a finger along the table).
"""

from __future__ import annotations

from collections.abc import Collection

import numpy as np

from ..demo import ARMS
from ..geometry import BOX_CORNER_SIGNS, transform_points
from ..robot.path import interpolate

HEIGHT_TOL = 1e-6  # m: rounding of an end's own height, which must pass its own limit
CARRY_TILT_MARGIN = float(np.deg2rad(10.0))  # rad: how much more a planned detour may tilt a carried object than the straight segment it replaces


def before_plan(validator, object_pairs: list[tuple[str, str]], states: np.ndarray) -> None:
    """Before a plan replaces the straight segment ``states`` (M, dim): the task objects may
    not touch each other on the detour unless they touch at its ends (a pour, an
    insertion). The demo brings them together on its own straight motion; a detour is a
    motion the demo never made, and one that pushes a carried object into the other turns
    both in the grippers. The carried objects' tilt bound of the straight segment
    (:func:`limit_carried_tilts` of its ends, set before the segment is checked) holds on
    the plan too: a detour carries a full bottle upright."""
    world = validator.world

    def ends_free() -> bool:
        return validator.valid(states[0]) and validator.valid(states[-1])

    world.forbid_for_now(object_pairs)
    clearance = world.robot.workcell.validation.plan_clearance
    world.set_clearance(clearance)
    _limit_heights(validator, states, clearance)
    if not ends_free():
        for a in ARMS:
            world.limit_height(a, None)
        world.set_clearance(0.0)
    if not ends_free():
        world.forbid_for_now()


def _limit_heights(validator, states: np.ndarray, clearance: float) -> None:
    """Before a plan replaces the straight segment ``states`` (M, dim): a carried object
    that both ends hold more than ``clearance`` (m) above the table goes no lower than the
    lower of its two end heights on the detour. A plan is free to dip; a hovering mug,
    which the fingers let hang lower than the validator carries it, then meets the table
    and turns in the hand."""
    world = validator.world
    ends = [carried_heights(validator, x) for x in (states[0], states[-1])]
    table = world.robot.workcell.table_height
    for a in ARMS:
        held = world.attached[a]
        if held is None:
            continue
        low = min(ends[0][held[0]], ends[1][held[0]])
        if low > clearance:
            world.limit_height(a, table + low - HEIGHT_TOL)


def _carried_boxes(world):
    """(arm, name, T_tcp_obj (4, 4), box corners (8, 3) in the object frame, m) of each
    object an arm carries."""
    for a in ARMS:
        held = world.attached[a]
        if held is not None:
            name, T_tcp_obj = held
            yield a, name, T_tcp_obj, BOX_CORNER_SIGNS * np.asarray(world.obstacles[name].half_size, float)


def carried_heights(validator, x: np.ndarray) -> dict[str, float]:
    """{name: metres} the lowest corner of each carried object's box (as the world carries
    it) above the table top at the stacked joints ``x`` (dim,)."""
    world = validator.world
    robot = world.robot
    out = {}
    for a, name, T_tcp_obj, box in _carried_boxes(world):
        T = robot.fk(a, validator.space.split(x)[a]) @ T_tcp_obj
        out[name] = float(transform_points(T, box)[:, 2].min()) - robot.workcell.table_height
    return out


def limit_carried_tilts(world, space, x0: np.ndarray, x1: np.ndarray, names: Collection[str] | None = None) -> None:
    """Bound each carried object's tilt on the motion between ``x0`` and ``x1`` (dim,) to
    ``CARRY_TILT_MARGIN`` beyond the larger of its tilts at the two ends; with ``names``,
    only those objects' (the ones that rest upright), the others free to turn. The demo's
    motions tilt a container from one keypose's tilt to the next (a pour); a straight
    joint move that rolls it through more on the way spills it (a wrist turning a full
    turn onto the other end of its range, rolling a pinched bottle upside down and back)."""
    for a, t in _end_tilts(world, space, x0, x1, names).items():
        world.limit_tilt(a, t + CARRY_TILT_MARGIN)


def pours(world, space, x0: np.ndarray, x1: np.ndarray, names: Collection[str] | None = None) -> bool:
    """True when an object carried between the stacked joints ``x0`` and ``x1`` (dim,) (with
    ``names``, one of those: the objects that rest upright) is tilted more than
    ``CARRY_TILT_MARGIN`` from world up at either end: a container the demo pours from
    there, whose segment no detour may replace."""
    return any(t > CARRY_TILT_MARGIN for t in _end_tilts(world, space, x0, x1, names).values())


def _end_tilts(world, space, x0: np.ndarray, x1: np.ndarray, names: Collection[str] | None) -> dict:
    """{arm: rad} the larger of the tilts from world up, at the stacked joints ``x0`` and
    ``x1`` (dim,), of the object each arm carries; with ``names``, only those objects'."""
    most: dict = {}
    for x in (x0, x1):
        for a, t in world.carried_tilt(space.split(x)).items():
            most[a] = max(most.get(a, 0.0), t)
    return {a: t for a, t in most.items()
            if names is None or (world.attached[a] is not None and world.attached[a][0] in names)}


def returns_to_table(validator, path: np.ndarray) -> bool:
    """True when a carried object (its box, as the world carries it) that the planned
    ``path`` (P, dim) lifts off the table (it starts within the workcell's
    ``validation.plan_clearance`` of the table top) rises above that clearance and then
    comes back within it before rising above it again. The run from the path's end (a
    placing) may be lower, and an object that starts in the air keeps the rule of every
    carried object (it may touch the table)."""
    world = validator.world
    robot = world.robot
    clearance = robot.workcell.validation.plan_clearance
    table = robot.workcell.table_height
    states = np.concatenate([interpolate(path[i], path[i + 1], validator.planner.resolution)[:-1]
                             for i in range(len(path) - 1)] + [path[-1:]])
    for a, _, T_tcp_obj, box in _carried_boxes(world):
        h = np.array([transform_points(robot.fk(a, validator.space.split(x)[a]) @ T_tcp_obj, box)[:, 2].min()
                      for x in states]) - table
        above = np.flatnonzero(h > clearance)
        if h[0] <= clearance and len(above) and np.any(h[above[0]:above[-1] + 1] <= clearance):
            return True
    return False
