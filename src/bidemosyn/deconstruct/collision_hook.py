"""The demo's workcell for the deconstruction: its reach check and the collision hook."""

from __future__ import annotations

from typing import NamedTuple

from . import CollisionFree, always_free
from ..demo import Demonstration
from ..workcell import load_named_workcell
from .inputs import check_reach


class CollisionHook(NamedTuple):
    """The collision hook for Eq. 6 and, when it is the always-free one, a ``note`` saying why."""

    hook: CollisionFree
    note: str | None = None


def collision_hook_for(demo: Demonstration) -> CollisionHook:
    """The workcell's collision hook for Eq. 6, after checking every TCP of the demo against
    its arm's reach (:func:`~.inputs.check_reach`).

    The demo names its workcell: one that cannot be loaded (a missing or broken file, an
    unknown name) is an :class:`~bidemosyn.errors.InputError`, as in every command. Only a
    robot stack that cannot be imported (a missing optional package) gives the always-free
    hook and a note saying why.
    """
    wc = load_named_workcell(demo.workcell, demo.path / "demo.json" if demo.path is not None else None)
    try:  # the robot stack is imported here: if it cannot load, only the check is off
        from ..robot import RobotModel, make_collision_free_hook  # type: ignore[attr-defined]
    except ImportError as exc:
        return CollisionHook(always_free, f"AEPs without collision check ({exc})")
    robot = RobotModel.from_workcell(wc)
    check_reach(demo, robot)
    return CollisionHook(make_collision_free_hook(robot))
