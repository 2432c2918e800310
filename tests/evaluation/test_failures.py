"""The five failure types, decided against ground truth."""

from __future__ import annotations

import numpy as np

from bidemosyn.demo import ArmState, Keypose
from bidemosyn.evaluation.failures import (
    FailureTolerances,
    execution_failure,
    first_grasp,
    grasp_failure,
    perception_failed,
)
from bidemosyn.geometry import make_T, rot_z


def seq(grasp_T_left, grasp_T_right):
    """start, pre-grasp, grasp (closed), lift for both arms."""
    out = []
    for k, (gl, gr) in enumerate([(0, 0), (0, 0), (1, 1), (1, 1)]):
        Tl = grasp_T_left.copy()
        Tr = grasp_T_right.copy()
        Tl[2, 3] += 0.1 * (k in (0, 1, 3))
        Tr[2, 3] += 0.1 * (k in (0, 1, 3))
        out.append(Keypose(float(k), ArmState(Tl, gl), ArmState(Tr, gr)))
    return out


def test_grasp_errors_are_orientation_or_alignment():
    tol = FailureTolerances()
    L, R = make_T(p=[-0.2, 0, 0.05]), make_T(p=[0.2, 0, 0.05])
    oracle = seq(L, R)
    assert first_grasp(oracle, "left") == 2
    assert grasp_failure(seq(L, R), oracle, tol) is None
    assert grasp_failure(seq(make_T(rot_z(0.5), L[:3, 3]), R), oracle, tol) == "orientation"
    assert grasp_failure(seq(L, make_T(p=R[:3, 3] + [0.03, 0, 0])), oracle, tol) == "alignment"
    assert grasp_failure(seq(L, make_T(p=R[:3, 3] + [0.005, 0, 0])), oracle, tol) is None


def test_execution_stage_decides_initial_grasp_or_propagation():
    kps = seq(make_T(p=[-0.2, 0, 0.05]), make_T(p=[0.2, 0, 0.05]))
    assert execution_failure(kps, 1) == "initial-grasp"
    assert execution_failure(kps, 3) == "initial-grasp"  # the lift after the grasp
    assert execution_failure(kps + kps[-1:], 4) == "propagation"
    assert execution_failure(kps, None) == "propagation"  # ran through, task not achieved


def test_perception_failure_from_mask_centroids():
    truth = {"mug": make_T(p=[0.2, 0.1, 0.05])}
    assert not perception_failed({"mug": np.array([0.21, 0.09, 0.06])}, truth, 0.05)
    assert perception_failed({"mug": np.array([-0.2, 0.1, 0.05])}, truth, 0.05)
    assert perception_failed({}, truth, 0.05)
