"""reorient: the handover keeps the spoon in the air; the checker wants it left concave up."""

from __future__ import annotations
import numpy as np
from bidemosyn.twin.executor import execute
from bidemosyn.twin.scene import build_scene
from bidemosyn.twin.tasks import get_task


def test_reorient_handover_keeps_the_spoon_in_the_air():
    """Between the right arm opening and the left arm placing, the spoon stays high (no drop)."""
    task = get_task("reorient")
    scene = build_scene(task)
    script = task.script(scene)
    heights = []
    execute(scene, script.keyposes, on_keypose=lambda k, s: heights.append(s.object_pose("spoon")[2, 3]))
    open_right = next(k for k, kp in enumerate(script.keyposes) if k and kp.right.gripper == 0
                      and script.keyposes[k - 1].right.gripper == 1)
    assert min(heights[open_right:open_right + 3]) > 0.15
    assert task.check_success(scene)


def test_reorient_checker_rejects_a_spoon_left_concave_down():
    task = get_task("reorient")
    scene = build_scene(task)
    scene.settle(1.0)
    assert not task.check_success(scene)
    # the same spoon turned concave-up by hand (test only) is accepted once it rests
    from bidemosyn.geometry import R_to_quat, rot_x

    adr = scene.model.jnt_qposadr[scene.model.joint("spoon_free").id]
    scene.data.qpos[adr + 2] += 0.004
    scene.data.qpos[adr + 3:adr + 7] = R_to_quat(rot_x(np.pi) @ scene.object_pose("spoon")[:3, :3])
    scene.settle(1.0)
    assert task.check_success(scene)
