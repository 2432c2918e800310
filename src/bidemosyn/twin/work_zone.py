"""A task's work zone: the table area under the objects that its demo holds in place in the world.

A demo's invariant blocks put the arms at the same world poses in every scene: the keyposes
anchored to the world, and those anchored to an object that is itself carried there (pouring's
bottle at the hovering mug's mouth). An object that such a keypose holds takes the same place
above the table in every scene, and an obstacle under it blocks every re-targeted demo alike:
alignment moves only the variable blocks. The twin keeps its distractors off this area, as an
operator keeps the place where the task is done clear.

:func:`work_zone` scripts the task on its demo scene and returns, per such keypose and held
object, the footprint of the object's box there: the convex hull (K, 2) of its eight corners
projected onto the table (world x, y, m).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..workcell import Workcell
from .tasks.base import Task


def _hull(points: np.ndarray) -> np.ndarray:
    """The convex hull (K, 2) of ``points`` (N, 2), counter-clockwise."""
    import cv2

    return cv2.convexHull(np.asarray(points, np.float32)).reshape(-1, 2).astype(float)


def _box_corners(size: np.ndarray, T_world_obj: np.ndarray) -> np.ndarray:
    """The eight corners (8, 3) (world, m) of a box of extents ``size`` (3,) centred on the
    origin of ``T_world_obj`` (4, 4), its edges along that frame's axes."""
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
    local = signs * np.asarray(size, float) / 2
    return local @ T_world_obj[:3, :3].T + T_world_obj[:3, 3]


def held_footprints(task: Task, scene) -> tuple[np.ndarray, ...]:
    """The footprints (K, 2) of the objects held at the world-placed keyposes of ``task``'s
    script on ``scene`` (see the module doc). An arm holds an object from the keypose its
    gripper closes at, anchored to that object, until it opens."""
    script = task.script(scene)
    out = []
    for side in ("left", "right"):
        held, T_tcp_obj, size = None, None, None
        was_closed = False
        for k, anchors in zip(script.keyposes, script.anchors):
            state = getattr(k, side)
            anchor = anchors[0 if side == "left" else 1]
            closed = state.gripper > 0
            if closed and not was_closed and anchor.kind == "object" and anchor.name in scene.objects:
                held = anchor.name
                T_tcp_obj = np.linalg.inv(state.T_world_tcp) @ scene.object_pose(held)
                size = np.asarray(scene.instance(held).size, float)
            elif not closed:
                held = None
            was_closed = closed
            if held is not None and not (anchor.kind == "object" and anchor.name == held):
                corners = _box_corners(size, state.T_world_tcp @ T_tcp_obj)
                out.append(_hull(corners[:, :2]))
    return tuple(out)


@lru_cache(maxsize=16)
def _zone(task_name: str, platform: str) -> tuple[np.ndarray, ...]:
    from .scene import build_scene
    from .tasks import get_task

    task = get_task(task_name)
    return held_footprints(task, build_scene(task, platform=platform))


def work_zone(task: Task, workcell: Workcell) -> tuple[np.ndarray, ...]:
    """The footprints (K, 2) (world x, y, m) of ``task``'s work zone on ``workcell`` (see the
    module doc), computed once per task and workcell file in a process."""
    return _zone(task.name, str(workcell.path))
