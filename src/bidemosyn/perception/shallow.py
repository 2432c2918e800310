"""Objects whose relief is below the depth's resolution: found by colour, posed from their silhouette.

A lying marker 17 mm across, 1.05 m from a stereo camera with a 63 mm baseline, stands half a
disparity pixel above the table; the matcher smooths it into the table's own noise, so no
height threshold finds it. An object is *shallow* where its expected height
(:func:`expected_height`: the demo's, else its category's) is below
``PerceptionConfig.shallow_sigmas`` sigmas of the depth noise measured on the table at its
depth (:func:`relief_limit`). Then:

- **Colour foreground** (:func:`table_colour`, :func:`colour_foreground`): a workspace pixel
  whose chromaticity (CIE a*, b*; lightness is left out, shadows and shading change it) lies
  farther from the table's own than ``colour_sigmas`` robust standard deviations of the
  table's chromaticity (measured on the table plane's points of the same capture), and at
  least ``min_colour`` CIE units, is an object candidate whatever its height, unless it lies
  beside a taller point (:func:`beside_taller`); depth holes that only low points border
  count where their rays meet the table plane (:func:`holes_on_plane`).
- **Silhouette pose** (:func:`silhouette_pose`): a lying round object's top-down footprint is
  its silhouette pixels' (:func:`silhouette_pixels`) viewing rays met with the horizontal
  plane through its axis (its radius above the table). The footprint gives the axis (its
  smallest rectangle's long side, :func:`footprint_axis`), the centre and the length (each
  end corrected for the end face's projection); the radius is the demo's, or on the demo
  itself half the footprint's width corrected for the viewing angle; the height is the
  radius, from the table plane, not from the bent depth. The axis sign comes from the
  silhouette's width profile (the thinner end, :func:`~.pose.end_cue`) where that cue is
  strong against its standard error, else from the demo's estimate.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..capture import Capture, pixel_rays
from .categories import category_prior
from .cloud import Plane, SceneCloud
from .fit import min_area_rect
from .order_stats import median, percentile
from .pose import SKEW_MIN, _pick_sign, cue_standard_error, end_cue, sign_cue_support
from .segment.kmeans import rgb_to_lab
from .spec import ObjectSpec

RAYLEIGH_MEDIAN = float(np.sqrt(2 * np.log(2)))  # median distance from its centre of a 2-D Gaussian, in sigmas


def expected_height(spec: ObjectSpec) -> float:
    """The height (m) the object is expected to have: the demo's (``spec.size``), else the
    geometric mean of its category's height range."""
    if spec.size is not None:
        return float(spec.size[2])
    prior = category_prior(spec.category)
    return float(np.sqrt(prior.size_min[2] * prior.size_max[2]))


def relief_limit(scene: SceneCloud, depth: float) -> float:
    """The relief (m) at camera depth ``depth`` (m) that the depth cannot tell from the table:
    ``shallow_sigmas`` sigmas of the measured noise there (0 on noise-free depth)."""
    return float(scene.config.shallow_sigmas * scene.noise_k * float(depth) ** 2)


def is_shallow(spec: ObjectSpec, limit: float) -> bool:
    """Whether ``spec``'s expected height lies below the relief ``limit`` (m)."""
    return limit > 0 and expected_height(spec) < limit


def workspace_depth(capture: Capture, scene: SceneCloud) -> float:
    """Median camera depth (m) of the workspace's points (0 if none)."""
    z = scene.grid_depth(capture)[scene.in_workspace]
    return float(median(z)) if len(z) else 0.0


class TableColour(NamedTuple):
    """The table's chromaticity in one capture: ``ab`` (2,) the median CIE a*, b* of its
    plane points and ``spread`` (CIE units) the distance from it beyond which a colour is
    no table (``colour_sigmas`` robust sigmas, at least ``min_colour``)."""

    ab: np.ndarray
    spread: float

    def differs(self, rgb: np.ndarray) -> np.ndarray:
        """(N,) bool: which RGB colours (N, 3) uint8 are not the table's."""
        ab = rgb_to_lab(np.asarray(rgb, np.uint8).reshape(-1, 3))[:, 1:]
        return np.hypot(ab[:, 0] - self.ab[0], ab[:, 1] - self.ab[1]) > self.spread


