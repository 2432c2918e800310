"""Which of an object's 3-D points its colour silhouette holds.

A stereo matcher fills a depth edge with the nearer side's disparity (SGBM's fill, mixed
pixels): table pixels around a cup's rim take the rim's depth and become points above the
table beside and over the cup, in the cup's depth mask but the table's colour. Their heights
lift the cup's top (a top face 20 mm high) and, in its top band, they shape its rim's fit
(the cup's centre pulled 16 mm toward them). The colour silhouette
(:func:`~.silhouette.colour_silhouette`) holds the pixels whose colour is the object's; a
point whose pixel it does not hold is one the depth and the colour disagree on, and the top
is the one the points it holds reach (:func:`agreed_top`).
"""

from __future__ import annotations

import numpy as np

from ..capture import Camera, project

TOP_PERCENTILE = 99.5  # percent of an upright object's heights: its top, as the pose fit reads it (pose._heights)


def held_by_silhouette(silhouette: np.ndarray, camera: Camera, points_world: np.ndarray) -> np.ndarray:
    """(N,) bool: the points (N, 3) (world, m) whose pixel (``camera``'s projection, rounded
    to the nearest pixel) lies in ``silhouette`` (H, W) bool; a point outside the image or
    behind the camera is not held."""
    pts = np.asarray(points_world, float).reshape(-1, 3)
    pr = project(camera, pts)
    H, W = silhouette.shape
    u = np.rint(pr.uv[:, 0]).astype(np.int64)
    v = np.rint(pr.uv[:, 1]).astype(np.int64)
    ok = pr.visible & (u >= 0) & (u < W) & (v >= 0) & (v < H)
    held = np.zeros(len(pts), bool)
    held[ok] = np.asarray(silhouette, bool)[v[ok], u[ok]]
    return held


def agreed_top(held: np.ndarray, heights: np.ndarray, min_share: float, min_points: int) -> float | None:
    """The top (m above the surface the object stands on) that an upright object's colour
    silhouette and its depth agree on: ``TOP_PERCENTILE`` of the heights ``heights`` (N,)
    of the points its silhouette holds (``held`` (N,) bool, :func:`held_by_silhouette`),
    where points it does not hold lie above it (else None: nothing to lower). None too
    where it holds fewer than ``min_share`` (unitless) of the points or ``min_points``: it
    missed the object."""
    held = np.asarray(held, bool)
    if held.all() or held.sum() < max(min_points, min_share * len(held)):
        return None
    h = np.asarray(heights, float)
    top = float(np.percentile(h[held], TOP_PERCENTILE))
    return top if bool(np.any(h[~held] > top)) else None
