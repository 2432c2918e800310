"""Object pose and box size from masked 3-D points (Eq. 8-9 of the paper, made unbiased).

Eq. 8-9 take the centroid and the principal axes (PCA) of the object's points. The
visible-surface centroid is biased toward the camera, so for known shapes the position
comes from a primitive fit (:mod:`.fit`) instead, in a frame whose z axis is the
estimated table normal and whose z = 0 is the plane the object stands on (the table, or
the top of the object beneath it: :mod:`.support`):

- ``cylinder`` upright: concentric circle fit of the near-side wall (horizontal faces,
  such as a shoulder, join it with their outer edges), height from the plane to the top.
- ``cylinder`` lying: horizontal PCA gives the axis (on noisy depth, the direction about
  which the points fit the cross-section: :func:`~.fit.lying_axis`), a circle tangent to
  the table gives the cross-section; the axis sign comes from the silhouette's third moment.
- ``mug``: an upright cylinder whose x axis points to the handle.
- ``spout``: an upright cylinder (a pump bottle) whose x axis points to its spout.
- ``box``: minimum-area rectangle of the footprint.
- ``generic``: Eq. 8-9 literally (centroid + PCA, signs by third moments), with the
  centre moved to the middle of the extents. An object rests on its plane, so the principal
  axis nearest the table normal is snapped to it (PCA of a flat object's visible top tilts it
  by a few degrees; a lying round object's roll about its axis is otherwise arbitrary) and
  its extent runs from the plane up.

Where the shape cannot tell an axis sign (an axial object's yaw, a box's 180 degrees, a
plain cylinder's ends), it follows ``T_ref_obj``: the demo's own estimate of the object.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .categories import category_prior
from .cloud import Plane
from .fit import (concentric_circles, end_contrast, lying_axis, min_area_rect, profile_skew, tangent_circle,
                  visible_end_contrast, weighted_skew)
from .isolated import isolated_points
from .order_stats import median, percentile
from .silhouette import OutlineRays, fit_upright, outside_share
from .spec import ObjectSpec

SKEW_MIN = 0.15  # |third moment| (or |end contrast|) below this is no evidence for an axis sign
TOP_BAND = 0.006  # top-face band excluded from wall fits (m)
MIN_POINTS = 20
CLOSED_CORE_SHARE = 0.75  # a closed top: this share of the points round its axis in its top band (closed_top)
TOP_NOISE_SIGMAS = 5.0  # the top face: points within this many depth-noise sigmas below the 99.5th percentile
ROUND_TOL = 0.0008
HANDLE_GAP = 0.004  # m: a hollow object's wall lies within this of its rim's outer edge (a handle beyond)
RIM_OUTER_PCT = 95  # percentile of a hollow object's rim points' distances from its centre: its outer edge
SPOUT_REACH = 1.5  # a spout's points lie beyond this many body radii from the axis
SPOUT_BODY = 0.6  # the lower share of a pump bottle's height that is its body
SQUARE_TOL = 0.004  # m: footprint sides closer than this (about the footprint's own error) make a square
FACE_SLAB = 0.002  # m: half-thickness of the height slab in which a horizontal face's points lie (clean depth)
FACE_DENSITY = 4.0  # a face's points per metre of height, over the object's average, at least
EDGE_SECTORS = 36  # directions around the axis in which a face's outer edge is sampled
OUTLINE_OUT_SHARE = 0.05  # share of a prism's points beyond SQUARE_TOL outside a rectangle that makes it no outline of its footprint
STRAY_SHARE = 0.1  # share of a box's points above its top face that are not the box's own
BOOTSTRAP_RESAMPLES = 16  # resamples of an object's points that measure its sign cue's standard error
HANDLE_REACH = 0.006  # m: a handle's points lie farther than this outside the cup's circle (clean depth)
HANDLE_MAX_REACH = 0.08  # m: a handle's points lie within this of the cup's wall
HANDLE_SPAN_DEG = 60.0  # a handle's bar, seen from the cup's axis, lies within this angle of its densest direction
NOISE_SIGMAS = 3.0  # a noise-widened distance grows by this many sigmas of the depth noise
PRISM_SIDES = (6, 8)  # regular prisms whose wall a circle fits within ROUND_TOL (an octagon's corners stick out by 8 %)
PRISM_FIT_RATIO = 0.5  # a regular polygon replaces the circle where its wall residual is below this share of the circle's
FOOT_BODY = 0.25  # share of an upright object's height below which its points are left out of its all-points footprint
PRISM_BODY = 0.9  # the wall bands fitted as a polygon: circles of at least this share of the widest (not a neck or cap)
PRISM_YAW_STEPS = 45  # yaws tried per polygon, over one face's turn (1 deg for an octagon)
OUTLINE_POINTS_OUT = 0.5  # share of an object's points outside its outline's footprint that makes it a part's outline
PRISM_POINTS = 256  # wall points a polygon is fitted to at most, evenly spread over them (the medians barely move)


class PoseResult(NamedTuple):
    """``T_world_obj`` (4, 4), ``size`` (3,), whether the x-axis sign came from the
    object's own shape (``axis_confident``), ``axis_support``: the object's own shape
    cue for that sign, in standard errors of the cue (positive: for it, negative: against
    it, 0: no cue measured; see :func:`sign_cue_support`), and ``axis_hidden``: an end of
    a lying object is hidden (occluded) and its visible end neither decided the sign nor
    lies level with its middle (the hidden end then being the thin one), so the capture
    shows too little of the object to check a sign taken from the reference."""

    T_world_obj: np.ndarray
    size: np.ndarray
    axis_confident: bool
    axis_support: float = 0.0
    axis_hidden: bool = False


def table_frame(plane: Plane) -> np.ndarray:
    """``T_world_table`` (4, 4): z the table normal, x world x projected, origin on the
    plane below the world origin."""
    z = plane.normal / np.linalg.norm(plane.normal)
    x = np.array([1.0, 0.0, 0.0]) - z[0] * z
    if np.linalg.norm(x) < 1e-6:
        x = np.array([0.0, 1.0, 0.0]) - z[1] * z
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.stack([x, np.cross(z, x), z], axis=1)
    T[:3, 3] = z * plane.offset
    return T


def _frame(x_t: np.ndarray) -> np.ndarray:
    """Rotation (table frame) with z up and x the horizontal direction ``x_t`` (2,)."""
    x = np.array([x_t[0], x_t[1], 0.0]) / np.linalg.norm(x_t)
    return np.stack([x, np.cross([0.0, 0.0, 1.0], x), [0.0, 0.0, 1.0]], axis=1)


def _ref_R_table(T_ref: np.ndarray | None, T_wt: np.ndarray) -> np.ndarray | None:
    return None if T_ref is None else T_wt[:3, :3].T @ np.asarray(T_ref)[:3, :3]


def _yaw_from_ref(R_ref_t: np.ndarray | None) -> np.ndarray:
    """The reference's x axis projected on the table (2,), or table x."""
    if R_ref_t is not None:
        for col in (0, 1):
            v = R_ref_t[:2, col]
            if np.linalg.norm(v) > 0.2:
                return v if col == 0 else np.array([v[1], -v[0]])
    return np.array([1.0, 0.0])


def _pick_sign(axis: np.ndarray, skew: float, R_ref_t: np.ndarray | None, col: int = 0) -> tuple[float, bool]:
    """Sign of ``axis``: from the shape's skew when strong, else the reference's column
    ``col``, else a canonical choice (positive table x, then y)."""
    if abs(skew) >= SKEW_MIN:
        return (1.0 if skew > 0 else -1.0), True
    ref = R_ref_t[: len(axis), col] if R_ref_t is not None else None
    if ref is not None and abs(axis @ ref) > 1e-3:
        return float(np.sign(axis @ ref)), False
    lead = axis[np.argmax(np.abs(axis) > 1e-3)]
    return float(np.sign(lead) or 1.0), False


