from collections import defaultdict

import numpy as np
import pytest

from bidemosyn.errors import UnknownNameError
from bidemosyn.twin.objects import INSTANCES, Bottle, Marker, bottle_fill, by_category, get_instance
from bidemosyn.twin.tasks import get_task, task_names

CATEGORIES = ("marker", "marker_cap", "bottle", "mug", "capped_bottle")


@pytest.mark.parametrize("category", CATEGORIES)
def test_each_category_has_three_instances_differing_in_size_shape_and_colour(category):
    insts = by_category(category)
    assert len(insts) >= 3
    assert len({i.size for i in insts}) == len(insts)
    assert len({i.colour for i in insts}) == len(insts)
    assert len({i.sides for i in insts}) >= 2


def test_colour_never_identifies_a_category():
    categories_of = defaultdict(set)
    for inst in INSTANCES.values():
        categories_of[inst.colour].add(inst.category)
    # every colour used by one category's instance is also used by another category
    assert all(len(c) >= 2 for c in categories_of.values()), dict(categories_of)


def test_unknown_instance_lists_valid_names():
    with pytest.raises(UnknownNameError, match="marker_round"):
        get_instance("marker_gold")


def test_invalid_geometry_is_rejected_with_a_named_field():
    with pytest.raises(ValueError, match="tip_r"):
        Marker("bad", 0, 0.005, 0.1, 0.006, 0.02, "red")
    with pytest.raises(ValueError, match="80 mm gripper"):
        Bottle("wide", 12, 0.05, 0.003, 0.15, "red")


def test_bottle_fill_stays_inside_the_bottle_and_fills_three_quarters():
    b = get_instance("bottle_round")
    p = bottle_fill(b, 0.0075, 0.75, 1000)
    assert len(p) > 20
    assert np.all(np.hypot(p[:, 0], p[:, 1]) + 0.0075 <= b.inner_r + 1e-9)
    assert p[:, 2].min() - 0.0075 >= -b.height / 2 + b.wall - 1e-9
    assert p[:, 2].max() <= -b.height / 2 + 0.75 * b.height
    d = np.linalg.norm(p[:, None] - p[None], axis=-1) + np.eye(len(p))
    assert d.min() >= 2 * 0.0075  # no two particles start interpenetrating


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
