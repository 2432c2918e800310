"""Part-2 instances: categories with id/ood splits that differ in size, shape and colour."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from bidemosyn.twin.objects import Cup, Spoon, get_instance  # noqa: E402
from bidemosyn.twin.sampler import sample_scenes  # noqa: E402
from bidemosyn.twin.scene import build_scene  # noqa: E402
from bidemosyn.twin.tasks import get_task, task_names  # noqa: E402
from bidemosyn.workcell import load_workcell  # noqa: E402

PART2 = ["inserting", "pressing", "reorient", "reorient+unscrew", "unscrew+pouring"]


def test_part2_tasks_are_registered_under_their_cli_names():
    assert set(PART2) <= set(task_names())


@pytest.mark.parametrize("name", PART2)
def test_every_category_has_three_instances_differing_in_size_shape_and_colour(name):
    for obj in get_task(name).objects:
        insts = [get_instance(n) for n in obj.id + obj.ood]
        assert len(insts) >= 3 and obj.ood and not set(obj.id) & set(obj.ood)
        assert {i.category for i in insts} == {obj.category}
        assert len({tuple(np.round(i.size, 4)) for i in insts}) == len(insts)
        assert len({i.colour for i in insts}) >= 3
        shapes = {getattr(i, "sides", None) for i in insts} | {getattr(get_instance(i.bottle), "sides", None)
                                                              for i in insts if hasattr(i, "bottle")}
        assert len(shapes - {None}) >= 2, f"{obj.name}: instances should differ in shape"


def test_instance_validation_names_the_instance():
    with pytest.raises(ValueError, match="spoon_bad.*handle"):
        Spoon("spoon_bad", 4, 0.02, 0.01, 0.003, 0.15, 0.05, 0.02, "red")
    with pytest.raises(ValueError, match="cup_fat"):
        Cup("cup_fat", 12, 0.04, 0.003, 0.08, "red")


@pytest.mark.parametrize("name", PART2)
def test_sampler_varies_only_position_and_randomised_yaw(name):
    task, wc = get_task(name), load_workcell("primary")
    specs = sample_scenes(task, wc, "ood", count=6, seed=2)
    for spec in specs:
        for obj in task.objects:
            assert spec.instances[obj.name] in obj.ood
            place = spec.placement[obj.name]
            region = task.grid.region(wc.workspace, obj.side)
            assert region.contains(np.array([place.x, place.y]))
            yaws = {obj.demo.yaw + np.deg2rad(d) for d in task.orientations_deg}
            assert min(abs(place.yaw - y) for y in yaws) < 1e-9
    if not task.randomises_orientation:
        assert {p.yaw for s in specs for p in s.placement.values()} == {0.0}


@pytest.mark.parametrize("name", PART2)
def test_default_scene_settles_with_objects_on_the_table(name):
    scene = build_scene(name)
    for obj_name, handle in scene.objects.items():
        T = scene.object_pose(obj_name)
        assert T[2, 3] == pytest.approx(handle.instance.size[2] / 2, abs=4e-3), obj_name
        assert np.linalg.norm(T[:2, 3] - scene.placement[obj_name][:2]) < 5e-3


@pytest.mark.parametrize("name", PART2)
def test_task_yaml_carries_category_knowledge_only(name):
    doc = get_task(name).task_yaml()
    assert doc["format"] == "bidemosyn.task/1" and doc["task"] == name
    for obj in get_task(name).objects:
        assert doc["objects"][obj.name] == {"category": obj.category, "symmetry": obj.symmetry, "rests": obj.rests}
