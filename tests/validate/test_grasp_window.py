"""Grasp windows (``validate.grasp_window``): an open gripper may touch the object it acts on
only around a grasp, and on the last approach only in the gap between its fingers."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.demo import ArmState, Keypose
from bidemosyn.validate.grasp_window import grasp_contacts
from bidemosyn.demo import Arm
from bidemosyn.geometry import make_T

pytest.importorskip("mujoco")


def _keyposes(left_grips: list[int]) -> list[Keypose]:
    return [Keypose(float(k), ArmState(np.eye(4), g), ArmState(np.eye(4), 0)) for k, g in enumerate(left_grips)]


def test_open_gripper_touches_its_object_only_around_a_grasp():
    # approach, approach, last approach, close, hold, open, retreat, away
    kps = _keyposes([0, 0, 0, 1, 1, 0, 0, 0])
    acted = {"left": ["bottle"], "right": ["mug"]}
    windows = [grasp_contacts(kps, k, acted) for k in range(len(kps) - 1)]
    assert [bool(w.pairs or w.regions) for w in windows] == [False, True, True, True, True, True, False]
    assert grasp_contacts(kps, 2, acted).pairs == [("left_gripper", "bottle")]  # the right arm never grasps here


def test_only_the_last_approach_is_limited_to_the_gap(primary_world):
    from bidemosyn.robot.regions import gripper_gap
    from bidemosyn.validate.grasp_window import grasp_contacts

    T_close = make_T(p=[0.1, 0.2, 0.3])
    grips = [0, 0, 0, 1, 1, 0, 0]  # approach, last approach, close, hold, open, retreat
    kps = [Keypose(float(k), ArmState(T_close if k >= 2 else np.eye(4), g), ArmState(np.eye(4), 0))
           for k, g in enumerate(grips)]
    acted = {"left": ["obj"], "right": []}
    gaps = {a: gripper_gap(primary_world.robot, a) for a in Arm}
    last = grasp_contacts(kps, 1, acted, gaps)
    assert last.pairs == [] and [(a, b) for a, b, _ in last.regions] == [("left_gripper", "obj")]
    assert last.regions[0][2].holds(T_close[:3, 3])  # the gap at the keypose where it closes
    for k in (2, 3, 4, 5):  # closing, holding, opening, retreat: the whole object
        assert grasp_contacts(kps, k, acted, gaps).pairs == [("left_gripper", "obj")]
    assert grasp_contacts(kps, 1, acted, None).pairs == [("left_gripper", "obj")]  # no fingers: as before
    # an object the other arm holds (a cap on the bottle in the other hand): the whole object
    assert grasp_contacts(kps, 1, acted, gaps, held={"left": None, "right": "obj"}).pairs == [("left_gripper", "obj")]
