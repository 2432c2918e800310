"""Obstacles: the objects on the table that no prompt names.

Whatever stands on the table and is not a task object is still in the arms' way. The
scene's points above the table (the foreground the classic segmenter clusters: inside the
workspace, higher than the table-noise floor, the robot's own pixels masked out) that no
task object's mask claims are grouped into top-down connected regions
(:func:`~.top_down_components.top_down_components`). A region too small to be an object
(less than ``min_area`` seen from the camera) is dropped; its points within
``claimed_reach`` of a task object's points (its edge, a fringe its mask missed) or inside
a task object's box are that object's, and a region whose other points cover less than
``min_area`` is that object's fringe. What is left of a region beside a task object is an
object of its own (a can in front of the mug, its outline joined to the mug's through a few
mixed pixels), bounded by its own points. Each remaining region
becomes a :class:`TableObstacle`: the smallest rectangle around its points seen from above,
grown by ``margin`` on every side, from the table up to its highest point plus
``top_margin`` (a conservative box: the camera sees an object's top and front, so its extent on the
table is what the top shows, and the box reaches down to the table behind it). The
validator takes its ``parts``: the rectangle cut across its longer side into slices at
most ``slice_length`` long, each as wide as its own points and as high as its own highest
point (plus ``top_margin``): a screwdriver's thin shaft is not as high as its handle.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from ..capture import Capture
from ..errors import ConfigError
from .cloud import SceneCloud
from .fit import min_area_rect
from .order_stats import percentile
from .pose import table_frame
from .top_down_components import top_down_components


@dataclass(frozen=True)
class ObstacleConfig:
    """How unclaimed table objects are found and bounded.

    Attributes:
        min_height: metres above the table plane below which points are table (raised to
            the scene's noise floor, as for the task objects).
        min_area: m^2, the smallest region kept, as seen from the camera (a grid point
            covers ``(stride * depth / f)^2``).
        claimed_reach: metres: a point this close (seen from above) to a task object's
            points is part of that object, not of an obstacle.
        margin: metres added to every side of an obstacle's box (the points are a sample
            of its surface: its outline lies between its outermost samples and the next).
        top_margin: metres added to the top of an obstacle's box. The top percentile of
            the sampled heights already bounds the top: a flat or rounded top is sampled to
            within a fraction of a millimetre at the grid's spacing, and depth noise only
            raises the percentile; more closes the room an arm link passes over (a wrist
            carrying a bottle 4 mm above a 5 mm margin over an espresso cup's rim).
        top_percentile: the percentile of a region's heights taken as its top (a few
            flying pixels above an object do not raise it).
        slice_length: metres, the longest slice of a region along its longer side.

    Where the depth was median-filtered, each point's height for the tops is the higher of
    the filtered and the unfiltered depth's: the filter lowers a thin rim into what lies
    behind it (a white espresso cup's rim ring 7 mm low under ``d435``), and the unfiltered
    depth's noise errs upward as often, which an obstacle may.
    """

    min_height: float = 0.005
    min_area: float = 2.5e-4
    claimed_reach: float = 0.01
    margin: float = 0.005
    top_margin: float = 0.0
    top_percentile: float = 99.0
    slice_length: float = 0.03

    def __post_init__(self) -> None:
        for name in ("min_height", "min_area", "claimed_reach", "slice_length"):
            if not getattr(self, name) > 0:
                raise ConfigError(f"ObstacleConfig.{name} must be > 0, got {getattr(self, name)}", name)
        for name in ("margin", "top_margin"):
            if not getattr(self, name) >= 0:
                raise ConfigError(f"ObstacleConfig.{name} must be >= 0 metres, got {getattr(self, name)}", name)
        if not 50.0 <= self.top_percentile <= 100.0:
            raise ConfigError(f"ObstacleConfig.top_percentile must be in [50, 100], got {self.top_percentile}",
                              "top_percentile")


DEFAULT_OBSTACLES = ObstacleConfig()


class Box(NamedTuple):
    """A box standing on the table: ``T_world_obj`` (4, 4) its centre and axes (z the table
    normal), ``size`` (3,) its extents along them (m)."""

    T_world_obj: np.ndarray
    size: np.ndarray


class TableObstacle(NamedTuple):
    """One object on the table that no prompt names.

    Attributes:
        T_world_obj: (4, 4) its box's centre and axes (z the table normal, x the longer
            horizontal side).
        size: (3,) box extents ``l, w, h`` along x, y, z (m), margins included.
        points: (N, 3) world points of its visible surface.
        parts: the slices of that box (:class:`Box`), each fitted to its own points; their
            union holds the points.
    """

    T_world_obj: np.ndarray
    size: np.ndarray
    points: np.ndarray
    parts: tuple[Box, ...] = ()


def _claimed_grid(masks: Iterable[np.ndarray], stride: int, shape: tuple[int, int]) -> np.ndarray:
    """(h, w) bool: grid cells inside any of the full-resolution ``masks`` (H, W)."""
    out = np.zeros(shape, bool)
    for m in masks:
        g = m[::stride, ::stride][: shape[0], : shape[1]]
        out[: g.shape[0], : g.shape[1]] |= g
    return out


def table_obstacles(capture: Capture, scene: SceneCloud, claimed: Iterable[np.ndarray], robot: Any = None,
                    config: ObstacleConfig = DEFAULT_OBSTACLES,
                    boxes: Iterable[tuple[np.ndarray, np.ndarray]] = (),
                    raw: SceneCloud | None = None) -> list[TableObstacle]:
    """The unclaimed objects on the table (see the module doc).

    Args:
        capture: the RGB-D frame (its ``robot_joints`` place the robot mask).
        scene: the capture's scene cloud.
        claimed: the task objects' masks (H, W) bool.
        robot: a :class:`~.robot_mask.RobotMasker` or None (then nothing is masked as robot).
        config: the thresholds (:class:`ObstacleConfig`).
        boxes: the task objects' estimated boxes, (T_world_obj (4, 4), size (3,) m): a
            point inside one, grown by ``claimed_reach``, is part of that object (a mug's
            handle whose pixels its mask missed), not of an obstacle.
        raw: the scene cloud of the depth before its median filter (same grid), or None:
            each point's height for the regions' tops is the higher of the two.

    Returns:
        the obstacles, largest first.
    """
    depth = scene.grid_depth(capture)
    with np.errstate(invalid="ignore"):
        fg = scene.in_workspace & (scene.height > scene.min_height(depth, floor=config.min_height))
    claimed = list(claimed)
    mine = _claimed_grid(claimed, scene.stride, fg.shape)
    free = fg & ~mine
    if not free.any():
        return []
    if robot is not None and capture.robot_joints:
        free &= ~robot.mask(capture.camera, capture.robot_joints, depth, stride=scene.stride)
    idx = np.flatnonzero(free)
    if len(idx) == 0:
        return []
    T_wt = table_frame(scene.plane)
    pts = scene.points.reshape(-1, 3)[idx].astype(np.float64)
    q = (pts - T_wt[:3, 3]) @ T_wt[:3, :3]
    z = depth.ravel()[idx]
    tops = q[:, 2]  # the filter's lowered rims: the unfiltered depth's heights where higher
    if raw is not None:
        tops = np.fmax(tops, scene.plane.height(raw.points.reshape(-1, 3)[idx].astype(np.float64)))
    cell = max(float(scene.spacing(float(percentile(z, 90)))) * 0.75, 0.004) if scene.focal > 0 else 0.004
    labels, n = top_down_components(q[:, :2], cell)
    own = np.flatnonzero((fg & mine).ravel())
    near = _near_claimed(q[:, :2], scene, own, T_wt, config.claimed_reach) | _in_boxes(pts, boxes, config.claimed_reach)
    out = []
    for k in range(1, n):
        sel = (labels == k) & ~near  # a task object's own fringe out: what is left stands beside it
        count = int(np.count_nonzero(sel))
        if count < 3:
            continue
        area = count * float(scene.spacing(float(np.mean(z[sel])))) ** 2 if scene.focal > 0 else np.inf
        if area < config.min_area:
            continue
        out.append(_box(q[sel], pts[sel], T_wt, config, tops[sel]))
    out.sort(key=lambda o: -float(np.prod(o.size)))
    return out


def _in_boxes(pts: np.ndarray, boxes: Iterable[tuple[np.ndarray, np.ndarray]], grow: float) -> np.ndarray:
    """(N,) bool: which world points ``pts`` (N, 3) lie inside one of ``boxes`` ((T_world_obj
    (4, 4), size (3,) m) each), every side grown by ``grow`` (m)."""
    inside = np.zeros(len(pts), bool)
    for T, size in boxes:
        T = np.asarray(T, float)
        local = (pts - T[:3, 3]) @ T[:3, :3]
        inside |= np.all(np.abs(local) <= np.asarray(size, float) / 2 + grow, axis=1)
    return inside


def _near_claimed(xy: np.ndarray, scene: SceneCloud, own: np.ndarray, T_wt: np.ndarray, reach: float) -> np.ndarray:
    """(N,) bool: which top-down points ``xy`` (N, 2) (table frame) lie within ``reach`` of a
    task object's foreground point (flat grid indices ``own``)."""
    if len(own) == 0:
        return np.zeros(len(xy), bool)
    from scipy.spatial import cKDTree

    p = scene.points.reshape(-1, 3)[own].astype(np.float64)
    tree = cKDTree(((p - T_wt[:3, 3]) @ T_wt[:3, :2]))
    d, _ = tree.query(xy, k=1, distance_upper_bound=reach)
    return np.isfinite(d)


