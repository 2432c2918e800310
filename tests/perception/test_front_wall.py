"""A cup's wall facing the camera lies on its fitted circle; one well inside it is measured."""

from __future__ import annotations

import numpy as np

from bidemosyn.perception.front_wall import front_wall_inside


def _arc(c, r, n=400, half_deg=80.0, toward=0.0):
    a = np.radians(np.linspace(-half_deg, half_deg, n)) + toward
    return np.c_[c[0] + r * np.cos(a), c[1] + r * np.sin(a), np.full(n, 0.05)]


def test_a_wall_on_its_circle_lies_not_inside():
    cam = np.array([1.0, 0.0, 0.5])
    q = _arc((0.0, 0.0), 0.04)
    assert front_wall_inside(q, np.zeros(2), 0.04, cam, 20) < 1e-9


def test_a_circle_off_the_wall_toward_a_flank_measures_the_offset():
    """The circle's axis 28 mm off the wall's toward the cup's flank (as a circle fitted over
    a handle there): the wall on that flank lies up to ~28 mm inside it, more than a
    handle's reach; the same circle on the wall's axis measures nothing."""
    cam = np.array([1.0, 0.0, 0.5])
    q = _arc((0.0, 0.0), 0.04)
    inside = front_wall_inside(q, np.array([0.0, 0.028]), 0.04, cam, 20)
    assert 0.015 < inside <= 0.028 + 1e-9
    assert front_wall_inside(q, np.zeros(2), 0.04, cam, 20) < 1e-9


def test_directions_behind_the_axis_and_thin_ones_are_not_judged():
    cam = np.array([1.0, 0.0, 0.5])
    back = _arc((0.0, 0.0), 0.01, toward=np.pi)  # points behind the axis, far inside: the inside of the cup
    assert front_wall_inside(back, np.zeros(2), 0.04, cam, 20) == 0.0
    few = _arc((0.0, 0.0), 0.01, n=10)  # fewer than min_points in every direction
    assert front_wall_inside(few, np.zeros(2), 0.04, cam, 20) == 0.0
    assert front_wall_inside(np.zeros((0, 3)), np.zeros(2), 0.04, cam, 20) == 0.0
