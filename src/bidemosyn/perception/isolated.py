"""Points that lie alone: fewer than a few others within a radius.

A piece of a real surface is sampled densely by the camera's pixels; a depth sensor's
flying pixels and the noisy table points a mask keeps scatter, each far from the next.
"""

from __future__ import annotations

import numpy as np

PATCH_NEIGHBOURS = 3  # a point with fewer other points than this within the radius lies alone


def isolated_points(points: np.ndarray, radius: float, min_neighbours: int = PATCH_NEIGHBOURS) -> np.ndarray:
    """(N,) bool: the points (N, 3) (m) with fewer than ``min_neighbours`` others within
    ``radius`` (m)."""
    p = np.asarray(points, float)
    if len(p) == 0:
        return np.zeros(0, bool)
    from scipy.spatial import cKDTree

    counts = np.array([len(n) for n in cKDTree(p).query_ball_point(p, radius)]) - 1
    return counts < min_neighbours
