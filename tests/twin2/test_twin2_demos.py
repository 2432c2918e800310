"""Each part-2 scripted demo succeeds in its default scene, judged by physical state only;
the untouched scene (and a wrong end state) is judged a failure."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from bidemosyn.twin.executor import execute  # noqa: E402
from bidemosyn.twin.scene import build_scene  # noqa: E402
from bidemosyn.twin.tasks import get_task  # noqa: E402

PART2 = ["inserting", "pressing", "reorient", "reorient+unscrew", "unscrew+pouring"]


@pytest.mark.parametrize("name", PART2)
def test_scripted_demo_succeeds_and_untouched_scene_does_not(name):
    task = get_task(name)
    scene = build_scene(task)
    assert not task.check_success(scene), "the initial scene must not count as done"
    script = task.script(scene)
    assert len(script.keyposes) == len(script.anchors) >= 5
    assert all(b.t > a.t for a, b in zip(script.keyposes, script.keyposes[1:])), "keypose times increase"
    res = execute(scene, script.keyposes)
    assert res.ok, res
    assert task.check_success(scene)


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


def test_pressing_needs_the_press_depth_and_the_cup_under_the_spout():
    from bidemosyn.twin.tasks.pressing import scene_pump

    task = get_task("pressing")
    scene = build_scene(task)
    script = task.script(scene)
    from bidemosyn.demo import Keypose

    no_cup = [Keypose(kp.t, script.keyposes[0].left, kp.right) for kp in script.keyposes]  # left arm stays away
    execute(scene, no_cup)
    pump = scene_pump(scene)
    assert pump.max_depth >= 0.008 and pump.emitted > 0, "the press dispensed"
    assert not task.check_success(scene), "drops on the table are not caught"
