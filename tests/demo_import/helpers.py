"""Shared checks of the import tests."""

from __future__ import annotations

import numpy as np

from bidemosyn.demo import ARMS
from bidemosyn.geometry import pose_distance

POS_TOL, ROT_TOL = 1e-3, np.deg2rad(0.5)


def assert_same_keyposes(imported, original):
    """Same count, times within one 20 Hz sample, TCP poses within 1 mm / 0.5 deg, same grippers."""
    assert len(imported) == len(original), ([round(k.t, 2) for k in imported], [round(k.t, 2) for k in original])
    for a, b in zip(imported, original):
        assert abs(a.t - b.t) < 0.051, (a.t, b.t)
        for arm in ARMS:
            dp, dr = pose_distance(a.arm(arm).T_world_tcp, b.arm(arm).T_world_tcp)
            assert dp < POS_TOL and dr < ROT_TOL, (a.t, arm.value, dp, np.rad2deg(dr))
            assert a.arm(arm).gripper == b.arm(arm).gripper, (a.t, arm.value)


def assert_covers_demo_keyposes(imported, demo_keyposes):
    """Every keypose of the original demo.json has an imported keypose with the same gripper
    commands within 1 mm / 0.5 deg on both arms."""
    for k in demo_keyposes:
        ok = False
        for m in imported:
            d = [pose_distance(m.arm(a).T_world_tcp, k.arm(a).T_world_tcp) for a in ARMS]
            same_grip = all(m.arm(a).gripper == k.arm(a).gripper for a in ARMS)
            ok |= same_grip and all(dp < POS_TOL and dr < ROT_TOL for dp, dr in d)
        assert ok, f"no imported keypose matches the demo keypose at t={k.t}"


def assert_joints_reproduce_poses(demo, robot):
    """Each imported keypose's joints give its TCP pose by FK."""
    for k in demo.keyposes:
        for arm in ARMS:
            dp, dr = pose_distance(robot.fk(arm, k.arm(arm).joints), k.arm(arm).T_world_tcp)
            assert dp < 1e-9 and dr < 1e-6


def assert_same_gripper_switches(stream, t, grip):
    """The imported stream's grippers switch where the original's do, within one sample."""
    for arm in ARMS:
        got = stream.t[np.flatnonzero(np.diff(stream.gripper(arm))) + 1]
        want = t[np.flatnonzero(np.diff(grip[arm.value])) + 1] - t[0]
        assert len(got) == len(want) and np.all(np.abs(got - want) < 0.051), (arm.value, got, want)
        assert stream.gripper(arm)[0] == grip[arm.value][0] and stream.gripper(arm)[-1] == grip[arm.value][-1]


def assert_matches_the_demo(loaded, p) -> None:
    """An imported demo ``loaded`` against the exported ``pouring_log`` ``p``: the same keyposes
    as the original stream gives, every demo.json keypose matched, the same gripper switches."""
    assert_same_keyposes(loaded.keyposes, p.keyposes)
    assert_covers_demo_keyposes(loaded.keyposes, p.demo.keyposes)
    assert_same_gripper_switches(loaded.stream, p.t, p.grip)
