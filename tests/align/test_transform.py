"""Eq. 11: an object estimate's pose aligns the demo to the capture, carrying the grasp."""

from __future__ import annotations
import numpy as np
import pytest
from bidemosyn.errors import UnknownNameError
from bidemosyn.geometry import make_T
from bidemosyn.geometry import rot_z
from bidemosyn.perception import ObjectEstimate
from bidemosyn.perception import align
from bidemosyn.perception import align_all


def _est(T):
    return ObjectEstimate(T, np.ones(3), np.zeros((0, 3)), np.zeros((0, 3), np.uint8), np.zeros((2, 2), bool))


def test_align_is_eq11_and_carries_the_grasp():
    T_demo = make_T(rot_z(0.3), [0.1, 0.2, 0.05])
    T_cap = make_T(rot_z(1.1), [-0.2, 0.1, 0.05])
    T = align(_est(T_demo), _est(T_cap))
    assert np.allclose(T @ T_demo, T_cap)
    G_obj = make_T(rot_z(0.2), [0.0, 0.02, 0.1])  # a grasp fixed to the object
    assert np.allclose(T @ (T_demo @ G_obj), T_cap @ G_obj)
    assert np.allclose(align(T_demo, T_cap), T)
    # independent of the body frame chosen for the object
    X = make_T(rot_z(0.7), [0.01, 0.0, -0.02])
    assert np.allclose(align(T_demo @ X, T_cap @ X), T)


def test_align_all_requires_every_name():
    e = _est(np.eye(4))
    out = align_all({"a": e}, {"a": e})
    assert np.allclose(out["a"], np.eye(4))
    with pytest.raises(UnknownNameError, match="'b'"):
        align_all({"a": e}, {"b": e})
