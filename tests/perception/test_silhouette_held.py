"""An upright object's points above the top its colour silhouette and depth agree on
(perception.silhouette_held)."""

from __future__ import annotations

import numpy as np

from bidemosyn.capture import Camera
from bidemosyn.perception.silhouette_held import agreed_top, held_by_silhouette

W, H, F = 80, 60, 100.0
K = np.array([[F, 0.0, W / 2], [0.0, F, H / 2], [0.0, 0.0, 1.0]])
CAM = Camera(W, H, K, np.eye(4))  # camera at the origin looking along +z


def _points(uv: np.ndarray, z: float = 1.0) -> np.ndarray:
    """(N, 3) world points at depth ``z`` on the rays through pixels ``uv`` (N, 2)."""
    return np.column_stack([(uv[:, 0] - K[0, 2]) * z / F, (uv[:, 1] - K[1, 2]) * z / F, np.full(len(uv), z)])


def test_held_by_silhouette_reads_each_points_pixel():
    sil = np.zeros((H, W), bool)
    sil[20:40, 30:50] = True
    uv = np.array([[35.0, 25.0], [10.0, 10.0], [49.4, 39.4], [50.6, 30.0], [-5.0, 30.0]])
    assert held_by_silhouette(sil, CAM, _points(uv)).tolist() == [True, False, True, False, False]
    behind = _points(uv[:1], z=-1.0)
    assert not held_by_silhouette(sil, CAM, behind).any()


def test_the_agreed_top_is_the_held_points_top():
    sil = np.zeros((H, W), bool)
    sil[20:40, 30:50] = True
    rng = np.random.default_rng(0)
    inside = np.column_stack([rng.uniform(31, 48, 200), rng.uniform(21, 38, 200)])
    outside = np.column_stack([rng.uniform(52, 60, 40), rng.uniform(21, 38, 40)])
    pts = _points(np.vstack([inside, outside]))
    h = np.concatenate([rng.uniform(0.0, 0.095, 200),  # the object's own points, top 95 mm
                        np.r_[rng.uniform(0.0, 0.09, 20), rng.uniform(0.1, 0.115, 20)]])  # the fill beside it
    top = agreed_top(held_by_silhouette(sil, CAM, pts), h, 0.5, 20)
    assert top is not None and abs(top - float(np.percentile(h[:200], 99.5))) < 1e-9
    assert float(np.percentile(h, 99.5)) > 0.11  # the top all the points give
    # no point the silhouette misses lies above the held top: nothing to agree on
    assert agreed_top(held_by_silhouette(sil, CAM, pts[:220]), h[:220], 0.5, 20) is None


def test_a_silhouette_that_misses_the_object_gives_no_top():
    sil = np.zeros((H, W), bool)
    sil[20:25, 30:35] = True
    rng = np.random.default_rng(1)
    uv = np.column_stack([rng.uniform(31, 48, 200), rng.uniform(21, 38, 200)])
    h = rng.uniform(0.0, 0.1, 200)
    assert agreed_top(held_by_silhouette(sil, CAM, _points(uv)), h, 0.5, 20) is None


def test_a_cups_fill_points_leave_its_top_band_only():
    from types import SimpleNamespace

    from bidemosyn.perception.cloud import Plane
    from bidemosyn.perception.config import DEFAULT_CONFIG
    from bidemosyn.perception.perceive import _off_the_top_band
    from bidemosyn.perception.pose import top_band_depth
    from bidemosyn.perception.silhouette import OutlineRays

    sil = np.zeros((H, W), bool)
    sil[20:40, 30:50] = True
    rng = np.random.default_rng(2)
    inside = np.column_stack([rng.uniform(31, 48, 300), rng.uniform(21, 38, 300)])
    outside = np.column_stack([rng.uniform(52, 60, 60), rng.uniform(21, 38, 60)])
    pts = _points(np.vstack([inside, outside]))  # 1 m from the camera
    plane = Plane(np.array([0.0, 0.0, -1.0]), -1.1)  # 0.1 m beyond the points along the view
    noise_k = 0.002
    band = top_band_depth(noise_k)
    h = np.concatenate([rng.uniform(0.0, 0.095, 300),
                        rng.uniform(0.0, 0.095 - band - 0.002, 30),  # a face the silhouette missed, low down
                        rng.uniform(0.095 - band + 0.002, 0.115, 30)])  # the fill in the top band and over it
    pts = pts + plane.normal[None, :] * (h - plane.height(pts))[:, None]  # each point at its height
    assert np.allclose(plane.height(pts), h)
    scene = SimpleNamespace(plane=plane, noise_k=noise_k)
    cap = SimpleNamespace(camera=CAM)
    rays = OutlineRays(np.zeros(3), np.zeros((0, 3)), np.zeros(0), 0.001, sil)
    # the fill only where it still projects off the silhouette (moving along the plane normal moves pixels)
    off = ~held_by_silhouette(sil, CAM, pts)
    kept, cols, occ = _off_the_top_band(rays, cap, scene, pts, np.zeros((len(pts), 3)), np.zeros(len(pts), bool),
                                        np.zeros(3), DEFAULT_CONFIG)
    top = float(np.percentile(h[~off], 99.5))
    gone = off & (h >= top - band)
    assert gone.any() and len(kept) == len(pts) - int(gone.sum()) == len(cols) == len(occ)
    assert float(np.percentile(plane.height(kept), 99.5)) <= top + 1e-9
    none, _, _ = _off_the_top_band(rays._replace(silhouette=None), cap, scene, pts, np.zeros((len(pts), 3)),
                                   np.zeros(len(pts), bool), np.zeros(3), DEFAULT_CONFIG)
    assert len(none) == len(pts)
