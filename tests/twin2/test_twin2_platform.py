"""Every task's scene builds on the humanoid platform, and the table placement is one
transform in the workcell file."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import yaml  # noqa: E402

from bidemosyn.twin.sampler import sample_scenes  # noqa: E402
from bidemosyn.twin.scene import build_scene  # noqa: E402
from bidemosyn.twin.tasks import get_task, task_names  # noqa: E402
from bidemosyn.workcell import load_workcell  # noqa: E402


@pytest.mark.parametrize("name", task_names())
def test_every_task_scene_builds_on_the_humanoid(name):
    task = get_task(name)
    spec = sample_scenes(task, load_workcell("humanoid"), count=1, seed=3)[0]
    scene = build_scene(task, spec.instances, spec.placement, platform="humanoid")
    assert scene.workcell.name == "humanoid" and scene.model.camera("head_cam") is not None
    for obj, place in spec.placement.items():
        T = scene.object_pose(obj)
        assert np.hypot(T[0, 3] - place.x, T[1, 3] - place.y) < 0.01, obj
        assert T[2, 3] < scene.workcell.table_height + scene.objects[obj].instance.size[2]
    assert not task.check_success(scene)


def test_side_pinches_approach_from_the_arms_own_side_of_the_table():
    from bidemosyn.twin.tasks.poses import approach_y

    task = get_task("pouring")
    for platform, want in (("primary", 1.0), ("humanoid", -1.0)):
        scene = build_scene(task, platform=platform)
        assert [approach_y(scene, a) for a in ("left", "right")] == [want, want], platform
        grasp_dir = task.script(scene).keyposes[2].left.T_world_tcp[:3, 2]  # the pinch, TCP z
        assert np.allclose(grasp_dir, [0, want, 0], atol=1e-9), platform


def test_a_shifted_table_moves_the_table_and_the_demo_placement(tmp_path):
    from bidemosyn.workcell import resolve_workcell

    src = resolve_workcell("primary")
    doc = yaml.safe_load(src.read_text())
    doc["model"] = str(src.parent / doc["model"])
    doc["table"]["center"] = [0.03, -0.02, 0.01]
    doc["workspace"]["center"] = [0.03, -0.02]
    path = tmp_path / "workcell.yaml"
    path.write_text(yaml.safe_dump(doc))
    base, moved = build_scene("reorient"), build_scene("reorient", platform=str(path))
    d = moved.object_pose("spoon")[:3, 3] - base.object_pose("spoon")[:3, 3]
    assert d == pytest.approx([0.03, -0.02, 0.01], abs=2e-3)
    table = moved.model.geom("table").id
    assert moved.data.geom_xpos[table] == pytest.approx([0.03, -0.02, 0.01 - 0.02], abs=1e-9)
