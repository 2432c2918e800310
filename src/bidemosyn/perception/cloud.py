"""Camera geometry: depth image -> world points, the workspace crop and the table plane.

All functions are vectorised; a 960x540 depth image back-projects in a few milliseconds
at stride 2.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..capture import Camera, Capture, ray_coords
from ..errors import InputError
from .config import DEFAULT_CONFIG, PerceptionConfig
from .order_stats import median

DEPTH_RANGE = DEFAULT_CONFIG.depth_range  # metres; depth outside is invalid


class Plane(NamedTuple):
    """The plane ``normal . p = offset`` (world frame); ``normal`` (3,) is unit, pointing up."""

    normal: np.ndarray
    offset: float

    def height(self, p_world: np.ndarray) -> np.ndarray:
        """Signed distance (..., ) of points (..., 3) above the plane."""
        return p_world @ self.normal - self.offset


class SceneCloud(NamedTuple):
    """The capture's points on a pixel grid subsampled by ``stride``.

    Attributes:
        stride: grid step in pixels; grid cell (i, j) is pixel (i*stride, j*stride).
        points: (h, w, 3) float32 world points, NaN where invalid.
        valid: (h, w) bool, finite depth inside :data:`DEPTH_RANGE`.
        height: (h, w) float32 height above the table plane, NaN where invalid.
        in_workspace: (h, w) bool, valid and inside the workspace rectangle.
        plane: the table plane.
        noise_k: depth noise model ``sigma(z) = noise_k * z^2`` (m^-1), measured on the
            table's residuals (stereo-like noise grows with depth squared).
        depth: (h, w) float32 the capture's depth (m) on the grid, NaN invalid, contiguous
            (cheaper to read than a strided view of the full image); None if not given.
        focal: the camera's focal length (pixels, mean of fx and fy); 0 if unknown.
        config: the settings it was made with.
    """

    stride: int
    points: np.ndarray
    valid: np.ndarray
    height: np.ndarray
    in_workspace: np.ndarray
    plane: Plane
    noise_k: float = 0.0
    depth: np.ndarray | None = None
    focal: float = 0.0
    config: PerceptionConfig = DEFAULT_CONFIG

    def spacing(self, depth) -> np.ndarray | float:
        """Metres between neighbouring grid points at camera depth ``depth`` (m): the
        metric size of one grid cell facing the camera."""
        return self.stride * np.asarray(depth, float) / self.focal if self.focal > 0 else np.zeros_like(depth, float)

    def grid_depth(self, capture: Capture) -> np.ndarray:
        """(h, w) float32 depth (m) of ``capture`` (the one this cloud was made from) on the grid."""
        return self.depth if self.depth is not None else capture.depth[:: self.stride, :: self.stride]

    def min_height(self, depth: np.ndarray, floor: float | None = None, sigmas: float | None = None) -> np.ndarray:
        """Height above which a point at camera depth ``depth`` is not table noise: the
        config's ``min_height`` (or ``floor``), raised to ``noise_sigmas`` sigma of the noise."""
        floor = self.config.min_height if floor is None else floor
        sigmas = self.config.noise_sigmas if sigmas is None else sigmas
        return np.maximum(floor, sigmas * self.noise_k * np.asarray(depth, np.float32) ** 2)


def focal_length(camera: Camera) -> float:
    """The camera's focal length in pixels (mean of fx and fy)."""
    K = np.asarray(camera.K, float)
    return float(K[0, 0] + K[1, 1]) / 2


def pixels_to_world(depth: np.ndarray, camera: Camera, v: np.ndarray, u: np.ndarray,
                    depth_range: tuple[float, float] = DEPTH_RANGE) -> np.ndarray:
    """World points (N, 3) of pixels (row ``v``, column ``u``), NaN where depth is invalid."""
    z = depth[v, u].astype(np.float64)
    z = np.where((z > depth_range[0]) & (z < depth_range[1]), z, np.nan)
    x, y = ray_coords(camera.K, v.astype(np.float64), u.astype(np.float64))
    p_cam = np.stack([x * z, y * z, z], axis=-1)
    T = np.asarray(camera.T_world_camera, float)
    return p_cam @ T[:3, :3].T + T[:3, 3]


