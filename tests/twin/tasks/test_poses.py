"""The scripted grasp poses: side pinches approach from the arm's own side of the table."""

from __future__ import annotations
import numpy as np
from bidemosyn.twin.scene import build_scene
from bidemosyn.twin.tasks import get_task


def test_side_pinches_approach_from_the_arms_own_side_of_the_table():
    from bidemosyn.twin.tasks.poses import approach_y

    task = get_task("pouring")
    for platform, want in (("primary", 1.0), ("humanoid", -1.0)):
        scene = build_scene(task, platform=platform)
        assert [approach_y(scene, a) for a in ("left", "right")] == [want, want], platform
        grasp_dir = task.script(scene).keyposes[2].left.T_world_tcp[:3, 2]  # the pinch, TCP z
        assert np.allclose(grasp_dir, [0, want, 0], atol=1e-9), platform
