"""A mug handle candidate against the demo's handle width (perception/handle.py)."""

import numpy as np
import pytest

from bidemosyn.perception.handle import across_width, handle_width_limit, seen_handle_width
from bidemosyn.perception.orientation import ambiguous_orientation
from bidemosyn.perception.pose import UprightFit, _prism_handle
from bidemosyn.perception.spec import ObjectEstimate


def _strip(rng, x0, x1, y0, y1, z0, z1, n):
    return np.column_stack([rng.uniform(x0, x1, n), rng.uniform(y0, y1, n), rng.uniform(z0, z1, n)])


def test_seen_handle_width_is_the_handle_bar_across_its_direction():
    """A 118 mm long box on an 88 mm cup: the points past the wall (x > -59 + 88 mm) are
    the handle's, 12 mm across; the cup's own points (88 mm across) do not count."""
    rng = np.random.default_rng(0)
    cup = _strip(rng, -0.059, 0.029, -0.044, 0.044, -0.045, 0.045, 2000)
    bar = _strip(rng, 0.036, 0.059, -0.006, 0.006, -0.02, 0.03, 200)
    w = seen_handle_width(np.vstack([cup, bar]), np.array([0.118, 0.088, 0.09]), 0.006)
    assert w == pytest.approx(0.9 * 0.012, abs=0.001)
    assert seen_handle_width(cup, np.array([0.118, 0.088, 0.09]), 0.006) is None


def test_handle_width_limit_scales_with_the_cup_and_widens_with_the_noise():
    assert handle_width_limit(0.012, 0.088, 0.088, 0.0) == pytest.approx(0.012)
    assert handle_width_limit(0.012, 0.088, 0.044, 0.0) == pytest.approx(0.006)
    assert handle_width_limit(0.012, 0.088, 0.088, 0.002) == pytest.approx(0.024)
    assert handle_width_limit(None, 0.088, 0.088, 0.002) == np.inf


def test_across_width_is_the_span_across_the_direction():
    rel = np.column_stack([np.linspace(0.0, 0.03, 101), np.linspace(-0.01, 0.01, 101)])
    assert across_width(rel, np.array([1.0, 0.0])) == pytest.approx(0.018, abs=1e-4)
    assert across_width(rel, np.array([0.0, 1.0])) == pytest.approx(0.027, abs=1e-4)


def _square_cup(rng, half=0.042, cut=0.0):
    """A square cup's wall points (table frame, cup axis at the origin, 95 mm tall) and the
    fit of a rim rectangle cut short on its +y side by ``cut`` (m)."""
    wall = np.vstack([_strip(rng, -half, half, s * half, s * half, 0.03, 0.095, 300) for s in (-1, 1)] +
                     [_strip(rng, s * half, s * half, -half, half, 0.03, 0.095, 300) for s in (-1, 1)])
    fit = UprightFit(np.array([0.0, -cut / 2]), (2 * half - cut) / 2, 0.0, 0.095,
                     np.array([2 * half, 2 * half - cut]), 0.0)
    return wall, fit


def test_a_wall_sticking_out_of_a_cut_rim_is_no_handle():
    """The rim rectangle cut 25 mm short on its +y side: the wall beyond it sticks out of
    that side, 84 mm across and with ten times the points of the 12 mm handle on +x,
    packed denser across the side than the handle's few. Without a width limit the wall
    wins (a quarter-turn flip); with the demo's handle width it is a wall, and the
    handle's side wins."""
    rng = np.random.default_rng(1)
    wall, fit = _square_cup(rng, cut=0.025)
    bar = _strip(rng, 0.048, 0.072, -0.006, 0.006, 0.03, 0.08, 30)
    q = np.vstack([wall, bar])
    hd, _ = _prism_handle(q, fit, 0.006, False)
    assert hd is not None and abs(hd.x[1]) > 0.99  # the wall, out of the +y side
    hd, wall_seen = _prism_handle(q, fit, 0.006, False, max_width=0.02)
    assert hd is not None and hd.x[0] > 0.99 and wall_seen


def test_only_a_wall_sticking_out_is_an_ambiguous_orientation():
    """The handle hidden with the cut: only the wall sticks out, no side is a handle, and a
    mug estimate so marked is rejected as ambiguous rather than given the demo's yaw."""
    rng = np.random.default_rng(2)
    wall, fit = _square_cup(rng, cut=0.025)
    hd, wall_seen = _prism_handle(wall, fit, 0.006, False, max_width=0.02)
    assert hd is None and wall_seen
    e = ObjectEstimate(np.eye(4), np.ones(3), np.zeros((0, 3)), np.zeros((0, 3), np.uint8),
                       np.zeros((2, 2), bool), axis_confident=False, axis_hidden=True)
    why = ambiguous_orientation({"mug": e})
    assert why is not None and "handle" in why
    assert ambiguous_orientation({"mug": e._replace(axis_hidden=False)}) is None


def test_clearly_best_needs_the_best_count_beyond_the_seconds_noise():
    from bidemosyn.perception.handle import clearly_best

    assert clearly_best(30, [])
    assert clearly_best(84, [10, 3])  # 74 > 2 sqrt(94)
    assert not clearly_best(40, [30])  # 10 < 2 sqrt(70)
    assert not clearly_best(20, [60])  # the densest side holds fewer points than another


def test_two_sides_holding_handles_alike_are_ambiguous():
    """Two narrow bars of as many points out of two sides: neither side is clearly the
    handle's, so none is taken and the direction is ambiguous."""
    rng = np.random.default_rng(3)
    wall, fit = _square_cup(rng)
    bars = [_strip(rng, 0.048, 0.072, -0.006, 0.006, 0.03, 0.08, 60),
            _strip(rng, -0.006, 0.006, 0.048, 0.072, 0.03, 0.08, 55)]
    hd, ambiguous = _prism_handle(np.vstack([wall] + bars), fit, 0.006, False, max_width=0.02)
    assert hd is None and ambiguous
    hd, ambiguous = _prism_handle(np.vstack([wall, bars[0]]), fit, 0.006, False, max_width=0.02)
    assert hd is not None and hd.x[0] > 0.99 and not ambiguous


def test_the_demos_handle_width_is_read_from_its_estimate(render):
    """The synthetic mug's handle bar is 12 mm across: its demo estimate's handle points
    span about that (5th-95th percentile: 0.9 of it); a bottle has no handle width."""
    from bidemosyn.perception import perceive
    from bidemosyn.perception.perceive import _handle_width
    from bidemosyn.perception.spec import ObjectSpec

    from tests.perception.perception_scenes import pouring

    specs = [ObjectSpec("bottle", "bottle", "bottle", symmetry="axial"), ObjectSpec("mug", "mug", "mug")]
    est = perceive(render(pouring(mug_yaw=0.6)), specs)
    w = _handle_width(specs[1], est["mug"])
    assert w is not None and 0.008 <= w <= 0.013, w
    assert _handle_width(specs[0], est["bottle"]) is None
