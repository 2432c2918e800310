"""What an object stands on: the table, or the top of the object or cluster beneath it.

The camera never sees the surface under an object's footprint (the object hides it), so
the support is read from the surfaces around the footprint. A surface holds the object up
when it lies no higher than the object's lowest visible point and its points, within
``config.support_reach`` of the footprint, belong to a surface whose outline holds the
object's axis (an object's centre is over what carries it). The outline is the smallest
rectangle around the surface's connected region: a box's top stays whole where the object
hides its corner, as long as its four sides show somewhere. The region's pieces connect
through the object's own footprint: an oblique camera sees a box's top left and right of a
bottle standing on it, not behind it. A box beside the bottle lies on one side of it. The
highest such surface is the support; none: the table.

The support is a plane parallel to the table at a height above it (the top of a box on a
tilted table is parallel to the table).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .cloud import SceneCloud
from .fit import min_area_rect
from .order_stats import median, percentile
from .top_down_components import top_down_components

MIN_SURFACE_POINTS = 20  # grid points a support surface shows around the object, at least
LOW_PCT = 5.0  # the object's lowest visible point: this percentile of its heights (a mask's edge takes
# a few of the support's own points)


class Support(NamedTuple):
    """``height`` (m) of the supporting surface above the table plane (0: the table) and
    ``points``, how many scene grid points around the object show that surface (0 for the
    table)."""

    height: float
    points: int


TABLE = Support(0.0, 0)


def _grid_mask(mask: np.ndarray, stride: int, shape: tuple[int, int], grow: int = 1) -> np.ndarray:
    """(h, w) bool: the full-resolution ``mask`` (H, W) on the stride grid, grown by
    ``grow`` cells (the object's edge pixels mix it with what lies behind)."""
    import cv2

    g = np.ascontiguousarray(mask[::stride, ::stride][: shape[0], : shape[1]]).astype(np.uint8)
    if grow > 0:
        g = cv2.dilate(g, np.ones((2 * grow + 1, 2 * grow + 1), np.uint8))
    return g > 0


def _component_with(xy: np.ndarray, foot: np.ndarray, cell: float) -> np.ndarray:
    """(N,) bool: which points ``xy`` (N, 2) lie in the top-down connected region (cells of
    ``cell`` m, 8-connected after a 3x3 dilation) that also holds the footprint points
    ``foot`` (M, 2): the surface pieces around an object join through the object itself
    (an oblique camera sees a box's top left and right of a bottle, not behind it)."""
    lab, _ = top_down_components(np.concatenate([xy, foot]), cell)
    mine = np.unique(lab[len(xy):])
    return np.isin(lab[: len(xy)], mine[mine > 0])


def support_of(scene: SceneCloud, mask: np.ndarray, q_obj: np.ndarray, centre: np.ndarray,
               T_world_table: np.ndarray, tolerance: float, depth: float) -> Support:
    """The surface an object stands on.

    Args:
        scene: the capture's scene cloud.
        mask: (H, W) bool, the object's pixels (its own points are no support).
        q_obj: (N, 3) the object's visible points in the table frame (z: height above the
            table plane, m).
        centre: (2,) the object's axis (table frame x, y, m).
        T_world_table: (4, 4) the table frame (z the plane's normal).
        tolerance: height tolerance (m), the noise floor at the object's depth: a
            surface's points lie within it of its height; a support lies more than it
            plus ``config.min_height`` above the table (lower: the table's own edge and
            noise, an object's bottom rim), and an object at least that tall can stand on
            one.
        depth: the object's distance from the camera (m): the grid's spacing there sets
            the cells in which a surface's pieces connect.

    Returns:
        the highest surface under the object whose points surround ``centre``, or the
        table (:data:`TABLE`).
    """
    cfg = scene.config
    h_obj = q_obj[:, 2]
    low, top = percentile(h_obj, [LOW_PCT, 99.5])
    lowest = tolerance + cfg.min_height  # lower: the table's own edge and noise, an object's bottom rim
    ceiling = min(float(low) + tolerance, float(top) - lowest)
    if ceiling <= lowest:
        return TABLE
    r_fp = float(percentile(np.hypot(q_obj[:, 0] - centre[0], q_obj[:, 1] - centre[1]), 99.0))
    own = _grid_mask(mask, scene.stride, scene.valid.shape)
    with np.errstate(invalid="ignore"):
        cand = scene.in_workspace & ~own & (scene.height > lowest) & (scene.height <= ceiling)
    idx = np.flatnonzero(cand)
    if len(idx) < MIN_SURFACE_POINTS:
        return TABLE
    p = scene.points.reshape(-1, 3)[idx].astype(np.float64)
    xy = (p - T_world_table[:3, 3]) @ T_world_table[:3, :2]
    h = scene.height.ravel()[idx].astype(np.float64)
    near = np.hypot(xy[:, 0] - centre[0], xy[:, 1] - centre[1]) <= r_fp + cfg.support_reach
    if np.count_nonzero(near) < MIN_SURFACE_POINTS:
        return TABLE
    cell = max(float(scene.spacing(depth)), 1e-3)
    # candidate heights, highest first: bins of the tolerance that hold a surface's worth of
    # points next to the object's footprint
    edges = np.arange(ceiling, lowest - 1e-9, -tolerance)[::-1]
    if len(edges) < 2:
        edges = np.array([lowest, ceiling])
    counts, edges = np.histogram(h[near], edges)
    tried = np.zeros(len(h), bool)
    for k in np.flatnonzero(counts >= MIN_SURFACE_POINTS)[::-1]:
        hk = h[near]
        s = float(median(hk[(hk >= edges[k]) & (hk <= edges[k + 1])]))
        level = (np.abs(h - s) <= tolerance) & ~tried
        if np.count_nonzero(level & near) < MIN_SURFACE_POINTS:
            continue
        tried |= level & near
        on = np.flatnonzero(level)
        on = on[_component_with(xy[on], q_obj[:, :2], cell)]
        if len(on) < MIN_SURFACE_POINTS:
            continue
        rc, size, theta = min_area_rect(xy[on])
        d = np.asarray(centre, float) - rc
        ax = np.array([np.cos(theta), np.sin(theta)])
        inside = min(size[0] / 2 - abs(d @ ax), size[1] / 2 - abs(d @ np.array([-ax[1], ax[0]])))
        if inside >= tolerance:  # the axis is over the surface, by more than its noise
            return Support(float(median(h[on])), len(on))
    return TABLE
