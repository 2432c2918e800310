"""The single-item fast paths of ``R_to_quat`` and ``quat_normalize`` (Python floats)
give exactly what the array arithmetic gives."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bidemosyn import geometry as g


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
