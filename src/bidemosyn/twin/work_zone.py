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

from ..geometry import T_inv, box_corners
from ..workcell import Workcell
from .tasks.base import Task


def _hull(points: np.ndarray) -> np.ndarray:
    """The convex hull (K, 2) of ``points`` (N, 2), counter-clockwise."""
    import cv2

    return cv2.convexHull(np.asarray(points, np.float32)).reshape(-1, 2).astype(float)


def held_footprints(task: Task, scene) -> tuple[np.ndarray, ...]:
    """The footprints (K, 2) of the objects held at the world-placed keyposes of ``task``'s
    script on ``scene`` (see the module doc). An arm holds an object from the keypose its
    gripper closes at, anchored to that object, until it opens."""
    script = task.script(scene)
    out = []
    for side in ("left", "right"):
        held, T_tcp_obj, half = None, None, None
        was_closed = False
        for k, anchors in zip(script.keyposes, script.anchors):
            state = getattr(k, side)
            anchor = anchors[0 if side == "left" else 1]
            closed = state.gripper > 0
            if closed and not was_closed and anchor.kind == "object" and anchor.name in scene.objects:
                held = anchor.name
                T_tcp_obj = T_inv(state.T_world_tcp) @ scene.object_pose(held)
                half = np.asarray(scene.instance(held).size, float) / 2
            elif not closed:
                held = None
            was_closed = closed
            if held is not None and not (anchor.kind == "object" and anchor.name == held):
                T = state.T_world_tcp @ T_tcp_obj
                out.append(_hull(box_corners(np.zeros(3), half, T[:3, :3], T[:3, 3])[:, :2]))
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