def backproject(depth: np.ndarray, camera: Camera, stride: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Back-project a depth image (H, W) metres to world points.

    Returns:
        points: (h, w, 3) float32 world points on the stride grid, NaN where invalid.
        valid: (h, w) bool.
    """
    return _backproject_grid(_grid_depth(depth, camera, stride), camera, stride)[:2]


def _grid_depth(depth: np.ndarray, camera: Camera, stride: int) -> np.ndarray:
    """The depth image (H, W) on the stride grid, (h, w) float32 contiguous; the image must
    match the camera."""
    if depth.shape != (camera.height, camera.width):
        raise InputError(f"depth is {depth.shape[::-1]} but the camera is {camera.width}x{camera.height}")
    return np.ascontiguousarray(depth[::stride, ::stride], np.float32)  # one strided read for every use


def _backproject_grid(d: np.ndarray, camera: Camera, stride: int, depth_range: tuple[float, float] = DEPTH_RANGE,
                      ) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """:func:`backproject` of the depth already on the stride grid, ``d`` (h, w) float32 (m);
    also the world x, y and z planes (3 x (h, w) float32, contiguous: the same values as
    ``points[..., k]``, cheaper to read)."""
    valid = (d > depth_range[0]) & (d < depth_range[1])  # NaN and inf fail both tests
    rays, t = _world_rays(camera, stride)
    dz = np.where(valid, d, np.float32(np.nan)).astype(np.float64)  # converted once, not per plane
    pts = np.empty(d.shape + (3,), np.float32)
    planes = []
    plane = np.empty(d.shape, np.float64)
    for k in range(3):  # p_world = R @ [x z, y z, z] + t, as three image planes (float64, then float32)
        np.multiply(rays[k], dz, out=plane)
        plane += np.float64(t[k])
        planes.append(plane.astype(np.float32))
        pts[..., k] = planes[k]
    return pts, valid, planes


_RAYS: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}


def _world_rays(camera: Camera, stride: int) -> tuple[np.ndarray, np.ndarray]:
    """``(R @ [x, y, 1])[k]`` for every pixel of the stride grid, (3, h, w) float64, and
    ``t`` (3,) float32 of ``T_world_camera``: per camera and stride, computed once (a
    worker's captures share their camera)."""
    K = np.asarray(camera.K, float)
    T = np.asarray(camera.T_world_camera, np.float32)
    key = (K.tobytes(), T.tobytes(), camera.height, camera.width, stride)
    hit = _RAYS.get(key)
    if hit is None:
        v = np.arange(0, camera.height, stride, dtype=np.float32)
        u = np.arange(0, camera.width, stride, dtype=np.float32)
        x, y = ray_coords(camera.K, v[:, None], u[None, :])
        R = T[:3, :3]
        hit = (np.stack([R[k, 0] * x + R[k, 1] * y + R[k, 2] for k in range(3)]), T[:3, 3].copy())
        if len(_RAYS) >= 4:
            _RAYS.clear()
        _RAYS[key] = hit
    return hit


def fit_plane(points: np.ndarray, *, threshold: float = 0.004, iterations: int = 64, seed: int = 0,
              up: np.ndarray | None = None, max_tilt_deg: float = 30.0, rows: np.ndarray | None = None) -> Plane:
    """Robust plane through (N, 3) points: RANSAC (vectorised over hypotheses) and a
    least-squares refit on the inliers.

    Args:
        threshold: inlier distance (m).
        iterations: number of 3-point hypotheses.
        seed: RNG seed (deterministic result).
        up: (3,) expected normal direction (world +z by default); hypotheses tilted more
            than ``max_tilt_deg`` from it are discarded and the normal is oriented along it.
        rows: indices of the rows of ``points`` to fit, all finite (the caller vouches):
            the same plane as ``fit_plane(points[rows])`` without gathering every row.
    """
    pts = np.asarray(points)
    if rows is not None:
        keep = np.asarray(rows)
    else:
        keep = np.flatnonzero(np.isfinite(pts[:, 0]) & np.isfinite(pts[:, 1]) & np.isfinite(pts[:, 2]))
    if len(keep) < 3:
        raise InputError("table plane: fewer than 3 valid depth points in the workspace")
    up = np.array([0.0, 0.0, 1.0]) if up is None else np.asarray(up, float) / np.linalg.norm(up)
    rng = np.random.default_rng(seed)
    if len(keep) > 8000:  # the refit needs no more (subsample first: only those become float64)
        keep = keep[rng.choice(len(keep), size=8000, replace=False)]
    pts = pts[keep].astype(np.float64)
    sub = pts[rng.choice(len(pts), size=min(len(pts), 2000), replace=False)]
    idx = rng.integers(0, len(sub), size=(iterations, 3))
    a, b, c = sub[idx[:, 0]], sub[idx[:, 1]], sub[idx[:, 2]]
    n = np.cross(b - a, c - a)
    norm = np.linalg.norm(n, axis=1)
    ok = norm > 1e-9
    n[ok] /= norm[ok, None]
    n *= np.sign(n @ up)[:, None] + (n @ up == 0)[:, None]
    ok &= n @ up > np.cos(np.radians(max_tilt_deg))
    if not np.any(ok):
        raise InputError("table plane: no horizontal plane found in the workspace points")
    n, a = n[ok], a[ok]
    offs = np.sum(n * a, axis=1)
    dist = sub @ n.T  # (2000, hypotheses), in place below: 3x faster than a chain of temporaries
    dist -= offs
    np.abs(dist, out=dist)
    counts = np.count_nonzero(dist < threshold, axis=0)
    best = int(np.argmax(counts))
    normal, offset = n[best], offs[best]
    for _ in range(2):  # refit on all inliers
        inl = np.compress(np.abs(pts @ normal - offset) < threshold, pts, axis=0)  # 4x faster than a bool index
        if len(inl) < 3:
            break
        centre = inl.mean(axis=0)
        d = inl - centre
        _, vec = np.linalg.eigh(d.T @ d)
        normal = vec[:, 0] * np.sign(vec[:, 0] @ up)
        offset = float(normal @ centre)
    return Plane(normal, float(offset))


def _in_rect(x: np.ndarray, y: np.ndarray, valid: np.ndarray, center, half) -> np.ndarray:
    with np.errstate(invalid="ignore"):
        return valid & (np.abs(x - center[0]) <= half[0]) & (np.abs(y - center[1]) <= half[1])


def auto_stride(capture: Capture, *, workspace_center: tuple[float, float] = (0.0, 0.0),
                workspace_size: tuple[float, float] = (0.675, 0.615), margin: float = 0.03,
                config: PerceptionConfig = DEFAULT_CONFIG) -> int:
    """The grid stride (pixels) whose spacing on the workspace is about
    ``config.grid_spacing`` metres: ``round(grid_spacing * f / z)``, ``z`` the median depth
    of the workspace's pixels (a coarse grid of the image), at least 1. Any resolution and
    focal length then give about the same metric grid (2 px on the twin's 960x540 camera)."""
    cam = capture.camera
    coarse = max(1, min(cam.width, cam.height) // 64)
    d = _grid_depth(capture.depth, cam, coarse)
    _, valid, (x, y, _) = _backproject_grid(d, cam, coarse, config.depth_range)
    inws = _in_rect(x, y, valid, workspace_center, np.asarray(workspace_size) / 2 + margin)
    z = d[inws] if np.count_nonzero(inws) >= 10 else d[valid]
    if len(z) == 0:
        return 1
    return max(1, int(round(config.grid_spacing * focal_length(cam) / float(median(z)))))


def _heights(pts: np.ndarray, plane: Plane) -> np.ndarray:
    """(h, w) float32 heights above ``plane`` of the grid's points (h, w, 3)."""
    height = pts @ plane.normal.astype(np.float32)
    height -= np.float32(plane.offset)
    return height


def scene_cloud(capture: Capture, *, workspace_center: tuple[float, float] = (0.0, 0.0),
                workspace_size: tuple[float, float] = (0.675, 0.615), margin: float = 0.03,
                stride: int | None = 2, seed: int = 0, plane: Plane | None = None,
                config: PerceptionConfig = DEFAULT_CONFIG) -> SceneCloud:
    """Back-project ``capture`` on a stride grid (None: :func:`auto_stride`), crop to the
    workspace rectangle (plus ``margin``) and estimate the table plane from the cropped
    points (unless given): the plane may lie at any height and tilt up to
    ``config.plane_max_tilt_deg`` from ``config.plane_up``. The depth noise is measured on the
    plane's residuals; where ``config.plane_noise_sigmas`` sigmas of it (at the workspace's
    median depth) exceed ``config.plane_threshold``, the plane is fitted again with that
    inlier band."""
    if stride is None:
        stride = auto_stride(capture, workspace_center=workspace_center, workspace_size=workspace_size,
                             margin=margin, config=config)
    d = _grid_depth(capture.depth, capture.camera, stride)
    pts, valid, (x, y, _) = _backproject_grid(d, capture.camera, stride, config.depth_range)
    half = np.asarray(workspace_size) / 2 + margin
    with np.errstate(invalid="ignore"):
        inws = valid & (np.abs(x - workspace_center[0]) <= half[0]) & (np.abs(y - workspace_center[1]) <= half[1])
    rows = np.flatnonzero(inws)  # flat grid index of the in-workspace points
    n_in = len(rows)
    if n_in < 50:
        raise InputError(f"capture {capture.name}: fewer than 50 valid depth points inside the workspace; "
                         "check camera.json (K, T_world_camera) and the workcell's workspace", capture.path)
    fitted = plane is None
    if fitted:
        # in-workspace points are finite (valid depth, finite x and y): no gather of all of them
        plane = fit_plane(pts.reshape(-1, 3), seed=seed, rows=rows, threshold=config.plane_threshold,
                          up=np.asarray(config.plane_up, float), max_tilt_deg=config.plane_max_tilt_deg)
    height = _heights(pts, plane)
    step = max(1, n_in // 6000)  # a few thousand points measure the noise
    noise_rows = rows[::step]
    res, z = height.ravel()[noise_rows], d.ravel()[noise_rows]
    near = np.abs(res) < config.noise_band  # table points (objects are far above)
    noise_k = float(1.4826 * median(np.abs(res[near]) / z[near] ** 2)) if near.sum() > 50 else 0.0
    band = config.plane_noise_sigmas * noise_k * float(median(z)) ** 2 if len(z) else 0.0
    if fitted and band > config.plane_threshold:
        # noise wider than the inlier band: a band of it (a stereo matcher's pixel locking lays
        # the table's depth in bands) would hold the plane, a few millimetres off the table
        plane = fit_plane(pts.reshape(-1, 3), seed=seed, rows=rows, threshold=band,
                          up=np.asarray(config.plane_up, float), max_tilt_deg=config.plane_max_tilt_deg)
        height = _heights(pts, plane)
    focal = focal_length(capture.camera)
    return SceneCloud(stride, pts, valid, height, inws, plane, noise_k, d, focal, config)
