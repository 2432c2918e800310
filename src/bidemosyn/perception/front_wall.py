"""Does a cup's fitted circle lie on the wall it is seen by?

The part of an upright round object facing the camera is its wall: seen from the camera's
side of the axis, the points above its foot lie on the fitted circle, or beyond it where a
square or many-sided cup's corners stand out. Where the points of a direction facing the
camera lie well inside the circle, the circle is wider than the wall or off its axis (it
swallowed a handle, or a neighbour's depth), so the axis the circle gives is not the cup's.
"""

from __future__ import annotations

import numpy as np

FRONT_SECTORS = 18  # directions over the half circle facing the camera in which the wall's points are compared


def front_wall_inside(q: np.ndarray, c: np.ndarray, r: float, cam_t: np.ndarray, min_points: int) -> float:
    """How far (m) inside the circle of axis ``c`` (2,) and radius ``r`` (m) the points ``q``
    (N, 3; table frame, those above the object's foot) of its most inward direction facing
    the camera ``cam_t`` (3,, table frame) lie: the largest, over the ``FRONT_SECTORS``
    directions within 90 deg of the camera's (seen from the axis) that hold at least
    ``min_points`` points, of ``r`` less their median distance from the axis; 0 where the
    points lie on or beyond the circle, or none such direction holds enough points."""
    q = np.asarray(q, float)
    if len(q) == 0:
        return 0.0
    rel = q[:, :2] - np.asarray(c, float)
    dist = np.linalg.norm(rel, axis=1)
    to_cam = np.arctan2(cam_t[1] - c[1], cam_t[0] - c[0])
    off = (np.arctan2(rel[:, 1], rel[:, 0]) - to_cam + np.pi) % (2 * np.pi) - np.pi
    front = np.abs(off) < np.pi / 2
    sector = np.floor((off[front] + np.pi / 2) / np.pi * FRONT_SECTORS).astype(int).clip(0, FRONT_SECTORS - 1)
    d = dist[front]
    worst = 0.0
    for k in range(FRONT_SECTORS):
        sel = sector == k
        if int(sel.sum()) >= min_points:
            worst = max(worst, float(r) - float(np.median(d[sel])))
    return worst
