"""Orientation evidence of near-symmetric lying objects: a sign the shape cannot decide
follows the demo, and one the shape argues against is ambiguous, never a silent flip."""

import numpy as np

from bidemosyn.geometry import make_T, rot_z
from bidemosyn.perception import ObjectSpec, estimate_pose
from bidemosyn.perception.cloud import Plane
from bidemosyn.perception.config import PerceptionConfig
from bidemosyn.perception.orientation import ambiguous_orientation
from bidemosyn.perception.spec import ObjectEstimate

TABLE = Plane(np.array([0.0, 0.0, 1.0]), 0.0)
CAMERA = np.array([0.0, -0.35, 1.0])
SPEC = ObjectSpec("pen", "pen", "pen", rests="lying")


def _pen_points(end_drop: float, noise: float, seed: int = 0, n: int = 3000) -> np.ndarray:
    """The upper half of a lying round pen (N, 3) along world x, 12 cm long and 16 mm
    thick, its +x fifth ``end_drop`` (share of its thickness) lower: a faint end cue."""
    rng = np.random.default_rng(seed)
    t = rng.uniform(-0.06, 0.06, n)
    phi = rng.uniform(-np.pi / 2, np.pi / 2, n)
    r = np.where(t > 0.036, 0.008 * (1 - end_drop), 0.008)
    p = np.stack([t, r * np.sin(phi), r + r * np.cos(phi)], axis=1)
    return p + rng.normal(0.0, noise, p.shape)


def _estimate(points, ref_yaw: float, sign_sigmas: float = 3.0):
    return estimate_pose(points, SPEC, TABLE, CAMERA, make_T(rot_z(ref_yaw), [0.0, 0.0, 0.008]),
                         sign_sigmas=sign_sigmas)


def test_a_faint_cue_follows_the_demo_and_reports_its_support():
    pts = _pen_points(0.08, 0.0002)  # contrast about 0.08: below what decides a sign
    along = _estimate(pts, 0.0)
    assert not along.axis_confident and along.T_world_obj[0, 0] > 0.99 and along.axis_support >= 3.0
    against = _estimate(pts, np.pi)  # the demo's x points the other way: the sign follows it
    assert not against.axis_confident and against.T_world_obj[0, 0] < -0.99 and against.axis_support <= -3.0


def test_noise_makes_a_faint_cue_no_evidence():
    pts = _pen_points(0.08, 0.004, n=400)  # 4 mm of depth noise on a 16 mm pen
    res = _estimate(pts, np.pi)
    assert not res.axis_confident and abs(res.axis_support) < 3.0


def test_a_strong_cue_decides_against_the_demo():
    res = _estimate(_pen_points(0.5, 0.0002), np.pi)  # the tip half as thick: the shape decides
    assert res.axis_confident and res.T_world_obj[0, 0] > 0.99 and res.axis_support > 3.0


def _estimate_of(confident: bool, support: float) -> ObjectEstimate:
    return ObjectEstimate(np.eye(4), np.ones(3), np.zeros((0, 3)), np.zeros((0, 3), np.uint8),
                          np.zeros((2, 2), bool), confident, 0.0, support)


def test_ambiguous_orientation_names_the_object_and_its_evidence():
    cfg = PerceptionConfig(sign_sigmas=3.0)
    assert ambiguous_orientation({"pen": _estimate_of(False, -4.0)}, cfg) is not None
    msg = ambiguous_orientation({"cup": _estimate_of(True, 9.0), "pen": _estimate_of(False, -4.0)}, cfg)
    assert "'pen'" in msg and "4.0 standard errors" in msg
    assert ambiguous_orientation({"pen": _estimate_of(False, -2.0)}, cfg) is None  # within the noise
    assert ambiguous_orientation({"pen": _estimate_of(True, -4.0)}, cfg) is None  # read from the pen itself
    assert ambiguous_orientation({"pen": _estimate_of(False, 0.0)}, cfg) is None  # no cue at all
