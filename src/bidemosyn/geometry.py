"""The one SE(3)/SO(3) module.

Conventions (see docs/architecture.md):
- Rigid transforms are 4x4 homogeneous matrices named ``T_a_b``: they map points given in
  frame ``b`` into frame ``a`` (``p_a = T_a_b @ p_b``).
- Quaternions are scalar-first ``(w, x, y, z)``, MuJoCo's order, and unit length.
- A *pose7* is ``[x, y, z, qw, qx, qy, qz]`` (metres, unit quaternion), the file format.
- The 6D rotation representation is the first two columns of the rotation matrix,
  concatenated column by column: ``[R[:,0], R[:,1]]``, shape (6,).
- Axis-angle is a 3-vector whose direction is the axis and whose norm is the angle (rad).

All functions accept a single item; batched variants take a leading axis where noted.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

_EPS = 1e-12


# --------------------------------------------------------------------------- quaternions
def quat_normalize(q: ArrayLike) -> Array:
    """Unit quaternion (4,) with a non-negative scalar part (a canonical sign)."""
    q = np.asarray(q, dtype=float)
    if q.shape == (4,):  # one quaternion: the same arithmetic in Python floats, without array overhead
        w, x, y, z = q.tolist()
        n1 = math.sqrt(((w * w + x * x) + y * y) + z * z)  # np.linalg.norm's sum order
        if n1 < _EPS:
            raise ValueError("cannot normalise a zero quaternion")
        q = q / n1
        return -q if q[0] < 0 else q
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(n < _EPS):
        raise ValueError("cannot normalise a zero quaternion")
    q = q / n
    return np.where(q[..., :1] < 0, -q, q)


def quat_mul(q1: ArrayLike, q2: ArrayLike) -> Array:
    """Hamilton product ``q1 ⊗ q2`` of wxyz quaternions (rotation q2 first, then q1)."""
    w1, x1, y1, z1 = np.moveaxis(np.asarray(q1, float), -1, 0)
    w2, x2, y2, z2 = np.moveaxis(np.asarray(q2, float), -1, 0)
    return np.stack(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ],
        axis=-1,
    )


def quat_conj(q: ArrayLike) -> Array:
    """Conjugate (the inverse of a unit quaternion)."""
    q = np.asarray(q, float)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_to_R(q: ArrayLike) -> Array:
    """Rotation matrix (..., 3, 3) from wxyz quaternion(s) (..., 4); the input is normalised."""
    q = np.asarray(q, float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    R = np.stack(
        [
            1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
            2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
            2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y),
        ],
        axis=-1,
    )
    return R.reshape(q.shape[:-1] + (3, 3))


def R_to_quat(R: ArrayLike) -> Array:
    """Unit wxyz quaternion (4,) with w >= 0 from a rotation matrix (3, 3) (Shepperd's method)."""
    R = np.asarray(R, float)
    if R.shape != (3, 3):
        raise ValueError(f"R_to_quat: expected a (3, 3) rotation matrix, got shape {R.shape}")
    return _R_to_quat_3x3(*R.tolist())


def _R_to_quat_3x3(r0: list[float], r1: list[float], r2: list[float]) -> Array:
    """:func:`R_to_quat` of the rows of a 3x3 matrix as Python floats (numpy's per-element
    overhead would cost 5x the arithmetic; float operations give the same bits)."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = r0, r1, r2
    tr = (r00 + r11) + r22  # np.trace's order
    if tr > 0:
        s = 2.0 * _sqrt(tr + 1.0)
        q = [0.25 * s, (r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s]
    elif r00 > r11 and r00 > r22:
        s = 2.0 * _sqrt(1.0 + r00 - r11 - r22)
        q = [(r21 - r12) / s, 0.25 * s, (r01 + r10) / s, (r02 + r20) / s]
    elif r11 > r22:
        s = 2.0 * _sqrt(1.0 + r11 - r00 - r22)
        q = [(r02 - r20) / s, (r01 + r10) / s, 0.25 * s, (r12 + r21) / s]
    else:
        s = 2.0 * _sqrt(1.0 + r22 - r00 - r11)
        q = [(r10 - r01) / s, (r02 + r20) / s, (r12 + r21) / s, 0.25 * s]
    return quat_normalize(q)


def _sqrt(x: float) -> float:
    """``np.sqrt`` of a float: NaN for a negative or NaN argument (``math.sqrt`` raises)."""
    return math.sqrt(x) if x >= 0 else math.nan


def slerp(q0: ArrayLike, q1: ArrayLike, s: float) -> Array:
    """Spherical interpolation between unit quaternions along the shorter arc, s in [0, 1]."""
    q0, q1 = quat_normalize(q0), quat_normalize(q1)
    dot = float(np.dot(q0, q1))
    if dot < 0:
        q1, dot = -q1, -dot
    if dot > 0.9995:
        return quat_normalize(q0 + s * (q1 - q0))
    theta = np.arccos(np.clip(dot, -1.0, 1.0))
    return quat_normalize((np.sin((1 - s) * theta) * q0 + np.sin(s * theta) * q1) / np.sin(theta))


# --------------------------------------------------------------------------- rotations
def rot_x(angle: float) -> Array:
    """Rotation (3, 3) about x by ``angle`` radians."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], float)


def rot_y(angle: float) -> Array:
    """Rotation (3, 3) about y by ``angle`` radians."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], float)


def rot_z(angle: float) -> Array:
    """Rotation (3, 3) about z by ``angle`` radians."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], float)


def skew(v: ArrayLike) -> Array:
    """Skew-symmetric matrix (3, 3) with ``skew(v) @ u == cross(v, u)``."""
    x, y, z = np.asarray(v, float)
    return np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])


