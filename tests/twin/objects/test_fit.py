"""Instances fitted to a gripper: the range a gripper holds, the one scale of a group, and
scaled instances that keep their proportions (every length multiplied, nothing else)."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.errors import ConfigError, InputError
from bidemosyn.perception.collision_shape import ROUND_MARGIN
from bidemosyn.twin.objects import INSTANCES, get_instance
from bidemosyn.twin.objects.fit import FitConfig, Grasp, GraspRange, fit_instances, fit_scale, grasp_range


def test_grasp_range_is_the_gap_of_the_closed_and_open_fingers_less_the_margins():
    cfg = FitConfig(squeeze=0.002, perception_error=0.0015)
    assert cfg.clearance() == pytest.approx(2 * (ROUND_MARGIN + 0.0015))
    assert cfg.clearance(0.001) == pytest.approx(2 * (ROUND_MARGIN + 0.0015 - 0.001))
    assert cfg.clearance(1.0) == 0.0  # never wider than the open fingers' gap
    assert grasp_range(0.0, 0.080, cfg, allowance=0.001) == GraspRange(0.002, 0.075)
    assert grasp_range(0.0, 0.0691, cfg) == GraspRange(0.002, 0.0621)
    assert grasp_range(0.016, 0.0577, cfg, allowance=0.001) == GraspRange(0.018, 0.0527)
    assert grasp_range(0.0, 0.075, allowance=0.001).most == 0.07  # rounded: a 70 mm bottle fits a 75 mm gripper
    assert grasp_range(0.0, 0.010, FitConfig(squeeze=0.004)).least == 0.004
    with pytest.raises(ConfigError, match="squeeze"):
        FitConfig(squeeze=-0.001)
    with pytest.raises(ConfigError, match="perception_error"):
        FitConfig(perception_error=-0.001)


@pytest.mark.parametrize("opening,allowance", [(0.0691, 0.0), (0.0577, 0.001), (0.080, 0.001)])
def test_the_open_fingers_pass_round_the_perceived_shape_of_the_widest_object_that_fits(opening: float, allowance: float):
    """The widest round object a gripper holds, perceived off by the perception error (wider
    by it on both sides, or shifted by it), has a collision shape (the validator's) that
    reaches no more than ``allowance`` past the open fingers' inner faces; a little wider and
    it would."""
    from bidemosyn.perception.collision_shape import collision_shape

    cfg = FitConfig()
    w = grasp_range(0.0, opening, cfg, allowance).most
    e = cfg.perception_error
    for size, shift in ((w + 2 * e, 0.0), (w, e), (w + e, e / 2)):
        T = np.eye(4)
        T[0, 3] = shift
        shape = collision_shape("cylinder", "upright", T, np.array([size, size, 0.15]))
        assert shape.shape == "cylinder"
        assert abs(shape.T_world_shape[0, 3]) + shape.size[0] / 2 <= opening / 2 + allowance + 1e-6
    wider = collision_shape("cylinder", "upright", np.eye(4), np.array([w + 2 * e + 0.001] * 2 + [0.15]))
    assert wider.size[0] / 2 > opening / 2 + allowance


def test_scale_is_exactly_one_where_every_grasp_fits():
    r = GraspRange(0.002, 0.075)
    assert fit_scale([Grasp("marker", 0.017, r), Grasp("cap", 0.022, r)]) == 1.0
    assert fit_scale([Grasp("bottle", 0.075, r)]) == 1.0  # the range's ends hold


def test_scale_is_the_factor_nearest_one_that_fits_the_whole_group():
    narrow_closing = GraspRange(0.018, 0.0527)
    other = GraspRange(0.0085, 0.0432)
    s = fit_scale([Grasp("marker", 0.016, narrow_closing), Grasp("cap", 0.022, other)])
    assert s == pytest.approx(0.018 / 0.016)
    small_opening = GraspRange(0.002, 0.0446)
    assert fit_scale([Grasp("bottle", 0.066, small_opening)]) == pytest.approx(0.0446 / 0.066)
    with pytest.raises(InputError, match="no one scale"):
        fit_scale([Grasp("a", 0.010, GraspRange(0.020, 0.030)), Grasp("b", 0.040, GraspRange(0.0, 0.030))])


def test_groups_share_one_scale_and_other_objects_keep_their_own():
    m, c, b = get_instance("marker_square"), get_instance("cap_round"), get_instance("bottle_round")
    r = GraspRange(0.018, 0.060)
    grasps = [Grasp("marker", m.grasp_width, r), Grasp("cap", c.grasp_width, r), Grasp("bottle", b.grasp_width, r)]
    out = fit_instances({"marker": m, "cap": c, "bottle": b}, grasps, [("marker", "cap")])
    s = 0.018 / 0.016
    assert out["marker"].body_r == pytest.approx(m.body_r * s) and out["cap"].bore_r == pytest.approx(c.bore_r * s)
    assert out["bottle"].grasp_width == pytest.approx(0.060)  # alone: scaled down into the opening
    alone = fit_instances({"marker": m, "cap": c}, grasps[:2])
    assert alone["cap"] is c and alone["marker"].grasp_width == pytest.approx(0.018)
    with pytest.raises(InputError, match="not in the scene"):
        fit_instances({"marker": m}, grasps[:1], [("marker", "cap")])


def test_fitting_instances_that_fit_returns_the_catalogue_objects_themselves():
    r = GraspRange(0.002, 0.075)
    inst = {"marker": get_instance("marker_round"), "cap": get_instance("cap_long")}
    out = fit_instances(inst, [Grasp(n, i.grasp_width, r) for n, i in inst.items()], [("marker", "cap")])
    assert all(out[n] is inst[n] for n in inst)


@pytest.mark.parametrize("name", sorted(INSTANCES))
def test_scaled_instances_multiply_every_length_and_keep_name_counts_and_stiffness(name: str):
    inst = INSTANCES[name]
    assert inst.scaled(1.0) is inst
    big = inst.scaled(1.5)
    assert big.name == inst.name and big.category == inst.category and big.colour == inst.colour
    assert big.size == pytest.approx(tuple(1.5 * v for v in inst.size), rel=0.03)  # a pump's stem keeps 12 mm
    if inst.grasp_width is not None:
        assert big.grasp_width == pytest.approx(1.5 * inst.grasp_width)
    for field in ("sides", "turns", "stiffness"):
        if hasattr(inst, field):
            assert getattr(big, field) == getattr(inst, field)
    with pytest.raises(ConfigError, match="positive"):
        inst.scaled(0.0)


def test_a_scaled_lying_bottle_scales_its_upright_bottle():
    lb = get_instance("lbottle_round").scaled(0.7)
    assert lb.upright.radius == pytest.approx(0.7 * get_instance("cbottle_round").radius)
    assert lb.size[1] == pytest.approx(0.7 * get_instance("lbottle_round").size[1])


def test_grasp_widths_are_the_parts_the_fingers_close_across():
    assert get_instance("marker_round").grasp_width == pytest.approx(2 * get_instance("marker_round").body_r)
    assert get_instance("mug_round").grasp_width == get_instance("mug_round").bar_w  # the handle's bar
    assert get_instance("spoon_round").grasp_width == get_instance("spoon_round").handle_w
    assert get_instance("pump_round").grasp_width is None  # pressed, not held