def _heights(h: np.ndarray, occ: np.ndarray | None = None, sigma: float = 0.0) -> tuple[float, float]:
    """Bottom and top heights above the plane the object stands on. It rests on that plane, so
    its bottom is the plane (0) whatever part of it is seen: a camera above a flat object sees
    only its top face (a 2-4 cm box seen from overhead), and a bottom taken from the lowest
    visible points would collapse its height to 0 and lift its centre by half its height.

    The top is the 99.5th percentile of the heights; with depth noise ``sigma`` (m, at the
    object's depth) that sits about 2.6 sigma above the top face, so the top is then the
    median of the points within ``TOP_NOISE_SIGMAS`` sigma below that percentile (the top
    face's own points: the median of a flat face's noisy heights is its height)."""
    top = float(percentile(h, 99.5))
    if sigma > 0:
        band = h[h >= top - TOP_NOISE_SIGMAS * sigma]
        if len(band) >= MIN_POINTS:
            top = float(median(band))
    return 0.0, top


def closed_top(xy: np.ndarray, h: np.ndarray, sigma: float) -> bool:
    """Whether an upright object's top is a closed face (a cap, a lid) rather than a rim
    round an opening, from its points' table-frame ``xy`` (N, 2) and heights ``h`` (N,)
    under depth noise ``sigma`` (m). The top band is the points within
    ``TOP_NOISE_SIGMAS`` sigma below the 99.5th percentile of the heights; the top is closed
    when more than half of the points within half the band's radius of its centre (its
    90th percentile distance from the band's median) lie in it, and the disc within a
    quarter of that radius holds at least a quarter of its area share of those points (a
    quarter of them, quartered), at least three quarters of them in the band. A closed
    face spreads its points over the axis, and its noise leaves 1 % of them below the band
    (2.4 sigma below the face); through an opening the points round the axis are the inside,
    far below the rim (a mug's floor), or none (a bottle's neck, whose rim lies within half
    the radius of a band that reaches its shoulder)."""
    if sigma <= 0 or len(h) < MIN_POINTS:
        return False
    disc = _top_band_disc(xy, h, sigma)
    if disc is None:
        return False
    band, r, radius = disc
    inner, core = r <= radius / 2, r <= radius / 4
    n_inner, n_core = int(inner.sum()), int(core.sum())
    return (n_inner >= MIN_POINTS and float(band[inner].mean()) > 0.5
            and n_core > 0 and n_core >= n_inner / 16 and float(band[core].mean()) >= CLOSED_CORE_SHARE)


def closed_top_height(xy: np.ndarray, h: np.ndarray, sigma: float) -> float | None:
    """The height (m) of a closed top's face: the median height of the top band's points
    (within ``TOP_NOISE_SIGMAS`` sigma below the 99.5th percentile of ``h`` (N,)) that lie
    within half the band's radius of its centre (table-frame ``xy`` (N, 2)), where a
    closed face covers the axis and no wall stands (a cap's wall and a neck below it would
    pull a median of the whole band down); None where fewer than ``MIN_POINTS`` lie there
    (a dark cap the depth barely sees): no face measured."""
    disc = _top_band_disc(xy, h, sigma)
    if disc is None:
        return None
    band, r, radius = disc
    face = band & (r <= radius / 2)
    return float(median(h[face])) if face.sum() >= MIN_POINTS else None


def _top_band_disc(xy: np.ndarray, h: np.ndarray, sigma: float) -> tuple[np.ndarray, np.ndarray, float] | None:
    """The top band of an upright object's points (table-frame ``xy`` (N, 2), heights ``h``
    (N,)) under depth noise ``sigma`` (m), as :func:`closed_top` and
    :func:`closed_top_height` read it: the band (N,) bool (within ``TOP_NOISE_SIGMAS`` sigma
    below the 99.5th percentile of ``h``), every point's distance (N,) (m) from the band's
    median ``xy``, and the band's radius (m, the 90th percentile of its points' distances);
    None where fewer than ``MIN_POINTS`` lie in the band."""
    band = h >= float(percentile(h, 99.5)) - TOP_NOISE_SIGMAS * sigma
    if band.sum() < MIN_POINTS:
        return None
    r = np.linalg.norm(xy - median(xy[band], axis=0), axis=1)
    return band, r, float(percentile(r[band], 90.0))


def reference_closed_top(T_world_obj: np.ndarray, size: np.ndarray, points: np.ndarray, sigma: float) -> bool:
    """:func:`closed_top` of a reference estimate (the demo's): its points (N, 3, world) in
    its own frame (``T_world_obj`` (4, 4), centred on its box of ``size`` (3,)), heights
    from its bottom, under its depth noise ``sigma`` (m). A capture of the same object
    follows it: an upper tail of fattened depth over a capture's cap can hide its face from
    the capture's own test, and the two tops must be measured alike for their difference
    to hold. False where the reference's noise lies within the top band (its top was then
    the percentile, closed or not)."""
    if top_band_depth(sigma) <= TOP_BAND:
        return False
    T = np.asarray(T_world_obj, float)
    q = (np.asarray(points, float) - T[:3, 3]) @ T[:3, :3]
    return closed_top(q[:, :2], q[:, 2] + float(size[2]) / 2, sigma)


def horizontal_faces(h: np.ndarray, extent: float, sigma: float = 0.0) -> np.ndarray:
    """(N,) bool: points on a horizontal face (a shoulder, a floor seen through an opening,
    a step), found from their heights ``h`` (N,) alone: a face packs many points into one
    height, a wall spreads them over its height. A point is on a face when the points
    within ``FACE_SLAB`` (or 3 noise sigmas) of its height are more than ``FACE_DENSITY``
    times denser per metre of height than the object's points spread evenly over its
    ``extent`` (m)."""
    if len(h) < MIN_POINTS or extent <= 0:
        return np.zeros(len(h), bool)
    w = max(FACE_SLAB, 3.0 * sigma)
    hs = np.sort(h)
    n_slab = np.searchsorted(hs, h + w, side="right") - np.searchsorted(hs, h - w, side="left")
    return (n_slab >= MIN_POINTS) & (n_slab / (2 * w) > FACE_DENSITY * len(h) / extent)