def axis_angle_to_R(v: ArrayLike) -> Array:
    """Rodrigues' formula: rotation (3, 3) from an axis-angle 3-vector (rad)."""
    v = np.asarray(v, float)
    theta = np.linalg.norm(v)
    if theta < 1e-12:
        return np.eye(3) + skew(v)
    K = skew(v / theta)
    return np.eye(3) + np.sin(theta) * K + (1 - np.cos(theta)) * (K @ K)


def R_to_axis_angle(R: ArrayLike) -> Array:
    """Axis-angle 3-vector (angle in [0, pi]) from a rotation matrix (3, 3)."""
    q = R_to_quat(R)
    w, xyz = q[0], q[1:]
    s = math.sqrt(float(np.dot(xyz, xyz)))  # np.linalg.norm of a vector, without its wrapper
    if s < 1e-12:
        return 2.0 * xyz  # first-order, exact in the limit
    angle = 2.0 * np.arctan2(s, w)
    return xyz / s * angle


def wrap_deg(a: float) -> float:
    """An angle in degrees wrapped into (-180, 180]."""
    a = (a + 180.0) % 360.0 - 180.0
    return 180.0 if a == -180.0 else a


def rotation_angle(R: ArrayLike) -> float:
    """Geodesic angle (rad, in [0, pi]) of a rotation matrix."""
    c = (np.trace(np.asarray(R, float)) - 1.0) / 2.0
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


def orthonormalize(R: ArrayLike) -> Array:
    """Nearest rotation matrix (3, 3) in the Frobenius sense (SVD projection, det = +1)."""
    U, _, Vt = np.linalg.svd(np.asarray(R, float))
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    return U @ D @ Vt


def R_to_6d(R: ArrayLike) -> Array:
    """6D representation (..., 6): the first two columns of R (..., 3, 3), column by column."""
    R = np.asarray(R, float)
    return np.concatenate([R[..., :, 0], R[..., :, 1]], axis=-1)


