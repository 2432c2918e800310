"""The checking resolution of straight joint-space motions (``robot.path``)."""

from __future__ import annotations

import pytest

from bidemosyn.robot.path import RESOLUTION, check_resolution


@pytest.mark.parametrize("name", ["primary", "panda"])
def test_the_check_resolution_bounds_the_angle_and_the_sweep(name, robot_of):
    """2 degrees per joint for arms up to check_sweep / 2 deg of reach (about 1.7 m with the
    default 0.06 m); a longer arm (here the same robot scaled by 2) gets check_sweep / reach,
    and the bound in metres is kept whatever the scale."""
    from tests.factories import scaled_robot

    robot = robot_of(name)
    reach = max(a.reach for a in robot.arms.values())
    assert check_resolution(robot) == RESOLUTION
    big = scaled_robot(robot, 2.0)
    sweep = big.workcell.validation.check_sweep
    assert check_resolution(big) == pytest.approx(min(RESOLUTION, sweep / (2 * reach)), rel=1e-6)
    assert check_resolution(big) < RESOLUTION
    assert check_resolution(robot, sweep=0.01) * reach == pytest.approx(0.01, rel=1e-9)
