"""Clearance of an arm's motion from the scene's other task objects (twin ground truth).

The oracle uses it to choose the grasp yaw of an axially symmetric object
(:func:`bidemosyn.twin.oracle.retarget`): a candidate whose open fingers would sweep through
a neighbouring object (e.g. the mug standing next to the flask) is rejected. Each other
object is a convex hull of its collision geoms' bounding boxes in the world, in a
:class:`~bidemosyn.robot.collision.CollisionWorld` of the workcell's robot. Only contacts
with those hulls count here; self and table contacts are the robot-only check's business.
Evaluation only: the synthesis pipeline never sees these poses.
"""

from __future__ import annotations

import mujoco
import numpy as np

from ..demo import Arm
from ..robot.collision import CollisionWorld
from ..robot.model import geom_corners
from ..robot.obstacles import Obstacle
from .scene_model import Scene

SEGMENT_STEPS = 8   # joint-space samples per keypose segment (the executor moves in straight joint lines)


def object_hull_points(scene: Scene, name: str) -> np.ndarray:
    """World points (N, 3) whose convex hull contains every collision geom of object ``name``
    (its body and child bodies): the corners of each geom's bounding box, as it is now."""
    m, d = scene.model, scene.data
    root = m.body(scene.objects[name].body).id
    bodies = {b for b in range(m.nbody) if _descends(m, b, root)}
    pts = []
    for g in range(m.ngeom):
        if int(m.geom_bodyid[g]) not in bodies or (m.geom_contype[g] & 1) == 0:
            continue  # visual geoms, and the bit-1-only collisions of liquid particles
        pts.append(geom_corners(m, d, g))
    if not pts:
        raise ValueError(f"clearance: object {name!r} has no collision geoms")
    return np.concatenate(pts)


def _descends(m: mujoco.MjModel, b: int, root: int) -> bool:
    while b > 0:
        if b == root:
            return True
        b = int(m.body_parentid[b])
    return False


class ObjectClearance:
    """Checks an arm's joint-space segments against the hulls of the scene's task objects
    other than ``exclude`` (the object the arm is about to grasp)."""

    def __init__(self, scene: Scene, robot, exclude: str):
        self.names = tuple(n for n in scene.objects if n != exclude)
        obstacles = [Obstacle.hull(n, object_hull_points(scene, n)) for n in self.names]
        self.world = CollisionWorld(robot, obstacles) if obstacles else None

    def segment_clear(self, arm: str, q0: np.ndarray, q1: np.ndarray, gripper: int,
                      steps: int = SEGMENT_STEPS) -> bool:
        """True when ``arm`` moving from ``q0`` to ``q1`` (6,) in a straight joint line, with
        its gripper open (0) or closed (1), touches none of the other objects."""
        if self.world is None:
            return True
        self.world.set_gripper(Arm(arm), float(gripper))
        for s in np.linspace(0.0, 1.0, steps + 1)[1:]:
            report = self.world.check({Arm(arm): q0 + s * (q1 - q0)})
            if any(a in self.names or b in self.names for a, b in report.pairs):
                return False
        return True
