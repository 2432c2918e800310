import numpy as np
import pytest

from bidemosyn.errors import InputError, UnknownNameError
from bidemosyn.twin.sampler import sample_scenes
from bidemosyn.twin.tasks import get_task
from bidemosyn.workcell import load_workcell

WC = load_workcell("primary")


def test_all_cells_covers_every_cell_and_orientation_once():
    task = get_task("plugpen")
    specs = sample_scenes(task, WC, all_cells=True, seed=0)
    assert len(specs) == task.grid.cells * len(task.orientations_deg)
    pairs = {(s.cell, s.orientations["marker"]) for s in specs}
    assert len(pairs) == len(specs)


@pytest.mark.parametrize("name", ["plugpen", "pouring"])
def test_two_object_tasks_keep_each_object_in_its_half_of_the_workspace(name):
    task = get_task(name)
    specs = sample_scenes(task, WC, count=40, seed=3)
    half = np.array(WC.workspace.size) / 2
    for s in specs:
        for o in task.objects:
            p = s.placement[o.name]
            assert abs(p.x) <= half[0] and abs(p.y) <= half[1]
            assert (p.x < 0) if o.side == "left" else (p.x > 0)


def test_orientation_varies_only_where_the_task_randomises_it():
    yaws = {p.yaw for s in sample_scenes(get_task("plugpen"), WC, count=30, seed=1) for p in s.placement.values()}
    assert len(yaws) > 1 and max(abs(y) for y in yaws) <= np.deg2rad(30) + 1e-9
    for name in ("pouring", "unscrew"):
        specs = sample_scenes(get_task(name), WC, count=10, seed=1)
        assert {p.yaw for s in specs for p in s.placement.values()} == {0.0}


def test_positions_jitter_within_the_cell_tolerance_and_seeds_reproduce():
    task = get_task("unscrew")
    a = sample_scenes(task, WC, all_cells=True, seed=5, jitter=0.005)
    b = sample_scenes(task, WC, all_cells=True, seed=5, jitter=0.005)
    c = sample_scenes(task, WC, all_cells=True, seed=6, jitter=0.005)
    assert a == b and a != c
    centres = task.grid.centres(WC.workspace)
    for s in a:
        p = s.placement["bottle"]
        assert np.all(np.abs(np.array([p.x, p.y]) - centres[s.cell]) <= 0.005 + 1e-12)


def test_splits_draw_only_their_instances():
    task = get_task("pouring")
    for split in ("id", "ood"):
        for s in sample_scenes(task, WC, split, count=20, seed=2):
            for o in task.objects:
                assert s.instances[o.name] in o.split(split)


def test_bad_arguments_raise_input_errors():
    task = get_task("unscrew")
    with pytest.raises(InputError):
        sample_scenes(task, WC, count=3, all_cells=True)
    with pytest.raises(InputError):
        sample_scenes(task, WC, count=0)
    with pytest.raises(UnknownNameError, match="id, ood"):
        sample_scenes(task, WC, "train", count=2)


SECOND_TASKS = ["inserting", "pressing", "reorient", "reorient+unscrew", "unscrew+pouring"]


@pytest.mark.parametrize("name", SECOND_TASKS)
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
