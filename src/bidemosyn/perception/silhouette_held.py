"""Which of an object's 3-D points its colour silhouette holds.

A stereo matcher fills a depth edge with the nearer side's disparity (SGBM's fill, mixed
pixels): table pixels around a cup's rim take the rim's depth and become points above the
table beside and over the cup, in the cup's depth mask but the table's colour. Their heights
lift the cup's top (a top face 20 mm high, the cup's centre pulled toward them). The colour
silhouette (:func:`~.silhouette.colour_silhouette`) holds the pixels whose colour is the
object's; a point whose pixel it does not hold is one the depth and the colour disagree on,
and above the top of the points it holds it is left out. Below that top such points are
kept: a silhouette may miss a shaded face of the object itself.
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


def below_agreed_top(silhouette: np.ndarray, camera: Camera, points_world: np.ndarray, heights: np.ndarray,
                     min_share: float, min_points: int) -> np.ndarray:
    """(N,) bool: the points (N, 3) (world, m) to keep for an upright object's fit: all but
    those the ``silhouette`` (H, W) does not hold (:func:`held_by_silhouette`) whose
    ``heights`` (N,) (m above the surface it stands on) exceed ``TOP_PERCENTILE`` of the
    held points' heights, the top that colour and depth agree on. All are kept where the
    silhouette holds fewer than ``min_share`` (unitless) of them or ``min_points``: it
    missed the object."""
    held = held_by_silhouette(silhouette, camera, points_world)
    keep = np.ones(len(held), bool)
    if held.all() or held.sum() < max(min_points, min_share * len(held)):
        return keep
    h = np.asarray(heights, float)
    return held | (h <= float(np.percentile(h[held], TOP_PERCENTILE)))
