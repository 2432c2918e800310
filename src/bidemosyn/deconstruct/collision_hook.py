"""Optional inputs of the deconstruction: the collision hook from the demo's workcell."""

from __future__ import annotations

from typing import NamedTuple

from . import CollisionFree, always_free
from ..demo import Demonstration
from ..errors import BiDemoSynError
from ..workcell import load_workcell


class CollisionHook(NamedTuple):
    """The collision hook for Eq. 6 and, when it is the always-free one, a ``note`` saying why."""

    hook: CollisionFree
    note: str | None = None


def collision_hook_for(demo: Demonstration) -> CollisionHook:
    """The workcell's collision hook for Eq. 6, or the always-free hook and a note saying why.

    Deconstruction needs only ``demo.json``: a workcell that cannot be loaded never makes it
    fail, it only disables the collision check.
    """
    try:  # the robot stack is imported here: if it cannot load, only the check is off
        from ..robot import make_collision_free_hook  # type: ignore[attr-defined]

        wc = load_workcell(demo.workcell)
    except (ImportError, BiDemoSynError) as exc:
        return CollisionHook(always_free, f"AEPs without collision check ({exc})")
    return CollisionHook(make_collision_free_hook(wc))