def sixd_to_R(x: ArrayLike) -> Array:
    """Rotation (..., 3, 3) from a 6D vector (..., 6) by Gram-Schmidt (Zhou et al. 2019)."""
    x = np.asarray(x, float)
    a, b = x[..., :3], x[..., 3:6]
    c0 = a / np.maximum(np.linalg.norm(a, axis=-1, keepdims=True), _EPS)
    b = b - np.sum(c0 * b, axis=-1, keepdims=True) * c0
    c1 = b / np.maximum(np.linalg.norm(b, axis=-1, keepdims=True), _EPS)
    c2 = np.cross(c0, c1)
    return np.stack([c0, c1, c2], axis=-1)


# --------------------------------------------------------------------------- transforms
def make_T(R: ArrayLike | None = None, p: ArrayLike | None = None) -> Array:
    """Homogeneous transform (4, 4) from a rotation (3, 3) and a translation (3,)."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


def T_inv(T: ArrayLike) -> Array:
    """Inverse of a rigid transform (4, 4), using the transpose of its rotation."""
    T = np.asarray(T, float)
    Ti = np.eye(4)
    Ti[:3, :3] = T[:3, :3].T
    Ti[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return Ti


def transform_points(T_a_b: ArrayLike, p_b: ArrayLike) -> Array:
    """Points (N, 3) in frame b mapped into frame a."""
    T = np.asarray(T_a_b, float)
    return np.asarray(p_b, float) @ T[:3, :3].T + T[:3, 3]


BOX_CORNER_SIGNS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
"""(8, 3) the signs of a box's eight corners along its axes, x slowest."""


def box_corners(centre: ArrayLike, half_size: ArrayLike, R_world_box: ArrayLike, p_world_box: ArrayLike) -> Array:
    """The eight corners (8, 3) (world) of a box of half sides ``half_size`` (3,) centred at
    ``centre`` (3,) in its own frame, that frame at ``R_world_box`` (3, 3), ``p_world_box`` (3,)
    (in :data:`BOX_CORNER_SIGNS` order)."""
    local = np.asarray(centre, float) + np.asarray(half_size, float) * BOX_CORNER_SIGNS
    return local @ np.asarray(R_world_box, float).T + np.asarray(p_world_box, float)


def pose7_to_T(pose: ArrayLike) -> Array:
    """4x4 transform from ``[x, y, z, qw, qx, qy, qz]``."""
    pose = np.asarray(pose, float)
    return make_T(quat_to_R(pose[3:7]), pose[:3])


def T_to_pose7(T: ArrayLike) -> Array:
    """``[x, y, z, qw, qx, qy, qz]`` (w >= 0) from a 4x4 transform."""
    T = np.asarray(T, float)
    return np.concatenate([T[:3, 3], R_to_quat(T[:3, :3])])


def interpolate_T(T0: ArrayLike, T1: ArrayLike, s: float) -> Array:
    """Pose between T0 (s=0) and T1 (s=1): linear in position, slerp in rotation."""
    T0, T1 = np.asarray(T0, float), np.asarray(T1, float)
    q = slerp(R_to_quat(T0[:3, :3]), R_to_quat(T1[:3, :3]), s)
    return make_T(quat_to_R(q), (1 - s) * T0[:3, 3] + s * T1[:3, 3])


def pose_distance(T0: ArrayLike, T1: ArrayLike) -> tuple[float, float]:
    """(translation distance in metres, rotation angle in radians) between two poses."""
    T0, T1 = np.asarray(T0, float), np.asarray(T1, float)
    return float(np.linalg.norm(T0[:3, 3] - T1[:3, 3])), rotation_angle(T0[:3, :3].T @ T1[:3, :3])


def is_rotation(R: ArrayLike, tol: float = 1e-6) -> bool:
    """True when R (3, 3) is orthonormal with determinant +1 within ``tol``."""
    R = np.asarray(R, float)
    return R.shape == (3, 3) and bool(
        np.allclose(R.T @ R, np.eye(3), atol=tol) and abs(np.linalg.det(R) - 1.0) < tol
    )
