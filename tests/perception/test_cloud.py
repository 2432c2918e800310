import numpy as np
import pytest

from bidemosyn.capture import Camera
from bidemosyn.errors import InputError
from bidemosyn.geometry import make_T, rot_x
from bidemosyn.perception import backproject, fit_plane, pixels_to_world


def _camera(w=64, h=48):
    K = np.array([[50.0, 0, w / 2 - 0.5], [0, 50.0, h / 2 - 0.5], [0, 0, 1]])
    # looking straight down from 1 m: OpenCV z forward = world -z
    return Camera(w, h, K, make_T(rot_x(np.pi), [0.1, -0.2, 1.0]))


def test_backproject_flat_table_and_invalid_depth():
    cam = _camera()
    depth = np.full((48, 64), 1.0, np.float32)
    depth[0, 0], depth[1, 1], depth[2, 2] = 0.0, np.nan, 10.0
    pts, valid = backproject(depth, cam)
    assert not valid[0, 0] and not valid[1, 1] and not valid[2, 2]
    assert np.all(np.isnan(pts[0, 0])) and valid.sum() == 48 * 64 - 3
    assert np.allclose(pts[valid][:, 2], 0.0, atol=1e-6)
    # the principal point maps to the spot below the camera
    assert np.allclose(pixels_to_world(depth, cam, np.array([23.5]).astype(int) * 0 + 24, np.array([32]))[0, :2],
                       [0.1 + 0.5 / 50, -0.2 - 0.5 / 50], atol=1e-6)


def test_backproject_stride_matches_full_grid():
    cam = _camera()
    rng = np.random.default_rng(0)
    depth = rng.uniform(0.8, 1.2, (48, 64)).astype(np.float32)
    full, _ = backproject(depth, cam, 1)
    half, _ = backproject(depth, cam, 2)
    assert half.shape == (24, 32, 3)
    assert np.allclose(half, full[::2, ::2], atol=1e-6)


def test_backproject_rejects_wrong_shape():
    with pytest.raises(InputError):
        backproject(np.ones((10, 10), np.float32), _camera())


def test_fit_plane_with_outliers_is_robust_and_deterministic():
    rng = np.random.default_rng(1)
    xy = rng.uniform(-0.3, 0.3, (4000, 2))
    tilt = np.radians(2.0)
    z = 0.05 + np.tan(tilt) * xy[:, 0] + rng.normal(0, 0.001, len(xy))
    table = np.column_stack([xy, z])
    objects = np.column_stack([rng.uniform(-0.1, 0.1, (1500, 2)), rng.uniform(0.06, 0.3, 1500)])
    pts = np.vstack([table, objects])
    p1, p2 = fit_plane(pts, seed=3), fit_plane(pts, seed=3)
    assert np.array_equal(p1.normal, p2.normal)
    expected = np.array([-np.sin(tilt), 0, np.cos(tilt)])
    assert np.degrees(np.arccos(p1.normal @ expected)) < 0.3
    assert abs(p1.height(np.array([0.0, 0.0, 0.05]))) < 0.001
    for n_extra in (0, 9000):  # fewer and more rows than the refit's subsample
        padded = np.vstack([np.full((7, 3), np.nan), pts, table[:n_extra]]).astype(np.float32)
        rows = np.flatnonzero(np.isfinite(padded[:, 0]))
        by_rows, gathered = fit_plane(padded, seed=3, rows=rows), fit_plane(padded[rows], seed=3)
        assert np.array_equal(by_rows.normal, gathered.normal) and by_rows.offset == gathered.offset


def test_fit_plane_needs_points():
    with pytest.raises(InputError, match="table plane"):
        fit_plane(np.full((5, 3), np.nan))


def test_auto_stride_keeps_the_metric_grid_for_any_camera():
    from bidemosyn.capture import Capture
    from bidemosyn.perception.cloud import auto_stride

    def stride(w, h, f, z):
        K = np.array([[f, 0, w / 2 - 0.5], [0, f, h / 2 - 0.5], [0, 0, 1]])
        cam = Camera(w, h, K, make_T(rot_x(np.pi), [0.0, 0.0, z]))
        return auto_stride(Capture(np.zeros((h, w, 3), np.uint8), np.full((h, w), z, np.float32), cam))

    assert stride(960, 540, 508.0, 1.0) == 2  # the twin's camera, 1 m above the table
    assert stride(640, 480, 240.0, 1.5) == 1  # wide angle, far: every pixel
    assert stride(1920, 1080, 1400.0, 0.6) == 8  # narrow, close: 3.5 mm between grid points


@pytest.mark.parametrize("z0, tilt_deg", [(0.0, 0.0), (0.25, 7.0), (-0.1, 10.0)])
def test_plane_at_any_height_and_tilt(z0, tilt_deg):
    from bidemosyn.geometry import axis_angle_to_R

    rng = np.random.default_rng(0)
    R = axis_angle_to_R(np.radians(tilt_deg) * np.array([0.6, 0.8, 0.0]))
    uv = rng.uniform(-0.3, 0.3, (3000, 2))
    pts = np.c_[uv, np.zeros(3000)] @ R.T + [0, 0, z0]
    pts[:600] += R[:, 2] * rng.uniform(0.02, 0.06, (600, 1))  # objects on it
    p = fit_plane(pts, seed=1)
    assert np.degrees(np.arccos(min(1.0, p.normal @ R[:, 2]))) < 0.05
    assert abs(p.offset - z0 * R[2, 2]) < 1e-4