def _face_edges(xy: np.ndarray, h: np.ndarray, face: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The outer edge of every horizontal face of an upright object that lies around its
    axis: per face (a run of ``face`` points within ``FACE_SLAB`` of each other in height)
    seen in at least half of ``EDGE_SECTORS`` directions from the axis guess ``c`` (2,),
    its farthest point from ``c`` in each of them. Seen from above, a wall hides nothing of
    a face's edge, so a shoulder's edge is the body's circle even where no wall is in view;
    a face off to one side (a handle's bar) is no circle around the axis, and a face
    narrower than the object above it (a cup's floor, seen through its opening) is cut by
    the rim's shadow. Returns the edge points (M, 2) and their face index (M,)."""
    idx = np.flatnonzero(face)
    if len(idx) == 0:
        return np.zeros((0, 2)), np.zeros(0, int)
    idx = idx[np.argsort(h[idx], kind="stable")]
    split = np.flatnonzero(np.diff(h[idx]) > FACE_SLAB) + 1
    out_xy, out_band = [], []
    for part in np.split(idx, split):
        if len(part) < MIN_POINTS:
            continue
        rel = xy[part] - c
        sector = np.floor((np.arctan2(rel[:, 1], rel[:, 0]) + np.pi) / (2 * np.pi) * EDGE_SECTORS).astype(int)
        sector = np.minimum(sector, EDGE_SECTORS - 1)
        dist = np.hypot(rel[:, 0], rel[:, 1])
        order = np.lexsort((-dist, sector))
        first = order[np.flatnonzero(np.diff(sector[order], prepend=-1))]  # the farthest point of each sector
        if len(first) < EDGE_SECTORS // 2:  # not around the axis (a handle's bar): no circle of the body
            continue
        above = h > h[part].max() + FACE_SLAB
        if above.any() and float(median(dist[first])) < float(percentile(np.hypot(*(xy[above] - c).T), 90)) - FACE_SLAB:
            continue  # narrower than what stands above it: a floor seen through an opening, its edge the rim's shadow
        out_xy.append(xy[part][first])
        out_band.append(np.full(len(first), len(out_band)))
    if not out_xy:
        return np.zeros((0, 2)), np.zeros(0, int)
    return np.concatenate(out_xy), np.concatenate(out_band)


class PrismFit(NamedTuple):
    """A regular polygon fitted to an upright object's wall (:func:`prism_fit`): ``sides``,
    ``inradius`` (m, the half width across its faces), ``yaw`` (rad, of a face's normal in the
    table frame) and ``residual`` (m, the median distance of the points from its outline)."""

    sides: int
    inradius: float
    yaw: float
    residual: float


def prism_fit(xy: np.ndarray, c: np.ndarray, sides: int, steps: int = PRISM_YAW_STEPS) -> PrismFit:
    """The regular ``sides``-gon centred on ``c`` (2,) that fits the wall points ``xy`` (N, 2)
    (table frame, m) best: for each of ``steps`` yaws over one face's turn, every point's
    distance along the nearest face normal (the polygon's support function: ``rho cos``
    of its angle to that normal) and the inradius their median; the yaw of the smallest
    median deviation from it wins (the first of equal ones)."""
    rel = np.asarray(xy, float) - np.asarray(c, float)
    rho, theta = np.hypot(rel[:, 0], rel[:, 1]), np.arctan2(rel[:, 1], rel[:, 0])
    face = 2 * np.pi / sides
    yaws = np.arange(steps) * face / steps
    # along the nearest face normal: rho cos(angle to it), that angle within half a face's turn
    s = rho * np.cos((theta - yaws[:, None] + face / 2) % face - face / 2)  # (steps, N)
    a = np.median(s, axis=1)
    res = np.median(np.abs(s - a[:, None]), axis=1)
    i = int(np.argmin(res))
    return PrismFit(sides, float(a[i]), float(yaws[i]), float(res[i]))


def _prism_inradius(fit_xy: np.ndarray, c: np.ndarray, r: float, radii: np.ndarray, band: np.ndarray) -> float | None:
    """The inradius (m) of the regular prism (:data:`PRISM_SIDES`) whose outline fits the
    wall's body bands (circles of at least ``PRISM_BODY`` of the widest, radius ``r``) better
    than their circles by ``PRISM_FIT_RATIO``, and from whose circles they stray at least
    that share of what the polygon's own outline does (:func:`polygon_circle_residual`),
    or None (round). A circle fits an octagon's wall within ``ROUND_TOL`` (0.5 mm on a bottle
    52.7 mm across its faces) and lies between its faces and its corners (54 mm across);
    across its faces, where a side pinch holds it, it is 52.7 mm."""
    body = radii[band] >= PRISM_BODY * r
    if body.sum() < MIN_POINTS:
        return None
    pick = np.flatnonzero(body)[:: -(-int(body.sum()) // PRISM_POINTS)]  # every k-th: at most PRISM_POINTS
    xy = fit_xy[pick]
    circle = float(median(np.abs(np.linalg.norm(xy - c, axis=1) - radii[band][pick])))
    best = min((prism_fit(xy, c, n) for n in PRISM_SIDES), key=lambda f: f.residual)
    if not best.residual < PRISM_FIT_RATIO * circle:
        return None
    # the wall must stray from its circle as that polygon would: a round wall whose circle fit
    # is a little rough (0.3 mm on the twin's 66 mm round bottle) is no hexagon (1 mm)
    return best.inradius if circle > PRISM_FIT_RATIO * polygon_circle_residual(xy, c, best) else None


def polygon_circle_residual(xy: np.ndarray, c: np.ndarray, fit: PrismFit) -> float:
    """Metres: the median distance from their circle of the points of the polygon ``fit``'s
    outline seen in the directions of the points ``xy`` (N, 2) from ``c`` (2,): how far a
    wall of that shape strays from a circle fitted to it."""
    rel = np.asarray(xy, float) - np.asarray(c, float)
    normals = fit.yaw + 2 * np.pi * np.arange(fit.sides) / fit.sides
    off = np.abs((np.arctan2(rel[:, 1], rel[:, 0])[:, None] - normals + np.pi) % (2 * np.pi) - np.pi).min(axis=1)
    rho = fit.inradius / np.cos(off)
    return float(median(np.abs(rho - median(rho))))


def above_foot(h: np.ndarray, bottom: float, top: float) -> np.ndarray:
    """(N,) bool: the points of heights ``h`` (N,) (m) above an upright object's foot, the
    lowest ``FOOT_BODY`` of its height from ``bottom`` to ``top``: near the table, a depth
    camera's noise and the flying pixels of the table behind the object pass for its points,
    out to where their rays meet the table."""
    return h >= bottom + FOOT_BODY * (top - bottom)


def top_band_depth(sigma: float) -> float:
    """How far (m) below an upright object's top (the 99.5th percentile of its heights) its
    top band reaches: ``TOP_BAND``, or ``NOISE_SIGMAS`` sigma of the depth noise ``sigma``
    (m) where that is deeper. Under noise that percentile sits about 2.6 sigma above the top
    face, and a 6 mm band holds only the noise's upper tail: a few of a mug's rim points,
    whose circle put the demo's mug 11 mm toward the camera under ``stereo`` (5-7 mm of
    noise) and turned its handle's direction, read from that centre, by 10.7 degrees."""
    return max(TOP_BAND, NOISE_SIGMAS * float(sigma))


class UprightFit(NamedTuple):
    """An upright round or prism object (:func:`_upright_cylinder`), table frame: axis ``c``
    (2,, m; a prism's outline centre), radius ``r`` (m; a prism's half width across its
    narrow side), ``bottom`` and ``top`` heights (m), ``footprint`` (2,, m, long side first)
    and ``yaw`` (rad): the direction of the footprint's long side where its outline is a
    rectangle, NaN where it is round (a circle, a regular prism's inradius)."""

    c: np.ndarray
    r: float
    bottom: float
    top: float
    footprint: np.ndarray
    yaw: float = float("nan")


def _upright_cylinder(q, cam_t, occ, ref_size, band_size=0.01, hollow=False, sigma=0.0, face_sigma=0.0,
                      ref_closed=None):
    """:class:`UprightFit` of an upright round or prism object, fitted to its camera-facing
    wall. ``hollow`` (a mug) and round: the axis is the centre of the rim (the top band,
    whole from above) and the radius at least the rim's outer edge; a hollow prism's top
    outline is the rim's points around the rim's own circle (the near wall's circle, fitted
    to a flat face, sits toward the camera and cuts the rim's far side and corners off).
    Seen steeply from above, the wall shows little, and the cup's floor, seen through the
    opening, pulls the wall's circle in and toward the camera. Horizontal faces
    (a shoulder, the floor) are no wall: their outer edges join the fit as circles of their
    own (``face_sigma``: the depth noise (m) the faces are found under). The top band
    (:func:`top_band_depth`) is at least ``NOISE_SIGMAS`` sigma deep."""
    xy, h = q[:, :2], q[:, 2]
    bottom, top = _heights(h, occ, sigma)
    seen_top = top  # the highest points seen: the top band, the faces and the foot are measured from it
    near_top = h > top - 0.01
    if ref_size is not None and ref_size[2] > top - bottom + 0.003 and \
            occ[near_top].sum() >= max(3, 0.3 * near_top.sum()):  # the top is hidden, not low
        top = bottom + float(ref_size[2])
    elif sigma <= 0 and not hollow and top_band_depth(face_sigma) > TOP_BAND and (
            closed_top(xy, h, face_sigma) if ref_closed is None else ref_closed):  # a capture follows its demo
        # noise deeper than the top band: a closed top is a flat face, its height its own
        # points' median rather than the noise's upper tail (2.6 sigma above it)
        face = closed_top_height(xy, h, face_sigma)
        top = seen_top = top if face is None else face
    top_band = h >= seen_top - top_band_depth(face_sigma)
    c = median(xy[top_band], axis=0) if top_band.sum() >= 3 else median(xy, axis=0)
    body = np.ones(len(h), bool)
    rim_c, rim = None, 0.0
    if hollow and top_band.sum() >= MIN_POINTS:
        # the rim, whole from above, gives the axis guess and the body's reach: a handle on
        # the camera's side is no wall (it would take a third of the wall's points)
        c, _, w = concentric_circles(xy[top_band], np.zeros(int(top_band.sum()), int))
        rim_c, rim = c, float(percentile(np.linalg.norm(xy[top_band][w > 0] - c, axis=1), RIM_OUTER_PCT))
        body = np.linalg.norm(xy - c, axis=1) <= rim + HANDLE_GAP
    face = horizontal_faces(h, seen_top - bottom, face_sigma) & ~top_band
    radii = np.array([np.nan])
    for _ in range(2):
        d = cam_t[:2] - c
        d /= max(np.linalg.norm(d), 1e-9)
        wall = (~top_band) & (~face) & body & (((xy - c) @ d) > 0) & (h > bottom + 0.002)
        fit_xy, band = xy[wall], np.floor((h[wall] - bottom) / band_size).astype(int)
        edge_xy, edge_band = _face_edges(xy, h, face, c)
        if len(band) + len(edge_band) < MIN_POINTS:  # a flat object: use everything
            fit_xy, band = xy, np.floor((h - bottom) / band_size).astype(int)
            edge_xy, edge_band = np.zeros((0, 2)), np.zeros(0, int)
        if len(band):
            band -= band.min()
        fit_xy = np.concatenate([fit_xy, edge_xy])
        band = np.concatenate([band, edge_band + (int(band.max()) + 1 if len(band) else 0)])
        c, radii, _ = concentric_circles(fit_xy, band)
        counts = np.bincount(band, minlength=len(radii))
    r = float(np.nanmax(np.where(counts >= 8, radii, np.nan))) if np.any(counts >= 8) else float(np.nanmax(radii))
    res = np.abs(np.linalg.norm(fit_xy - c, axis=1) - radii[band])
    footprint = np.array([2 * r, 2 * r])
    if float(median(res)) > ROUND_TOL and top_band.sum() >= MIN_POINTS:
        # maybe not round (a square or octagonal prism): the outline of its widest face (a
        # shoulder's edge), or else the top outline, fully visible from above, gives a
        # rectangle, and then the footprint of all its points (a top partly hidden by the
        # robot or seen edge-on from afar leaves only part of its outline); the first that
        # the object's points do not stick out of (a cup's: not tested, its handle does)
        # and that the wall fits better than the circle wins
        tb = xy[top_band]
        if rim_c is not None:  # a cup's rim: around the rim's own centre, out to its outer edge (a prism's corners)
            tb = tb[np.linalg.norm(tb - rim_c, axis=1) <= rim + HANDLE_GAP]
        else:
            tb = tb[np.linalg.norm(tb - c, axis=1) < r + 0.004]
        if len(edge_band):
            reach = [float(median(np.linalg.norm(edge_xy[edge_band == k] - c, axis=1))) for k in range(edge_band.max() + 1)]
            tb = edge_xy[edge_band == int(np.argmax(reach))]
        outlines = [lambda: (_footprint_rect if rim_c is not None else min_area_rect)(tb)] if len(tb) >= MIN_POINTS else []
        if not hollow:  # a cup's handle joins its wall below the rim: its points are no footprint
            upper = above_foot(h, bottom, seen_top)
            outlines.append(lambda: _footprint_rect(xy[upper] if upper.sum() >= MIN_POINTS else xy))
        for outline in outlines:
            rc, rsize, theta = outline()
            ax = np.array([np.cos(theta), np.sin(theta)])
            d = fit_xy - rc
            dx, dy = np.abs(d @ ax) - rsize[0] / 2, np.abs(d @ np.array([-ax[1], ax[0]])) - rsize[1] / 2
            rect_res = np.abs(np.maximum(dx, dy))
            if not hollow:
                d = xy - rc
                out = np.maximum(np.abs(d @ ax) - rsize[0] / 2, np.abs(d @ np.array([-ax[1], ax[0]])) - rsize[1] / 2)
                if float(np.mean(out > SQUARE_TOL)) > OUTLINE_OUT_SHARE:
                    continue  # a partial outline (a top partly hidden or cut): the body sticks out of it
            if float(median(rect_res)) < float(median(res)):
                return UprightFit(rc, float(rsize[1]) / 2, bottom, top, rsize, float(theta))
    if not hollow and (a := _prism_inradius(fit_xy, c, r, radii, band)) is not None:
        # a regular prism (an octagonal bottle): its width across the faces is the round
        # shape's; the collision cylinder's ROUND_MARGIN covers its corners but for what sticks
        # out farther (an octagon's corners lie 8 % of the inradius out: 2.2 mm on 52.7 mm)
        r = a
        footprint = np.array([2 * r, 2 * r])
    if hollow and top_band.sum() >= MIN_POINTS:  # round: the rim, whole from above, gives centre and outer edge
        c, _, w = concentric_circles(xy[top_band], np.zeros(int(top_band.sum()), int))
        ring = np.linalg.norm(xy[top_band][w > 0] - c, axis=1)  # not a handle level with the rim
        r = max(r, float(percentile(ring, RIM_OUTER_PCT)))
        footprint = np.array([2 * r, 2 * r])
    return UprightFit(c, r, bottom, top, footprint)


def upright_round(spec: ObjectSpec) -> bool:
    """Whether ``spec`` may be an upright round object (shape ``cylinder`` or ``mug``, resting
    upright or either way): the one whose axis and radius its colour outline can refine
    (:func:`with_outline`)."""
    return (spec.shape or category_prior(spec.category).shape) in ("cylinder", "mug") and spec.rests in ("upright", "any")


class OutlineBlend(NamedTuple):
    """An upright round object's axis ``c`` (2,, table frame, m) and radius ``r`` (m; a
    square's half width) from its depth fit and its outline's (:func:`with_outline`), the
    outline's weight (0-1), the blended ``footprint`` (2,, m) and the outline's ``yaw``
    (rad: a square's face normal; NaN: round)."""

    c: np.ndarray
    r: float
    weight: float
    footprint: np.ndarray
    yaw: float = float("nan")


def with_outline(fit: UprightFit, outline: OutlineRays | None, T_world_table: np.ndarray, sigma: float,
                 margin: float, prism: bool = True, over_top: bool = False,
                 points: np.ndarray | None = None) -> OutlineBlend:
    """The axis and radius of a round upright ``fit`` (its depth fit) combined with those its
    colour ``outline`` gives (:func:`~.silhouette.fit_upright`), each weighted by the inverse
    square of its error: the depth noise ``sigma`` (m) at the object for the depth fit (the
    wall's depth is bent by about that much), a pixel's width at the object for the outline.
    Clean depth keeps the depth fit; on a stereo camera's depth (sigma 5-7 mm, a pixel
    2 mm) the outline carries most of the weight. The outline is left out where its rays
    miss it by more than a pixel (median: no outline of one round or square body, such as a
    silhouette joined to a neighbour of the same colour), where its axis lies outside the
    depth fit's circle by more than ``NOISE_SIGMAS`` of their joint error, where it is
    not determined
    (:func:`~.silhouette.fit_upright` None), and where most of the object's own ``points``
    ((N, 3), table frame; above its foot, :func:`above_foot`) lie outside its footprint by
    more than a pixel and ``NOISE_SIGMAS`` sigma (``OUTLINE_POINTS_OUT``: the outline of a
    part of it, such as a cup's floor seen through its opening, whose square's rays missed it
    by 0.05 mm with 70 % of the cup's points outside it; a cup's handle holds a tenth of
    them, and correct outlines leave out at most 15 %). A square that fails so is fitted
    again as a circle (a square fitted to two faces of an octagonal cup left 60 % out). The outline tells a round footprint from a
    square one itself (the depth fit's rectangle under such noise can be a square bottle's
    80 mm wide); the blended footprint is the two footprints' blend, long side first.
    ``prism`` False: the outline is a circle (no square is fitted). ``over_top``: the object
    is as wide at its top as below (a cup), and where its lower body's rays do not determine
    a fit (its flanks' walls hidden under its rim, seen steeply from above) the fit on all
    its rays, those over its top grazing the rim, is tried (:func:`~.silhouette.fit_upright`).
    ``margin`` (m): an outline ray whose
    outside neighbour lies this much in front of where it grazes the object is an
    occluder's."""
    none = OutlineBlend(fit.c, fit.r, 0.0, fit.footprint, fit.yaw)
    if outline is None or sigma <= 0:
        return none
    args = (outline, T_world_table, fit.c, fit.r, fit.top - fit.bottom, max(margin, NOISE_SIGMAS * sigma))
    joint = float(np.hypot(sigma, outline.pixel_m))
    body = None
    if points is not None:
        q = np.asarray(points, float)
        body = q[above_foot(q[:, 2], fit.bottom, fit.top), :2]

    def contains(f) -> bool:  # the object's own points lie within its footprint, most of them
        return body is None or outside_share(f, body, outline.pixel_m + NOISE_SIGMAS * sigma) <= OUTLINE_POINTS_OUT

    top_face = False
    sil = fit_upright(*args, squares=prism)
    if sil is None and over_top:  # its flanks not seen: a cup's walls hidden under its rim
        top_face = True
        sil = fit_upright(*args, squares=prism, over_top=True)
    if sil is not None and not contains(sil):
        sil = fit_upright(*args, squares=False, over_top=top_face) if np.isfinite(sil.yaw) else None
        sil = sil if sil is not None and contains(sil) else None  # a square fitted to a part: the circle
    if sil is None or sil.residual > outline.pixel_m or np.linalg.norm(sil.c - fit.c) > fit.r + NOISE_SIGMAS * joint:
        return none
    w = sigma ** 2 / (sigma ** 2 + outline.pixel_m ** 2)
    return OutlineBlend((1 - w) * np.asarray(fit.c) + w * sil.c, (1 - w) * fit.r + w * sil.r, float(w),
                        (1 - w) * np.asarray(fit.footprint, float) + w * sil.footprint, sil.yaw)


def cup_with_outline(fit: UprightFit, blend: OutlineBlend) -> UprightFit:
    """A cup's depth ``fit`` (:func:`_upright_cylinder`, hollow) combined with its outline's
    ``blend`` (:func:`with_outline`): axis, radius and footprint blended by their weights;
    the footprint's shape (round, or a rectangle with its yaw) is that of the source with
    the larger weight, and where both are rectangles their yaws are blended too (within a
    quarter turn: a square's sides look alike). Under a stereo camera's depth (the outline's
    weight about 0.9) a square cup's rim rectangle, fitted to rim points spread over a
    centimetre and more, lost to the wall's circles or came out 3-4 degrees and 3-4 mm off;
    the outline's square holds it within a pixel. The outline's square is one: its rays
    miss it by less than half of what they miss its circle by (:func:`~.silhouette.fit_upright`),
    which a handle, a few rays off both, does not change."""
    if blend.weight <= 0:
        return fit
    w = blend.weight
    yaw = blend.yaw if w > 0.5 else fit.yaw  # the shape of the source with the larger weight
    if np.isfinite(blend.yaw) and np.isfinite(fit.yaw):
        yaw = fit.yaw + w * ((blend.yaw - fit.yaw + np.pi / 4) % (np.pi / 2) - np.pi / 4)
    return fit._replace(c=blend.c, r=blend.r, footprint=np.sort(blend.footprint)[::-1], yaw=float(yaw))


def _upright(q, cam_t, R_ref_t, occ, ref_size, face_sigma=0.0, outline=None, T_wt=None, margin=0.0, ref_closed=None):
    """An upright round or prism object: its yaw is unobservable and follows the reference;
    ``outline``: the rays of its colour outline (:func:`with_outline`); ``ref_closed``:
    whether the reference's top is closed (:func:`reference_closed_top`), None: no reference."""
    fit = _upright_cylinder(q, cam_t, occ, ref_size, face_sigma=face_sigma, ref_closed=ref_closed)
    c, r, bottom, top, footprint, _ = fit
    if outline is not None:
        blend = with_outline(fit, outline, T_wt, face_sigma, margin)
        if blend.weight > 0:
            c, r, footprint = blend.c, blend.r, blend.footprint
    size = np.array([footprint[0], footprint[1], top - bottom])
    return c, bottom, top, _frame(_yaw_from_ref(R_ref_t)), size, True


def _lying_cylinder(q, R_ref_t, occ, ref_size, sign_sigmas=0.0, noise=0.0):
    """A lying round object. Its axis is the points' horizontal principal axis; on noisy
    depth (``noise``: the depth noise (m) at the object, 0 on clean depth) the direction
    about which the points fit a lying cylinder's cross-section clearly better
    (:func:`~.fit.lying_axis`, the radius the demo's or else the tangent circle's about
    the principal axis)."""
    xy, h = q[:, :2], q[:, 2]
    mu = xy.mean(axis=0)
    evals, evecs = np.linalg.eigh(np.cov((xy - mu).T))
    a = evecs[:, 1]
    if noise > 0:
        radius = float(ref_size[1]) / 2 if ref_size is not None else tangent_circle(xy @ np.array([-a[1], a[0]]), h)[1]
        a = lying_axis(xy, h, radius, noise, initial=a)
    b = np.array([-a[1], a[0]])
    t, u = xy @ a, xy @ b
    t0, t1 = percentile(t, [0.3, 99.7])
    cut0 = cut1 = False
    if ref_size is not None and ref_size[0] > t1 - t0 + 0.003:  # shorter than the demo's: hidden end?
        end0, end1 = t < t0 + 0.006, t > t1 - 0.006
        # enough of the end borders an occluder, beyond the share of the middle's points that
        # do (a stereo camera's holes all over a dark cap border every part of it alike)
        middle = ~end0 & ~end1
        share = float(occ[middle].mean()) if middle.any() else 0.0
        cut0 = occ[end0].sum() - share * end0.sum() >= max(5, 0.08 * end0.sum())
        cut1 = occ[end1].sum() - share * end1.sum() >= max(5, 0.08 * end1.sum())
        if cut1 and not cut0:
            t1 = t0 + float(ref_size[0])
        elif cut0 and not cut1:
            t0 = t1 - float(ref_size[0])
    u0, r = tangent_circle(u, h)
    top = float(np.percentile(h, 99.5))
    r = min(r, top)  # never float above the top
    centre = ((t0 + t1) / 2) * a + u0 * b
    hidden = bool(cut0 or cut1)  # an end's cue region is occluded: it gives no evidence
    visible = 0 if cut0 and cut1 else (-1 if cut1 else 1)  # the end seen (in t), 0: neither
    level = False
    if not hidden:
        cue = end_cue(t, h)
        se = cue_standard_error(t, h) if sign_sigmas > 0 else 0.0
    else:
        contrast = visible_end_contrast(t, h, visible) if visible else 0.0
        se = cue_standard_error(t, h, cue=lambda tt, hh: visible_end_contrast(tt, hh, visible)) \
            if sign_sigmas > 0 and visible else 0.0
        cue = visible * contrast if contrast > 0 else 0.0  # only a thin end seen is evidence for it
    strong = abs(cue) >= SKEW_MIN and abs(cue) >= sign_sigmas * se  # a cue the noise cannot fake
    s, confident = _pick_sign(a, cue if strong else 0.0, R_ref_t)
    if hidden and visible and not strong and contrast <= se:
        # the visible end is as high as the middle, within one standard error: not the thin
        # end, so the hidden one is (for an object that has one: perceive keeps this only
        # where the demo's own sign rests on a cue). A weak contrast beyond that is no such
        # evidence: under a depth sensor a thin end in view can look only 2.5 standard
        # errors lower than the middle, and a thick one up to 4.
        s, confident, level = float(-visible), True, True
    support = sign_cue_support(s * cue, se)
    a, b = s * a, s * b
    R = np.stack([[a[0], a[1], 0.0], [b[0], b[1], 0.0], [0.0, 0.0, 1.0]], axis=1)
    size = np.array([t1 - t0, 2 * r, max(top, 2 * r)])
    return np.array([centre[0], centre[1], r]), R, size, confident, support, hidden and not (strong or level)


def end_cue(t: np.ndarray, h: np.ndarray) -> float:
    """A lying object's shape cue for its axis sign, from its points' positions ``t`` (N,)
    along the axis and heights ``h`` (N,): the ends' contrast first; the silhouette's third
    moment when they are alike; two weak cues that agree count as one strong cue. Positive:
    the thin end (a marker's tip, a cap's open end) lies at +t."""
    contrast, skew = end_contrast(t, h), profile_skew(t, h)
    return contrast if abs(contrast) >= SKEW_MIN else skew if abs(skew) >= SKEW_MIN else \
        (contrast + skew if contrast * skew > 0 else 0.0)


def cue_standard_error(t: np.ndarray, h: np.ndarray, resamples: int = BOOTSTRAP_RESAMPLES,
                       cue=end_cue) -> float:
    """Standard error of ``cue`` (``(t, h) -> float``, default :func:`end_cue`) on these
    points: its spread over ``resamples`` bootstrap resamples of the points (a fixed seed:
    the same points give the same figure). It grows with the depth noise and shrinks with
    the number of points."""
    rng = np.random.default_rng(0)
    n = len(t)
    vals = [cue(t[i], h[i]) for i in (rng.integers(0, n, n) for _ in range(resamples))]
    return float(np.std(vals))


def sign_cue_support(signed_cue: float, se: float) -> float:
    """A cue for the chosen sign (``signed_cue``: positive for it) in standard errors
    ``se``; a cue on noise-free points (``se`` 0) counts as certain (+-inf), no cue as 0."""
    if signed_cue == 0:
        return 0.0
    return signed_cue / se if se > 0 else float(np.copysign(np.inf, signed_cue))


def _footprint_rect(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """:func:`_footprint` of points (N, 2) as :func:`~.fit.min_area_rect` gives a rectangle:
    centre (2,), size (2,) long side first, the long side's angle (rad)."""
    c, size, x = _footprint(xy)
    return c, size, float(np.arctan2(x[1], x[0]))


def _footprint(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Oriented footprint of points (N, 2): centre (2,), size (2,) long side first and the
    long side's direction (2,); the rectangle's orientation comes from the minimum-area
    rectangle, its extents from the 0.5/99.5 percentiles (robust to stray points)."""
    _, _, theta = min_area_rect(xy)
    x = np.array([np.cos(theta), np.sin(theta)])
    y = np.array([-x[1], x[0]])
    t, u = xy @ x, xy @ y
    (t0, t1), (u0, u1) = percentile(t, [0.5, 99.5]), percentile(u, [0.5, 99.5])
    return ((t0 + t1) / 2) * x + ((u0 + u1) / 2) * y, np.array([t1 - t0, u1 - u0]), x


def _mug(q, cam_t, R_ref_t, occ, ref_size, face_sigma=0.0, veil=False, outline=None, T_wt=None, margin=0.0):
    """A mug's frame is its footprint box (handle included) with x toward the handle.

    Round cup: the handle is what sticks out of the fitted circle; x is the middle of its
    angular extent. Prism cup (a rectangular rim outline: square): the handle is what sticks
    out of one side of the rim's rectangle above the foot (:func:`_prism_handle`); x points
    out of that side. Hidden handle: the demo's yaw and box length.
    ``veil``: the depth is a noisy sensor's (flying pixels trail every outline), so the
    handle's lone points are dropped and its direction is its points' median angle; on
    clean depth (``face_sigma`` only the depth's quantization) the median follows the
    visible side of a partly seen handle, and the middle of its extent is kept.
    ``outline``: the rays of its colour outline, which refine the cup's axis, radius and
    footprint, round or square (:func:`cup_with_outline`; the handle's rays miss the cup
    and carry no weight). A square cup's handle is read from its sides.
    """
    fit = _upright_cylinder(q, cam_t, occ, ref_size, hollow=True, face_sigma=face_sigma)
    if outline is not None:
        fit = cup_with_outline(fit, with_outline(fit, outline, T_wt, face_sigma, margin, over_top=True, points=q))
    c, r, bottom, top, footprint = fit.c, fit.r, fit.bottom, fit.top, fit.footprint
    xy, h = q[:, :2], q[:, 2]
    size = np.array([footprint[0], footprint[1], top - bottom])
    ray = np.array([c[0] - cam_t[0], c[1] - cam_t[1], (bottom + top) / 2 - cam_t[2]])
    sigma_h = face_sigma * float(np.linalg.norm(ray[:2]) / max(np.linalg.norm(ray), 1e-9))  # noise is along the ray
    reach = HANDLE_REACH + NOISE_SIGMAS * sigma_h
    if np.isfinite(fit.yaw):  # a prism cup: its rim's rectangle, the handle sticking out of one of its sides
        hd = _prism_handle(q, fit, reach, veil)
        if hd is not None:
            return (c + hd.x * (hd.length - hd.cup) / 2, bottom, top, _frame(hd.x),
                    np.array([hd.length, hd.width, top - bottom]), True)
        r = float(footprint[0]) / 2
    else:
        rel = xy - c
        dist = np.linalg.norm(rel, axis=1)
        handle = (dist > r + reach) & (dist < r + HANDLE_MAX_REACH) & (h > bottom + 0.004)
        handle &= _near_densest_direction(rel, handle)
        if veil and handle.any():  # under noise: the handle is a patch, its veil points lie alone
            handle[np.flatnonzero(handle)] = ~isolated_points(q[handle], reach)
        if handle.sum() >= MIN_POINTS:
            v = np.mean(rel[handle] / dist[handle, None], axis=0)
            if np.linalg.norm(v) > 0.3:
                # the middle of the handle's angular extent: its visible side may be partial
                ang = np.arctan2(rel[handle, 1], rel[handle, 0]) - np.arctan2(v[1], v[0])
                ang = (ang + np.pi) % (2 * np.pi) - np.pi
                mid_off = float(median(ang)) if veil else float(np.mean(percentile(ang, [5, 95])))
                x_t = np.array([np.cos(np.arctan2(v[1], v[0]) + mid_off), np.sin(np.arctan2(v[1], v[0]) + mid_off)])
                near = np.abs(ang - mid_off) < np.radians(30)  # stray points off the handle's line
                size[0] = r + float(np.percentile(dist[handle][near] if near.any() else dist[handle], 95))
                return c + x_t * (size[0] - 2 * r) / 2, bottom, top, _frame(x_t), size, True
    x_t = _yaw_from_ref(R_ref_t)
    if ref_size is not None:
        size[0] = max(float(ref_size[0]), 2 * r)
    return c + x_t * (size[0] - 2 * r) / 2, bottom, top, _frame(x_t), size, False


def _unit(angle: float) -> np.ndarray:
    """(2,) the unit vector at ``angle`` (rad) in the table plane."""
    return np.array([np.cos(angle), np.sin(angle)])


class PrismHandle(NamedTuple):
    """A prism cup's handle (:func:`_prism_handle`), table frame: ``x`` (2,) the unit
    direction out of the cup's side it sticks out of, ``length`` (m) the footprint along
    ``x`` (the cup's width across that side plus the handle's reach), ``width`` (m) across
    it (the cup's) and ``cup`` (m) the cup's own width along ``x``."""

    x: np.ndarray
    length: float
    width: float
    cup: float


def _prism_handle(q: np.ndarray, fit: UprightFit, reach: float, veil: bool) -> PrismHandle | None:
    """A prism cup's handle: the points (N, 3, table frame) of its body above its foot
    (``FOOT_BODY``: near the table, depth noise and the table's flying pixels behind the cup
    pass for its points) that stick out of one side of the rim's rectangle ``fit`` by more
    than ``reach`` (m), within that side's span, and (``veil``) not alone. Of the sides
    holding at least ``MIN_POINTS`` of them, the handle's is the one whose points pack
    densest across it (per metre of their 5th-95th percentile spread): a handle is a bar,
    and the depth a stereo matcher fills in between the cup and an object in front of it
    spreads over the side (83 points over 47 mm against the handle's 77 over 16 mm); its
    reach is their 95th percentile. None: no handle seen."""
    xy, h = q[:, :2], q[:, 2]
    upper = above_foot(h, fit.bottom, fit.top)
    rel = xy - fit.c
    best = None
    for k in range(4):
        d = _unit(fit.yaw + k * np.pi / 2)
        half_along, half_across = (fit.footprint[0] / 2, fit.footprint[1] / 2) if k % 2 == 0 else \
            (fit.footprint[1] / 2, fit.footprint[0] / 2)
        out = rel @ d - half_along
        across = np.abs(rel @ np.array([-d[1], d[0]]))
        sel = upper & (out > reach) & (out < HANDLE_MAX_REACH) & (across <= half_across)
        if veil and sel.any():  # under noise: the handle is a patch, its veil points lie alone
            sel[np.flatnonzero(sel)] = ~isolated_points(q[sel], reach)
        if sel.sum() >= MIN_POINTS:
            lo, hi = percentile(rel[sel] @ np.array([-d[1], d[0]]), [5, 95])
            packed = float(sel.sum()) / max(float(hi - lo), 1e-3)  # points per metre across the side
            if best is None or packed > best[0]:
                best = (packed, PrismHandle(d, 2 * half_along + float(percentile(out[sel], 95)),
                                            2 * half_across, 2 * half_along))
    return None if best is None else best[1]


def _near_densest_direction(rel: np.ndarray, sel: np.ndarray) -> np.ndarray:
    """(N,) bool: the points ``sel`` of ``rel`` (N, 2) (offsets from an axis, m) that lie
    within ``HANDLE_SPAN_DEG`` of the direction holding most of them (the densest of
    ``EDGE_SECTORS`` sectors around the axis). The veil of a depth edge and stray noise
    scatter thinly over every direction; a handle packs its points into one."""
    out = np.zeros(len(rel), bool)
    if not sel.any():
        return out
    ang = np.arctan2(rel[sel, 1], rel[sel, 0])
    sector = np.minimum(np.floor((ang + np.pi) / (2 * np.pi) * EDGE_SECTORS).astype(int), EDGE_SECTORS - 1)
    peak = (int(np.argmax(np.bincount(sector, minlength=EDGE_SECTORS))) + 0.5) / EDGE_SECTORS * 2 * np.pi - np.pi
    off = (ang - peak + np.pi) % (2 * np.pi) - np.pi
    out[np.flatnonzero(sel)] = np.abs(off) <= np.radians(HANDLE_SPAN_DEG)
    return out


def _spout(q, cam_t, R_ref_t, occ, ref_size, sigma=0.0):
    """An upright bottle with a spout sticking out sideways (a pump): the axis from the
    body alone (its wall and its top face, the densest height band of the upper half, seen
    from above), x towards the spout, found as the
    points above that face and beyond ``SPOUT_REACH`` body radii from the axis."""
    h = q[:, 2]
    bottom, top = 0.0, _heights(h, occ, sigma)[1]  # it stands on its plane (its foot may hide)
    # the body's top face (the densest height band in the upper half) and everything below it
    edges = np.arange(bottom + 0.5 * (top - bottom), top - 0.01, 0.002)
    counts, _ = np.histogram(h, edges) if len(edges) > 1 else (np.zeros(1), edges)
    face = edges[int(np.argmax(counts)) + 1] if counts.any() else top
    body = h <= face + 0.001
    c, r, _, _, _, _ = _upright_cylinder(q[body], cam_t, occ[body], None)
    rel = q[:, :2] - c
    dist = np.linalg.norm(rel, axis=1)
    out = (dist > SPOUT_REACH * r + 0.006) & (h > face + 0.004)  # above the body: never its corners
    if out.sum() < MIN_POINTS:  # no spout seen: the demo's yaw and length
        x_t = _yaw_from_ref(R_ref_t)
        length = max(float(ref_size[0]) if ref_size is not None else 2 * r, 2 * r)
        confident = False
    else:
        # the spout is a straight radial tube: its own line gives the direction, and the
        # axis (on that line) is the body centre projected onto it
        sp = q[out, :2]
        m = sp.mean(axis=0)
        _, vec = np.linalg.eigh(np.cov((sp - m).T))
        x_t = vec[:, 1] * (1.0 if (m - c) @ vec[:, 1] >= 0 else -1.0)
        c = m + ((c - m) @ x_t) * x_t
        length = r + float(np.percentile((sp - c) @ x_t, 99))
        confident = True
    size = np.array([length, 2 * r, top - bottom])
    return c + x_t * (length - 2 * r) / 2, bottom, top, _frame(x_t), size, confident


def _box_top(h: np.ndarray, bottom: float, top: float, sigma: float = 0.0) -> float:
    """A box's top: its highest horizontal face (:func:`horizontal_faces`), the median of
    that face's heights, when at most ``STRAY_SHARE`` of the points lie above it (stray
    points of a neighbour that the mask took, an object standing on the box); else ``top``."""
    face = horizontal_faces(h, top - bottom, sigma)
    if not face.any():
        return top
    w = max(FACE_SLAB, 3.0 * sigma)
    hf = np.sort(h[face])
    runs = np.split(hf, np.flatnonzero(np.diff(hf) > w) + 1)
    runs = [r for r in runs if len(r) >= MIN_POINTS]
    if not runs:
        return top
    face_top = float(median(runs[-1]))
    return face_top if np.count_nonzero(h > face_top + w) <= STRAY_SHARE * len(h) else top


def _box(q, R_ref_t, sigma=0.0):
    bottom, top = _heights(q[:, 2], sigma=sigma)
    top = _box_top(q[:, 2], bottom, top, sigma)
    c, lw, x = _footprint(q[:, :2])
    if lw[0] - lw[1] <= SQUARE_TOL and R_ref_t is not None:
        # a square footprint looks the same turned by 90 degrees: its long side is noise, so
        # x is the side nearest the reference's x (as a box's 180 degrees follow it below)
        ref = _yaw_from_ref(R_ref_t)
        perp = np.array([-x[1], x[0]])
        x = x if abs(x @ ref) >= abs(perp @ ref) else perp
    s, _ = _pick_sign(x, 0.0, R_ref_t)
    return c, bottom, top, _frame(s * x), np.array([lw[0], lw[1], top - bottom])


def _generic(q, w, R_ref_t, sigma=0.0):
    c = np.average(q, axis=0, weights=w)
    d = q - c
    cov = (d * w[:, None]).T @ d / w.sum()
    evals, evecs = np.linalg.eigh(cov)
    E = evecs[:, ::-1].copy()
    confident = True
    for k in range(2):
        s, conf = _pick_sign(E[:, k], weighted_skew(d @ E[:, k], w), R_ref_t, col=k)
        E[:, k] *= s
        confident &= conf if k == 0 else True
    E[:, 2] = np.cross(E[:, 0], E[:, 1])
    # it rests on its plane: the principal axis nearest the table normal is that normal
    k = int(np.argmax(np.abs(E[2])))
    E = _snap_axis(E, k, np.sign(E[2, k]) * np.array([0.0, 0.0, 1.0]))
    t = d @ E
    lo, hi = np.percentile(t, 0.5, axis=0), np.percentile(t, 99.5, axis=0)
    bottom, top = _heights(q[:, 2], sigma=sigma)  # its vertical extent from the table (its underside is unseen)
    lo[k], hi[k] = sorted((E[2, k] * (bottom - c[2]), E[2, k] * (top - c[2])))
    return c + E @ ((lo + hi) / 2), E, hi - lo, confident


def _snap_axis(E: np.ndarray, k: int, target: np.ndarray) -> np.ndarray:
    """``E`` (3, 3) turned by the smallest rotation that takes its column ``k`` to the unit
    vector ``target`` (3,): the other axes keep their order and signs."""
    a = E[:, k]
    v, cos = np.cross(a, target), float(a @ target)
    V = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    R = np.eye(3) + V + V @ V / (1.0 + cos)  # Rodrigues; cos > 0 here (|angle| < 90 deg)
    return R @ E


def _rests_from_points(q: np.ndarray, sigma: float = 0.0) -> str:
    """"lying" when the footprint (table frame points (N, 3)) is much longer than tall."""
    xy = q[:, :2] - q[:, :2].mean(axis=0)
    _, vec = np.linalg.eigh(xy.T @ xy)
    t = xy @ vec[:, 1]
    length = float(np.percentile(t, 99) - np.percentile(t, 1))
    bottom, top = _heights(q[:, 2], sigma=sigma)
    return "lying" if length > 1.3 * (top - bottom) else "upright"


def estimate_pose(points: np.ndarray, spec: ObjectSpec, plane: Plane, camera_position: np.ndarray,
                  T_ref_obj: np.ndarray | None = None, *, occluded: np.ndarray | None = None,
                  ref_size: np.ndarray | None = None, noise_k: float = 0.0, sign_sigmas: float = 0.0,
                  clean_k: float = 0.0, outline: OutlineRays | None = None,
                  occlusion_margin: float = 0.01, ref_closed: bool | None = None) -> PoseResult:
    """Pose and box of one object.

    Args:
        points: (N, 3) world points of the object's visible surface.
        spec: the object (category, symmetry, rests, shape, origin).
        plane: the plane the object stands on: the table plane, or (for an object on
            another) that plane raised to the supporting top (:func:`.support.support_of`).
        camera_position: (3,) camera centre, world frame (to tell near from far side).
        T_ref_obj: (4, 4) the demo's estimate of this object, the reference for axis signs
            and for the yaw of symmetric objects; None for the demo itself.
        noise_k: the capture's depth noise ``sigma(z) = noise_k * z^2`` (m^-1): the tops of
            boxes and generic objects are measured on their top face's points rather than
            the noisiest ones (round shapes keep the 99.5th percentile: a rim or a domed
            top is no flat face).
        sign_sigmas: a lying round object's sign cue counts only where it exceeds this
            many of its standard errors (:func:`cue_standard_error`); 0: the cue alone
            decides (:func:`~.perceive.perceive` passes ``PerceptionConfig.sign_sigmas``).
        clean_k: the depth noise ``k`` (m^-1) up to which the depth counts as clean (a
            depth image's quantization, no sensor's veil of flying pixels): a mug's handle
            is then read without the veil's rules, and a lying round object's axis is its
            points' principal axis (:func:`~.perceive.perceive` passes
            ``PerceptionConfig.denoise_k``; 0: any measured noise is a sensor's).
        outline: the rays through the object's colour outline
            (:func:`~.silhouette.object_outline`): an upright round object's axis and
            radius combine its depth fit with theirs where the depth is noisy (above
            ``clean_k``; :func:`with_outline`); None: the depth fit alone.
        occlusion_margin: how much nearer (m) than the object an outline ray's outside
            neighbour must lie to be an occluder (widened to ``NOISE_SIGMAS`` of the noise).
        ref_closed: whether the reference's top is closed (:func:`reference_closed_top`):
            an upright round or prism object's top is measured as the reference's was, a
            closed one's (:func:`closed_top`) or not, whatever this capture's own points
            say (one object, measured alike in the demo and every capture); None (the demo
            itself): its own points decide.
    """
    pts = np.asarray(points, float)
    if len(pts) < MIN_POINTS:
        raise ValueError(f"object '{spec.name}': only {len(pts)} points (need {MIN_POINTS})")
    prior = category_prior(spec.category)
    shape = spec.shape or prior.shape
    T_wt = table_frame(plane)
    q = (pts - T_wt[:3, 3]) @ T_wt[:3, :3]
    cam_t = (np.asarray(camera_position, float) - T_wt[:3, 3]) @ T_wt[:3, :3]
    R_ref_t = _ref_R_table(T_ref_obj, T_wt)
    occ = np.zeros(len(pts), bool) if occluded is None else np.asarray(occluded, bool)
    sigma = float(noise_k) * float(median(np.sum((pts - np.asarray(camera_position, float)) ** 2, axis=1)))
    rests = spec.rests if spec.rests != "any" else _rests_from_points(q, sigma)
    support, hidden = 0.0, False
    if shape == "mug" and rests == "upright":
        c, bottom, top, R, size, confident = _mug(
            q, cam_t, R_ref_t, occ, ref_size, face_sigma=sigma, veil=float(noise_k) > float(clean_k),
            outline=outline if float(noise_k) > float(clean_k) else None, T_wt=T_wt, margin=occlusion_margin)
        p = np.array([c[0], c[1], bottom if spec.origin == "contact" else (bottom + top) / 2])
    elif shape == "spout" and rests == "upright":
        c, bottom, top, R, size, confident = _spout(q, cam_t, R_ref_t, occ, ref_size)
        p = np.array([c[0], c[1], bottom if spec.origin == "contact" else (bottom + top) / 2])
    elif shape in ("cylinder", "mug", "spout") and rests == "upright":
        c, bottom, top, R, size, confident = _upright(
            q, cam_t, R_ref_t, occ, ref_size, face_sigma=sigma, T_wt=T_wt, margin=occlusion_margin, ref_closed=ref_closed,
            outline=outline if shape == "cylinder" and float(noise_k) > float(clean_k) else None)
        p = np.array([c[0], c[1], bottom if spec.origin == "contact" else (bottom + top) / 2])
    elif shape in ("cylinder", "mug", "spout"):
        p, R, size, confident, support, hidden = _lying_cylinder(
            q, R_ref_t, occ, ref_size, sign_sigmas, noise=sigma if float(noise_k) > float(clean_k) else 0.0)
    elif shape == "box":
        c, bottom, top, R, size = _box(q, R_ref_t, sigma)
        confident = False
        p = np.array([c[0], c[1], bottom if spec.origin == "contact" else (bottom + top) / 2])
    else:
        w = np.sum((pts - camera_position) ** 2, axis=1)  # pixel footprint grows with depth^2
        p, R, size, confident = _generic(q, w, R_ref_t, sigma)
        if spec.origin == "contact":
            p = np.array([p[0], p[1], max(float(np.percentile(q[:, 2], 0.5)), 0.0)])
    if spec.origin == "contact" and shape in ("cylinder", "mug") and rests == "lying":
        p = np.array([p[0], p[1], 0.0])  # the contact line's middle
    T = np.eye(4)
    T[:3, :3] = T_wt[:3, :3] @ R
    T[:3, 3] = T_wt[:3, :3] @ p + T_wt[:3, 3]
    return PoseResult(T, np.asarray(size, float), bool(confident), float(support), bool(hidden))
