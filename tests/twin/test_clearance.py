"""The oracle's grasp yaw keeps the open fingers clear of a neighbouring object (twin/clearance.py)."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from bidemosyn.twin.clearance import ObjectClearance, object_hull_points  # noqa: E402
from bidemosyn.twin.executor import ik_solver  # noqa: E402
from bidemosyn.twin.objects import get_instance  # noqa: E402
from bidemosyn.twin.scene import ObjectPlacement, build_scene  # noqa: E402
from bidemosyn.twin.tasks import get_task  # noqa: E402

TASK = get_task("unscrew+pouring")
# the flask and the mug in the two cells next to the centre line (cells 11 and 9 of the grid)
SIDE_BY_SIDE = {"bottle": ObjectPlacement(-0.056, 0.052, 0.0), "mug": ObjectPlacement(0.054, 0.050, 0.0)}


def test_hull_points_enclose_the_object_and_only_it():
    scene = build_scene(TASK)
    pts = object_hull_points(scene, "mug")
    m = get_instance(scene.instances["mug"])
    centre = scene.object_pose("mug")[:3, 3]
    assert np.all(np.abs(pts[:, :2] - centre[:2]).max(axis=0) <= np.array(m.size[:2]) / 2 + 1e-3)
    assert pts[:, 2].min() < 0.005 and pts[:, 2].max() > m.height - 0.005


def test_a_segment_through_the_mug_is_not_clear_and_one_above_it_is():
    scene = build_scene(TASK, placement=SIDE_BY_SIDE)
    solver = ik_solver(scene)
    clear = ObjectClearance(scene, solver.robot, exclude="bottle")
    mug = scene.object_pose("mug")[:3, 3]
    q = scene.joints("left")
    hover = solver.solve("left", _down(mug + [0, 0, 0.30]), q).q
    inside = solver.solve("left", _down(mug + [0, 0, 0.05]), hover).q
    assert clear.segment_clear("left", q, np.asarray(hover), 0)
    assert not clear.segment_clear("left", np.asarray(hover), np.asarray(inside), 0)


def _down(p):
    from bidemosyn.twin.tasks.poses import down

    return down("left", np.asarray(p, float))