def table_colour(capture: Capture, scene: SceneCloud) -> TableColour | None:
    """:class:`TableColour` of the capture's table: its grid points in the workspace within
    the noise floor of the plane (:meth:`~.cloud.SceneCloud.min_height`); None with fewer
    than 50 of them."""
    cfg = scene.config
    with np.errstate(invalid="ignore"):
        near = scene.in_workspace & (np.abs(scene.height) <= scene.min_height(scene.grid_depth(capture)))
    v, u = np.nonzero(near)
    if len(v) < 50:
        return None
    step = max(1, len(v) // 6000)
    s = scene.stride
    ab = rgb_to_lab(capture.rgb[v[::step] * s, u[::step] * s])[:, 1:].astype(np.float64)
    centre = median(ab, axis=0)
    dist = np.hypot(ab[:, 0] - centre[0], ab[:, 1] - centre[1])
    spread = max(cfg.min_colour, cfg.colour_sigmas * float(median(dist)) / RAYLEIGH_MEDIAN)
    return TableColour(np.asarray(centre, float), spread)


def colour_foreground(capture: Capture, scene: SceneCloud, table: TableColour) -> np.ndarray:
    """(h, w) bool grid: workspace points whose colour is not the table's."""
    fg = np.zeros(scene.valid.shape, bool)
    v, u = np.nonzero(scene.in_workspace)
    s = scene.stride
    fg[v, u] = table.differs(capture.rgb[v * s, u * s])
    return fg


def beside_taller(scene: SceneCloud, relief: float) -> np.ndarray:
    """(h, w) bool grid: the points within ``flying_band_px`` camera pixels (at least one grid
    cell) of a point higher than ``relief`` (m) above the table, and those points. A taller
    object's outline pixels carry its colour at the depth of the surface behind it (the
    matching window straddles the edge): a colour there is no shallow object."""
    import cv2

    with np.errstate(invalid="ignore"):
        tall = scene.valid & (scene.height > relief)
    reach = max(1, int(np.ceil(scene.config.flying_band_px / scene.stride)))
    kernel = np.ones((2 * reach + 1, 2 * reach + 1), np.uint8)
    return cv2.dilate(tall.view(np.uint8), kernel).view(bool)


def holes_on_plane(capture: Capture, scene: SceneCloud, relief: float) -> SceneCloud:
    """``scene`` with its depth holes (invalid grid points) that only points lower than
    ``relief`` (m) above the table border (8-connected regions of holes) where their viewing
    rays meet the table plane (height 0, camera depth along the ray), in the workspace where
    that lies within the workspace points' extent; they stay invalid (``valid``). A hole over
    a shallow object (a dark paint that returns little of a projector's pattern, a matcher's
    failed check) is then no gap in its colour foreground; a hole beside or on a taller
    object (the strip the other eye does not see, a dark gripper) is left out: its ray's
    point on the table would lie behind that object."""
    import cv2

    hole = ~scene.valid
    if not hole.any() or not scene.in_workspace.any():
        return scene
    n_labels, label = cv2.connectedComponents(hole.view(np.uint8), connectivity=8)
    with np.errstate(invalid="ignore"):
        high = scene.valid & ~(scene.height < relief)
    near_high = cv2.dilate(high.view(np.uint8), np.ones((3, 3), np.uint8)).view(bool) & hole
    keep = np.ones(n_labels, bool)
    keep[np.unique(label[near_high])] = False
    hole &= keep[label]
    r, c = np.nonzero(hole)
    s = scene.stride
    o, d = _rays(capture, (r * s).astype(float), (c * s).astype(float))
    n = np.asarray(scene.plane.normal, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (scene.plane.offset - o @ n) / (d @ n)  # d has unit camera z: t is the camera depth
    p = o + t[:, None] * d
    xy = scene.points[scene.in_workspace][:, :2]
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    lo_d, hi_d = scene.config.depth_range
    with np.errstate(invalid="ignore"):
        inside = (t > lo_d) & (t < hi_d) & np.all((p[:, :2] >= lo) & (p[:, :2] <= hi), axis=1)
    r, c, p, t = r[inside], c[inside], p[inside], t[inside]
    points, height, ws = scene.points.copy(), scene.height.copy(), scene.in_workspace.copy()
    depth = np.array(scene.depth if scene.depth is not None else capture.depth[::s, ::s], np.float32)
    points[r, c], height[r, c], ws[r, c], depth[r, c] = p, 0.0, True, t
    return scene._replace(points=points, height=height, in_workspace=ws, depth=depth)


SILHOUETTE_PART = 0.1  # a silhouette's parts: 8-connected pixel regions of at least this share of the largest


def silhouette_pixels(capture: Capture, mask: np.ndarray, table: TableColour) -> tuple[np.ndarray, np.ndarray]:
    """Rows (N,) and columns (N,) of a shallow object's silhouette: the pixels of ``mask``
    (H, W) whose colour is not the table's, in the 8-connected regions of at least
    ``SILHOUETTE_PART`` of the largest one's pixels (an object split by a thin occluder keeps
    both parts; a few stray pixels of another colour, a dark gripper's mismatched depth that
    the clustering joined to the object, are no part of it)."""
    import cv2

    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if len(rows) == 0:
        return np.zeros(0, int), np.zeros(0, int)
    r0, c0 = int(rows[0]), int(cols[0])
    sub = mask[r0: int(rows[-1]) + 1, c0: int(cols[-1]) + 1]
    v, u = np.nonzero(sub)
    other = table.differs(capture.rgb[v + r0, u + c0])
    own = np.zeros(sub.shape, np.uint8)
    own[v[other], u[other]] = 1
    n, label, stats, _ = cv2.connectedComponentsWithStats(own, connectivity=8)
    if n <= 1:
        return np.zeros(0, int), np.zeros(0, int)
    area = stats[1:, cv2.CC_STAT_AREA]
    keep = np.concatenate([[False], area >= SILHOUETTE_PART * area.max()])
    v, u = np.nonzero(keep[label])
    return v + r0, u + c0


class Footprint(NamedTuple):
    """A silhouette on a horizontal plane: ``xy`` (N, 2) table-frame points (m) where the
    pixels' rays meet the plane at ``height`` (m) above the table, ``pitch`` (m) the mean
    spacing of neighbouring pixels there, and the pixels' rows ``v`` (N,) and columns ``u`` (N,)."""

    xy: np.ndarray
    height: float
    pitch: float
    v: np.ndarray
    u: np.ndarray


def _rays(capture: Capture, v: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The camera centre (3,) and the world rays (N, 3), unit camera z, of pixels ``v``, ``u``."""
    rays = pixel_rays(capture.camera.K, capture.camera.T_world_camera, v, u)
    return rays.origin, rays.d_world


def footprint(capture: Capture, plane: Plane, T_world_table: np.ndarray, v: np.ndarray, u: np.ndarray,
              height: float) -> Footprint:
    """The pixels ``v``, ``u`` met with the plane ``height`` (m) above ``plane``, in the table
    frame ``T_world_table`` (4, 4)."""
    o, d = _rays(capture, v.astype(float), u.astype(float))
    n = np.asarray(plane.normal, float)
    s = (plane.offset + height - o @ n) / (d @ n)
    p = o + s[:, None] * d
    q = (p - T_world_table[:3, 3]) @ T_world_table[:3, :3]
    f = float(np.mean(np.asarray(capture.camera.K, float)[[0, 1], [0, 1]]))
    # one pixel at camera depth s spans s / f; on a plane tilted to the ray by its incidence, more
    cos_inc = np.abs(d @ n) / np.linalg.norm(d, axis=1)
    pitch = float(median(s / f / np.sqrt(cos_inc)))
    return Footprint(q[:, :2], float(height), pitch, v, u)


class SilhouettePose(NamedTuple):
    """A shallow lying object's pose from its silhouette, table frame: ``centre`` (3,) (m),
    ``R_table_obj`` (3, 3), ``size`` (3,) (m), ``axis_confident`` (the sign came from its own
    silhouette), ``axis_support`` (that cue in standard errors, see
    :func:`~.pose.sign_cue_support`) and the :class:`Footprint` it came from."""

    centre: np.ndarray
    R_table_obj: np.ndarray
    size: np.ndarray
    axis_confident: bool
    axis_support: float
    footprint: Footprint


def footprint_axis(xy: np.ndarray) -> np.ndarray:
    """The long side's direction (2,) of the smallest rectangle around a lying object's
    footprint (N, 2), without its points beyond the 0.5-99.5th percentiles along and across
    its principal axis (a stray pixel would turn the rectangle). Its long sides are the
    silhouette's, parallel to the axis; the principal axis follows the end faces'
    projections, sheared across the axis when the camera looks at them obliquely (a 46 mm
    square cap turned 30 degrees: 5-9 degrees off)."""
    mu = xy.mean(axis=0)
    _, vec = np.linalg.eigh(np.cov((xy - mu).T))
    proj = (xy - mu) @ vec
    lo, hi = percentile(proj, [0.5, 99.5], axis=0)
    inner = np.all((proj >= lo) & (proj <= hi), axis=1)
    if np.count_nonzero(inner) < 3:
        return vec[:, 1]
    _, _, theta = min_area_rect(xy[inner])
    return np.array([np.cos(theta), np.sin(theta)])


def silhouette_pose(capture: Capture, plane: Plane, T_world_table: np.ndarray, v: np.ndarray, u: np.ndarray,
                    radius: float | None, guess_radius: float, R_ref_table: np.ndarray | None = None,
                    sign_sigmas: float = 0.0, iterations: int = 3) -> SilhouettePose:
    """The pose of a lying round object from its silhouette pixels ``v``, ``u`` (N,) lying on
    ``plane`` (table frame ``T_world_table``). ``radius`` (m): known (the demo's), or None to
    measure it from the footprint's width, starting from ``guess_radius``; ``R_ref_table``
    (3, 3): the demo's orientation in the table frame (the sign where the silhouette gives
    none); ``sign_sigmas``: the standard errors a sign cue needs."""
    cam = (np.asarray(capture.camera.T_world_camera, float)[:3, 3] - T_world_table[:3, 3]) @ T_world_table[:3, :3]
    r = float(radius if radius is not None else guess_radius)
    for _ in range(0 if radius is not None else iterations):
        fp = footprint(capture, plane, T_world_table, v, u, r)
        a = footprint_axis(fp.xy)
        b = np.array([-a[1], a[0]])
        w0, w1 = percentile(fp.xy @ b, [0.5, 99.5])
        # the sides' tangent rays meet the axis plane r / cos(theta) from the axis
        c = ((w0 + w1) / 2) * b + float(np.mean(fp.xy @ a)) * a
        off = abs(float((cam[:2] - c) @ b))
        cos_t = (cam[2] - r) / np.hypot(off, cam[2] - r)
        r = max(0.5 * (w1 - w0 + fp.pitch) * cos_t, 1e-3)
    fp = footprint(capture, plane, T_world_table, v, u, r)
    a = footprint_axis(fp.xy)
    b = np.array([-a[1], a[0]])
    t, w = fp.xy @ a, fp.xy @ b
    (t0, t1), (w0, w1) = percentile(t, [0.5, 99.5]), percentile(w, [0.5, 99.5])
    t0, t1 = t0 - fp.pitch / 2, t1 + fp.pitch / 2
    u0 = (w0 + w1) / 2
    H = float(cam[2])
    ends = []
    for te, out in ((t0, -1.0), (t1, 1.0)):
        # the end face's bottom edge (camera beyond this end) or its top edge (camera inward)
        # projects outward onto the axis plane
        delta = out * float((cam[:2] - (te * a + u0 * b)) @ a)
        reach = r * abs(delta) / (H if delta > 0 else max(H - 2 * r, 1e-3))
        ends.append(te - out * reach)
    t0, t1 = ends
    centre2 = ((t0 + t1) / 2) * a + u0 * b
    half = np.abs(w - u0)
    cue = end_cue(t, half)
    se = cue_standard_error(t, half) if sign_sigmas > 0 else 0.0
    strong = abs(cue) >= SKEW_MIN and abs(cue) >= sign_sigmas * se
    sgn, confident = _pick_sign(a, cue if strong else 0.0, R_ref_table)
    support = sign_cue_support(sgn * cue, se)
    a, b = sgn * a, sgn * b
    R = np.stack([[a[0], a[1], 0.0], [b[0], b[1], 0.0], [0.0, 0.0, 1.0]], axis=1)
    return SilhouettePose(np.array([centre2[0], centre2[1], r]), R, np.array([t1 - t0, 2 * r, 2 * r]),
                          bool(confident), float(support), fp)


def surface_points(capture: Capture, T_world_table: np.ndarray, pose: SilhouettePose) -> tuple[np.ndarray, np.ndarray]:
    """(M, 3) world points where the footprint's pixel rays meet the lying cylinder of
    ``pose`` (its side, within its length): the object's visible surface, and (M,) the
    indices of their pixels in the footprint; rays that miss it (the silhouette's mixed
    outline pixels) give none."""
    fp = pose.footprint
    o, d = _rays(capture, fp.v.astype(float), fp.u.astype(float))
    R = T_world_table[:3, :3] @ pose.R_table_obj
    c = T_world_table[:3, :3] @ pose.centre + T_world_table[:3, 3]
    a = R[:, 0]
    r, half = float(pose.size[1]) / 2, float(pose.size[0]) / 2
    oc = o - c
    o_p = oc - (oc @ a) * a
    d_p = d - (d @ a)[:, None] * a
    A = np.einsum("ij,ij->i", d_p, d_p)
    B = 2 * (d_p @ o_p)
    C = float(o_p @ o_p) - r * r
    disc = B * B - 4 * A * C
    hit = np.flatnonzero(disc >= 0)
    s = (-B[hit] - np.sqrt(disc[hit])) / (2 * A[hit])
    p = o + s[:, None] * d[hit]
    within = np.abs((p - c) @ a) <= half
    return p[within], hit[within]
