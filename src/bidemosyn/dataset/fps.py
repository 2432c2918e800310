"""Farthest-point sampling of object point clouds with the compiled ``fpsample`` package.

It uses fpsample's bucket-based FPS on a kd-tree (QuickFPS), which keeps the FPS property
(the largest distance from any point to the sample equals the smallest distance between
sampled points, up to float ties) and is 3-10x faster than vanilla FPS here: 5000 -> 1024
points in ~2 ms instead of ~18 ms, 20000 -> 1024 in ~8 ms instead of ~70 ms.

Distances use the xyz columns only; the other columns (rgb) travel with their points.
"""

from __future__ import annotations

import numpy as np


def fps_sample(points: np.ndarray, n: int, seed: int = 0) -> np.ndarray:
    """``n`` points of ``points`` (N, C) by farthest-point sampling on xyz, as (n, C).

    The start point is drawn from ``seed``, so the result is deterministic. With N < n
    every point is kept and the set is padded by repeating points (chosen with ``seed``);
    N == 0 raises ``ValueError``.
    """
    pts = np.asarray(points)
    if pts.ndim != 2 or pts.shape[1] < 3:
        raise ValueError(f"fps_sample: expected points of shape (N, C>=3), got {pts.shape}")
    if n < 1:
        raise ValueError(f"fps_sample: n must be >= 1, got {n}")
    N = pts.shape[0]
    if N == 0:
        raise ValueError("fps_sample: the point cloud is empty")
    rng = np.random.default_rng(seed)
    if N <= n:
        extra = rng.integers(0, N, size=n - N)
        return pts[np.concatenate([np.arange(N), extra])]
    import fpsample

    xyz = np.asarray(pts[:, :3], dtype=np.float32)
    start = int(rng.integers(0, N))
    h = 5 if N <= 20000 else 7  # kd-tree height: the faster of the two at each size here
    idx = fpsample.bucket_fps_kdline_sampling(xyz, n, h=h, start_idx=start)
    return pts[np.asarray(idx, dtype=np.int64)]


def fps_sample_numpy(points: np.ndarray, n: int, seed: int = 0) -> np.ndarray:
    """Reference FPS in plain numpy (O(N n)); used by tests and the benchmark only."""
    pts = np.asarray(points)
    N = pts.shape[0]
    if N <= n:
        return fps_sample(pts, n, seed)
    xyz = pts[:, :3].astype(np.float32)
    idx = np.empty(n, np.int64)
    idx[0] = int(np.random.default_rng(seed).integers(0, N))
    d = np.full(N, np.inf, np.float32)
    for i in range(1, n):
        d = np.minimum(d, np.sum((xyz - xyz[idx[i - 1]]) ** 2, axis=1))
        idx[i] = int(np.argmax(d))
    return pts[idx]
