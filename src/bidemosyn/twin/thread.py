"""The thread of a capped bottle: rotation coupled to rise until the thread runs out.

While engaged, five joint equality constraints hold the cap coaxial on the neck and make it
rise ``pitch`` per counter-clockwise turn. When the cap has risen ``turns * pitch`` the
thread has run out: the constraints are released for good and the cap is a free body that
only contact and friction move. This is the physics of the bottle, applied on every
simulation step; the executor never calls it.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import mujoco
import numpy as np

from .objects import CappedBottle, ObjectHandle


class Thread(NamedTuple):
    """Compiled ids of one cap's thread. ``length`` is the rise (m) at which it runs out."""

    eq_ids: np.ndarray
    qadr_rise: int
    qadr_turn: int
    length: float


def find_thread(model: Any, handle: ObjectHandle) -> Thread:
    """The thread of a capped-bottle object in a compiled model."""
    inst = getattr(handle.instance, "upright", handle.instance)  # a lying bottle's upright instance
    if not isinstance(inst, CappedBottle):
        raise TypeError(f"object {handle.name!r} is a {inst.category}, not a capped_bottle")
    eq_ids = np.array([
        mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, f"{handle.name}_thread_{j}")
        for j in ("slide_x", "slide_y", "hinge_x", "hinge_y", "slide_z")
    ])
    qadr = {k: int(model.jnt_qposadr[model.joint(v).id]) for k, v in handle.joints.items()}
    return Thread(eq_ids, qadr["slide_z"], qadr["hinge_z"], inst.turns * inst.pitch)


def engaged(data: Any, thread: Thread) -> bool:
    return bool(np.all(data.eq_active[thread.eq_ids]))


def turns(data: Any, thread: Thread) -> float:
    """Counter-clockwise turns of the cap from its seat (viewed from above)."""
    return float(data.qpos[thread.qadr_turn] / (2 * np.pi))


def update_thread(data: Any, thread: Thread) -> None:
    """Release the thread once the cap has risen its full length (idempotent)."""
    if data.qpos[thread.qadr_rise] >= thread.length - 1e-5:
        data.eq_active[thread.eq_ids] = 0
