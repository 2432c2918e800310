"""Property tests of the SE(3)/SO(3) module."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from bidemosyn import geometry as g
import pytest
from scipy.spatial.transform import Rotation

vec3 = st.lists(st.floats(-3, 3, allow_nan=False), min_size=3, max_size=3).map(np.array)
quat = (
    st.lists(st.floats(-1, 1, allow_nan=False), min_size=4, max_size=4)
    .map(np.array)
    .filter(lambda q: np.linalg.norm(q) > 0.1)
    .map(g.quat_normalize)
)
transform = st.tuples(quat, vec3).map(lambda qp: g.make_T(g.quat_to_R(qp[0]), qp[1]))


@given(transform)
def test_inverse(T):
    assert np.allclose(T @ g.T_inv(T), np.eye(4), atol=1e-9)
    assert np.allclose(g.T_inv(T) @ T, np.eye(4), atol=1e-9)


@given(transform, transform, transform)
def test_composition_is_associative_and_inverts(A, B, C):
    assert np.allclose((A @ B) @ C, A @ (B @ C), atol=1e-9)
    assert np.allclose(g.T_inv(A @ B), g.T_inv(B) @ g.T_inv(A), atol=1e-9)


@given(quat)
def test_quat_matrix_round_trip(q):
    R = g.quat_to_R(q)
    assert g.is_rotation(R)
    q2 = g.R_to_quat(R)
    assert np.allclose(q2, q, atol=1e-8) or np.allclose(q2, -q, atol=1e-8)
    assert q2[0] >= 0


@given(quat, quat)
def test_quat_product_matches_matrix_product(q1, q2):
    assert np.allclose(g.quat_to_R(g.quat_mul(q1, q2)), g.quat_to_R(q1) @ g.quat_to_R(q2), atol=1e-9)


@given(transform)
def test_pose7_round_trip(T):
    assert np.allclose(g.pose7_to_T(g.T_to_pose7(T)), T, atol=1e-9)


@given(quat)
def test_6d_round_trip(q):
    R = g.quat_to_R(q)
    assert np.allclose(g.sixd_to_R(g.R_to_6d(R)), R, atol=1e-9)


@given(st.lists(st.floats(-1, 1, allow_nan=False), min_size=6, max_size=6).filter(
    lambda x: np.linalg.norm(np.cross(x[:3], x[3:])) > 1e-2))
def test_6d_gives_rotation_from_any_vector(x):
    assert g.is_rotation(g.sixd_to_R(np.array(x)))


@given(vec3.filter(lambda v: np.linalg.norm(v) < np.pi - 1e-3))
def test_axis_angle_round_trip(v):
    R = g.axis_angle_to_R(v)
    assert g.is_rotation(R)
    assert np.allclose(g.R_to_axis_angle(R), v, atol=1e-7)
    assert np.isclose(g.rotation_angle(R), np.linalg.norm(v), atol=1e-6)


@settings(max_examples=50)
@given(transform, transform, st.floats(0, 1))
def test_interpolation_endpoints_and_geodesic(T0, T1, s):
    assert np.allclose(g.interpolate_T(T0, T1, 0.0), T0, atol=1e-7)
    assert np.allclose(g.interpolate_T(T0, T1, 1.0), T1, atol=1e-7)
    Ts = g.interpolate_T(T0, T1, s)
    _, a01 = g.pose_distance(T0, T1)
    _, a0s = g.pose_distance(T0, Ts)
    _, as1 = g.pose_distance(Ts, T1)
    assert np.isclose(a0s + as1, a01, atol=1e-6)
    assert np.allclose(Ts[:3, 3], (1 - s) * T0[:3, 3] + s * T1[:3, 3])


def test_elementary_rotations():
    assert np.allclose(g.rot_z(np.pi / 2) @ [1, 0, 0], [0, 1, 0])
    assert np.allclose(g.rot_x(np.pi / 2) @ [0, 1, 0], [0, 0, 1])
    assert np.allclose(g.rot_y(np.pi / 2) @ [0, 0, 1], [1, 0, 0])
    assert np.allclose(g.skew([1, 2, 3]) @ [4, 5, 6], np.cross([1, 2, 3], [4, 5, 6]))


def test_orthonormalize_projects_noise():
    R = g.rot_z(0.3) + 1e-3 * np.random.default_rng(0).normal(size=(3, 3))
    assert g.is_rotation(g.orthonormalize(R))
    assert g.rotation_angle(g.orthonormalize(R).T @ g.rot_z(0.3)) < 5e-3


def _rotations() -> list[np.ndarray]:
    Rs = list(Rotation.random(400, random_state=5).as_matrix())
    for axis in np.eye(3):  # every branch of Shepperd's method: near 0 and near 180 degrees
        for angle in (0.0, 1e-9, np.pi / 2, np.pi - 1e-9, np.pi):
            Rs.append(Rotation.from_rotvec(axis * angle).as_matrix())
    return Rs


def test_single_quaternion_is_normalised_like_a_batch():
    Q = np.random.default_rng(1).normal(size=(500, 4))
    batch = g.quat_normalize(Q)
    for q, want in zip(Q, batch):
        got = g.quat_normalize(q)
        assert got.shape == (4,) and np.array_equal(got, want)
    with pytest.raises(ValueError, match="zero quaternion"):
        g.quat_normalize([0.0, 0.0, 0.0, 0.0])


def test_R_to_quat_matches_scipy_in_every_branch():
    for R in _rotations():
        q = g.R_to_quat(R)
        x, y, z, w = Rotation.from_matrix(R).as_quat()
        ref = np.array([w, x, y, z]) * (1 if w >= 0 else -1)
        assert q[0] >= 0 and np.allclose(q, ref, atol=1e-12) or np.allclose(q, -ref, atol=1e-12) and abs(q[0]) < 1e-12
        assert np.allclose(g.quat_to_R(q), R, atol=1e-12)


def test_R_to_quat_rejects_other_shapes_and_keeps_nan():
    with pytest.raises(ValueError, match=r"expected a \(3, 3\) rotation matrix, got shape \(4, 4\)"):
        g.R_to_quat(np.eye(4))
    with np.errstate(invalid="ignore"):
        assert np.isnan(g.R_to_quat(np.full((3, 3), np.nan))).all()