def _standing_box(T_wt: np.ndarray, R_table_obj: np.ndarray, centre_xy: np.ndarray, lw: np.ndarray,
                  top: float) -> Box:
    """The box of horizontal extents ``lw`` (2,) about ``centre_xy`` (2,) (table frame, m),
    turned by ``R_table_obj`` (3, 3), from the table up to ``top`` (m)."""
    T = np.eye(4)
    T[:3, :3] = T_wt[:3, :3] @ R_table_obj
    T[:3, 3] = T_wt[:3, :3] @ np.array([centre_xy[0], centre_xy[1], top / 2]) + T_wt[:3, 3]
    return Box(T, np.array([lw[0], lw[1], top]))


def _box(q: np.ndarray, pts: np.ndarray, T_wt: np.ndarray, config: ObstacleConfig,
         tops: np.ndarray | None = None) -> TableObstacle:
    """The conservative box of one region and its slices: points ``q`` (N, 3) in the table
    frame and ``pts`` (N, 3) in the world; ``tops`` (N,) the heights (m) its tops are taken
    from (None: ``q``'s own)."""
    h_top = q[:, 2] if tops is None else tops
    g, m = config.margin, config.top_margin
    centre, lw, theta = min_area_rect(q[:, :2])
    c, s = np.cos(theta), np.sin(theta)
    R_table_obj = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    top = max(float(percentile(h_top, config.top_percentile)) + m, 2 * g)
    whole = _standing_box(T_wt, R_table_obj, centre, lw + 2 * g, top)
    local = (q[:, :2] - centre) @ R_table_obj[:2, :2]  # along (x) and across (y) the longer side
    n = max(1, int(np.ceil(lw[0] / config.slice_length)))
    edges = np.linspace(-lw[0] / 2, lw[0] / 2, n + 1)
    k = np.clip(np.searchsorted(edges, local[:, 0], side="right") - 1, 0, n - 1)
    parts = []
    for i in range(n):
        sel = k == i
        if np.count_nonzero(sel) >= 3:
            lo, hi = float(local[sel, 1].min()), float(local[sel, 1].max())
            h = max(float(percentile(h_top[sel], config.top_percentile)) + m, 2 * g)
        else:  # no points seen there: the whole width and height
            lo, hi, h = -lw[1] / 2, lw[1] / 2, top
        x0, x1 = edges[i] - (g if i == 0 else 0.0), edges[i + 1] + (g if i == n - 1 else 0.0)  # slices tile the box
        mid = np.array([(x0 + x1) / 2, (lo + hi) / 2])
        xy = centre + R_table_obj[:2, :2] @ mid
        parts.append(_standing_box(T_wt, R_table_obj, xy, np.array([x1 - x0, hi - lo + 2 * g]), h))
    return TableObstacle(whole.T_world_obj, whole.size, pts, tuple(parts))
