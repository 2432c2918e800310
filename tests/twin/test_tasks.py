"""The task registry and the tasks' scripts: each scripted demo succeeds in its default
scene, judged by physical state only, and the untouched scene is judged a failure; task
names, splits and task.yaml contents."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest  # noqa: E402

from bidemosyn.twin.executor import execute  # noqa: E402
from bidemosyn.twin.scene import build_scene  # noqa: E402
from bidemosyn.twin.tasks import get_task  # noqa: E402
from bidemosyn.twin.tasks import task_names
from bidemosyn.errors import UnknownNameError
from bidemosyn.twin.objects import get_instance

SECOND_TASKS = ["inserting", "pressing", "reorient", "reorient+unscrew", "unscrew+pouring"]


@pytest.mark.parametrize("name", SECOND_TASKS)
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


def test_the_second_task_set_is_registered_under_its_cli_names():
    assert set(SECOND_TASKS) <= set(task_names())


@pytest.mark.parametrize("name", SECOND_TASKS)
def test_task_yaml_carries_category_knowledge_only(name):
    doc = get_task(name).task_yaml()
    assert doc["format"] == "bidemosyn.task/1" and doc["task"] == name
    for obj in get_task(name).objects:
        assert doc["objects"][obj.name] == {"category": obj.category, "symmetry": obj.symmetry, "rests": obj.rests}


@pytest.mark.parametrize("name", ["plugpen", "pouring", "unscrew"])
def test_tasks_declare_disjoint_id_and_ood_splits_of_matching_category(name):
    task = get_task(name)
    for obj in task.objects:
        assert obj.id and obj.ood and not set(obj.id) & set(obj.ood)
        assert all(get_instance(i).category == obj.category for i in obj.id + obj.ood)


def test_unknown_task_lists_valid_names():
    assert {"plugpen", "pouring", "unscrew"} <= set(task_names())
    with pytest.raises(UnknownNameError, match="plugpen, pouring, pressing"):
        get_task("juggling")
