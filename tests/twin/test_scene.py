"""Scene building: objects settle on the table at their placement, arms start at home, on
every platform and a shifted table."""

import numpy as np
import pytest

from bidemosyn.errors import InputError
from bidemosyn.twin.scene import ObjectPlacement, build_scene
from bidemosyn.twin.tasks import get_task
import yaml
from bidemosyn.twin.sampler import sample_scenes
from bidemosyn.twin.tasks import task_names
from bidemosyn.workcell import load_workcell


def test_objects_settle_resting_on_the_table_at_their_placement(make_scene):
    scene = make_scene("plugpen", placement={"marker": ObjectPlacement(-0.2, 0.1, 0.3)})
    for name, h in scene.objects.items():
        T = scene.object_pose(name)
        assert T[2, 3] == pytest.approx(h.instance.size[2] / 2, abs=0.002)  # on the table top (z = 0)
        assert T[2, 2] > 0.999  # upright / lying as designed, not tipped over
    T = scene.object_pose("marker")
    assert T[:2, 3] == pytest.approx([-0.2, 0.1], abs=0.002)
    assert np.arctan2(T[1, 0], T[0, 0]) == pytest.approx(0.3, abs=0.01)


def test_arms_start_at_home_with_open_grippers(make_scene):
    scene = make_scene("plugpen")
    for arm, cfg in scene.workcell.arms.items():
        assert scene.joints(arm) == pytest.approx(cfg.home, abs=0.02)
        assert scene.data.ctrl[scene.arms[arm].gripper] == 0


def test_pouring_scene_has_liquid_particles_inside_the_bottle(make_scene):
    scene = make_scene("pouring")
    p = scene.data.xpos[scene.particles]
    b = scene.objects["bottle"].instance
    T = scene.object_pose("bottle")
    assert len(p) >= 30
    assert np.all(np.hypot(*(p[:, :2] - T[:2, 3]).T) < b.inner_r)
    assert np.all(p[:, 2] < T[2, 3] + b.height / 2)


def test_wrong_instance_category_is_an_input_error():
    with pytest.raises(InputError, match="needs a marker_cap"):
        build_scene(get_task("plugpen"), {"cap": "bottle_round"})


SECOND_TASKS = ["inserting", "pressing", "reorient", "reorient+unscrew", "unscrew+pouring"]


@pytest.mark.parametrize("name", SECOND_TASKS)
def test_default_scene_settles_with_objects_on_the_table(name):
    scene = build_scene(name)
    for obj_name, handle in scene.objects.items():
        T = scene.object_pose(obj_name)
        assert T[2, 3] == pytest.approx(handle.instance.size[2] / 2, abs=4e-3), obj_name
        assert np.linalg.norm(T[:2, 3] - scene.placement[obj_name][:2]) < 5e-3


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
