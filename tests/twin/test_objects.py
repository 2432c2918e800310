"""The twin's object instances: three per category differing in size, shape and colour,
validated geometry, named look-up."""

from collections import defaultdict

import numpy as np
import pytest

from bidemosyn.errors import UnknownNameError
from bidemosyn.twin.objects import INSTANCES, Bottle, Marker, bottle_fill, by_category, get_instance
from bidemosyn.twin.tasks import get_task
from bidemosyn.twin.objects import Cup
from bidemosyn.twin.objects import Spoon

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
    with pytest.raises(ValueError, match="wider than the gripper can hold"):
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


SECOND_TASKS = ["inserting", "pressing", "reorient", "reorient+unscrew", "unscrew+pouring"]


@pytest.mark.parametrize("name", SECOND_TASKS)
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
