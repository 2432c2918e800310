"""An upright object's centre and radius from its colour silhouette and the table plane.

A stereo camera's depth bends an upright object's wall: SGBM's matching block mixes the
outline's pixels with the table behind and pulls the middle of the front toward the camera,
so a circle fitted to the wall's points sits too near and is too small. The colour image's
outline is sharp, and the table plane, fitted to thousands of points, is accurate. The rays
through an upright round object's outline graze it: the rays of its left and right sides
pass its axis at its radius, and those of its lower outline meet the table on its
footprint's near edge. Together they fix the axis and the radius without the depth along
the rays (:func:`fit_upright`).

- :func:`colour_silhouette`: the pixels around an object's mask whose colour is the
  object's (a Gaussian of its mask's inner pixels) rather than the background's (clusters
  of the ring outside the mask): the mask, drawn from depth, misses the object's foot (the
  points within the noise floor of the table) and spreads over the background beside it.
- :func:`outline_rays`: the rays through the silhouette's outline, between each outline
  pixel and its outside neighbour, with that neighbour's depth along the ray. An outline
  pixel next to another object's mask or the image's edge is no outline of the object.
- :func:`fit_upright`: Gauss-Newton on the rays' grazing distances from an upright
  cylinder (Tukey re-weighting), the rays whose outside neighbour lies in front of the
  object (an occluder) left out.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..capture import pixel_rays
from .order_stats import median

BACKGROUND_CLUSTERS = 3  # colour clusters of the ring around an object (table, floor, a shadow)
COLOUR_NOISE_DN = 2.0  # DN: a colour's noise floor (8-bit), added to every class's spread
EDGE_CONTRAST_DN = 10 * COLOUR_NOISE_DN  # DN: object and background colours this far apart give an edge's subpixel place
BODY_SHARE = 0.6  # the lower share of an upright object's height whose outline is its body's (a neck, cap above)
MIN_RAYS = 20  # outline rays a fit needs, at least
CLOSE_PX = 2  # px: gaps in a cup's silhouette up to twice this wide are closed before its holes are filled
MIN_SIDE_RAYS = 5  # rays each of the two sides and the foot must hold for the fit to be determined
ITERATIONS = 8
FLANK_DEG = 45.0  # a ray grazing an object this far round from the camera's view of its axis is on its flank
SELECT_PASSES = 3  # fits of an outline, each on the rays that the one before says graze its body
STEP_TOL = 1e-5  # m (rad for a yaw): a Gauss-Newton step this small ends the fit (a hundredth of a millimetre)
SQUARE_YAWS = 2  # starting yaws of the square fit, over a quarter turn
SQUARE_FIT_RATIO = 0.5  # a square's outline replaces the circle where the rays miss it by less than this share
INSIDE_SIGMAS = 3.0  # a ray passing inside a fitted footprint by more than a pixel and this many sigmas of the misses contradicts it


class OutlineRays(NamedTuple):
    """The rays through an object's colour outline: ``origin`` (3,) the camera centre,
    world frame; ``dirs`` (M, 3) unit directions, world frame; ``range_out`` (M,) metres
    along each ray to the outside neighbour's depth (NaN: no depth there); ``pixel_m``
    metres per pixel at the object's depth; ``silhouette`` (H, W) bool, the colour
    silhouette the rays bound (image frame; None where not kept)."""

    origin: np.ndarray
    dirs: np.ndarray
    range_out: np.ndarray
    pixel_m: float
    silhouette: np.ndarray | None = None


class UprightOutlineFit(NamedTuple):
    """:func:`fit_upright`'s result, table frame: axis ``c`` (2,) m; ``r`` m, the radius of
    a round object or the half width of a square one; ``yaw`` (rad, within a quarter turn)
    of a square's face normal, NaN for a round footprint; the median distance (m)
    by which the rays miss the fitted outline (``residual``); the rays that carried it:
    ``n_side`` (2,) on the left and right flanks (``FLANK_DEG`` round from the camera's
    view of the axis), ``n_foot`` on the lower outline (met the table); and the
    ``footprint`` (2,, m, long side first)."""

    c: np.ndarray
    r: float
    yaw: float
    residual: float
    n_side: tuple[int, int]
    n_foot: int
    footprint: np.ndarray


def _gaussian(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Mean (3,), inverse covariance (3, 3) and log-determinant of colours ``x`` (N, 3)."""
    mu = x.mean(axis=0)
    cov = np.cov((x - mu).T) + COLOUR_NOISE_DN ** 2 * np.eye(3) if len(x) > 3 else COLOUR_NOISE_DN ** 2 * np.eye(3)
    return mu, np.linalg.inv(cov), float(np.linalg.slogdet(cov)[1])


def _log_likelihood(x: np.ndarray, g: tuple[np.ndarray, np.ndarray, float]) -> np.ndarray:
    mu, inv, logdet = g
    d = x - mu
    return -0.5 * (np.einsum("ij,jk,ik->i", d, inv, d) + logdet)


def colour_silhouette(rgb: np.ndarray, mask: np.ndarray, others: np.ndarray, margin_px: int,
                      close_px: int = 0) -> np.ndarray:
    """(H, W) bool: the object's silhouette near its ``mask`` (H, W): the pixels within
    ``margin_px`` of it, not in ``others`` (H, W, the other objects' masks), whose colour is
    likelier the object's than any background cluster's (the clusters of the ring from
    ``margin_px`` to twice that outside the mask), connected to the mask's inner
    pixels (the mask eroded by a pixel), its gaps up to ``2 close_px`` pixels wide closed
    (:data:`CLOSE_PX` for a cup), holes filled. Empty where the mask has too few inner
    pixels or the ring too few background pixels."""
    import cv2

    out = np.zeros(mask.shape, bool)
    m8 = mask.astype(np.uint8)
    inner = cv2.erode(m8, np.ones((3, 3), np.uint8)).astype(bool)
    def grown(px: int) -> np.ndarray:
        return cv2.dilate(m8, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * px + 1, 2 * px + 1))).astype(bool)

    near = grown(margin_px)
    ring = grown(2 * margin_px) & ~near & ~others
    if inner.sum() < MIN_RAYS or ring.sum() < BACKGROUND_CLUSTERS * MIN_RAYS:
        return out
    rows, cols = np.flatnonzero(near.any(axis=1)), np.flatnonzero(near.any(axis=0))  # the ring lies outside
    r0, r1, c0, c1 = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
    img = np.asarray(rgb[r0:r1, c0:c1], np.float64).reshape(-1, 3)
    obj = _gaussian(np.asarray(rgb[inner], np.float64))
    bg = np.asarray(rgb[ring], np.float32)
    crit = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 20, 0.5)
    cv2.setRNGSeed(0)
    _, lab, _ = cv2.kmeans(bg, BACKGROUND_CLUSTERS, None, crit, 2, cv2.KMEANS_PP_CENTERS)
    lab = lab.ravel()
    ll_bg = np.full(len(img), -np.inf)
    for j in range(BACKGROUND_CLUSTERS):
        if np.count_nonzero(lab == j) > 3:
            ll_bg = np.maximum(ll_bg, _log_likelihood(img, _gaussian(bg[lab == j].astype(np.float64))))
    fg = (_log_likelihood(img, obj) > ll_bg).reshape(r1 - r0, c1 - c0)
    fg &= near[r0:r1, c0:c1] & ~others[r0:r1, c0:c1]
    n, comp = cv2.connectedComponents(fg.astype(np.uint8), connectivity=4)
    keep = np.unique(comp[inner[r0:r1, c0:c1] & fg])
    keep = keep[keep > 0]
    if len(keep) == 0:
        return out
    sil = np.isin(comp, keep).astype(np.uint8)
    # a gap of a few pixels in its outer ring (a shaded corner of a cup's rim, whose colour fell
    # to the background) would open its inside to the background and give it an inner outline
    if close_px > 0:
        sil = cv2.morphologyEx(sil, cv2.MORPH_CLOSE, np.ones((2 * close_px + 1,) * 2, np.uint8))
        sil &= ~others[r0:r1, c0:c1]
    # holes filled: the background reached from the crop's border is all that is not the object
    flood = np.pad(1 - sil, 1, constant_values=1)
    cv2.floodFill(flood, None, (0, 0), 2)
    out[r0:r1, c0:c1] = flood[1:-1, 1:-1] != 2
    return out


def edge_offset(rgb: np.ndarray, v: np.ndarray, u: np.ndarray, dv: int, du: int) -> np.ndarray:
    """(M,) where the object's edge lies (px) from the centre of each outline pixel (rows
    ``v``, columns ``u``) toward its outside neighbour one step ``(dv, du)`` away: each
    pixel's colour is a mix of the object's (the pixel a step inside) and the
    background's (two steps outside), and the share of the object, ``a``, in the outline
    pixel and ``b`` in its neighbour put a straight edge at ``a + b - 0.5`` (0.5: between
    the two pixels, where both are pure). Where the two colours differ by less than
    ``EDGE_CONTRAST_DN`` (or a step falls off the image) the edge lies halfway."""
    H, W = rgb.shape[:2]
    vi, ui = np.clip(v - dv, 0, H - 1), np.clip(u - du, 0, W - 1)
    vb, ub = np.clip(v + 2 * dv, 0, H - 1), np.clip(u + 2 * du, 0, W - 1)
    f, b = rgb[vi, ui].astype(np.float64), rgb[vb, ub].astype(np.float64)
    fb = f - b
    n2 = np.sum(fb * fb, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        share_in = np.clip(np.sum((rgb[v, u] - b) * fb, axis=1) / n2, 0.0, 1.0)
        share_out = np.clip(np.sum((rgb[np.clip(v + dv, 0, H - 1), np.clip(u + du, 0, W - 1)] - b) * fb, axis=1) / n2,
                            0.0, 1.0)
    off = share_in + share_out - 0.5
    inside = (v - dv >= 0) & (v - dv < H) & (u - du >= 0) & (u - du < W) & \
        (v + 2 * dv >= 0) & (v + 2 * dv < H) & (u + 2 * du >= 0) & (u + 2 * du < W)
    return np.where(inside & (n2 >= EDGE_CONTRAST_DN ** 2), off, 0.5)


def outline_rays(silhouette: np.ndarray, depth: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray,
                 others: np.ndarray, pixel_m: float, rgb: np.ndarray | None = None) -> OutlineRays:
    """The rays through ``silhouette``'s (H, W) outline: for every silhouette pixel and each
    of its 4 neighbours outside it, the ray through their shared edge (at the colour edge
    between them, :func:`edge_offset`, where ``rgb`` (H, W, 3) is given; else halfway),
    and that neighbour's ``depth`` (H, W, m, camera z) as a range along the ray. Neighbours
    in ``others`` (H, W) or beyond the image give no ray: there the outline is cut."""
    H, W = silhouette.shape
    us, vs, ro = [], [], []
    for dv, du in ((0, 1), (0, -1), (1, 0), (-1, 0)):
        shifted = np.zeros_like(silhouette)
        sv, su = slice(max(dv, 0), H + min(dv, 0)), slice(max(du, 0), W + min(du, 0))
        tv, tu = slice(max(-dv, 0), H + min(-dv, 0)), slice(max(-du, 0), W + min(-du, 0))
        shifted[tv, tu] = silhouette[sv, su]  # shifted[v, u] = silhouette[v + dv, u + du]
        v, u = np.nonzero(silhouette & ~shifted)
        vo, uo = v + dv, u + du
        ok = (vo >= 0) & (vo < H) & (uo >= 0) & (uo < W)
        v, u, vo, uo = v[ok], u[ok], vo[ok], uo[ok]
        ok = ~others[vo, uo]
        v, u, vo, uo = v[ok], u[ok], vo[ok], uo[ok]
        off = edge_offset(rgb, v, u, dv, du) if rgb is not None else np.full(len(v), 0.5)
        us.append(u + du * off)
        vs.append(v + dv * off)
        ro.append(depth[vo, uo].astype(np.float64))
    u, v, z_out = np.concatenate(us), np.concatenate(vs), np.concatenate(ro)
    rays = pixel_rays(K, T_world_camera, v, u)
    with np.errstate(invalid="ignore"):
        range_out = np.where(np.isfinite(z_out) & (z_out > 0), z_out * rays.norm, np.nan)
    return OutlineRays(rays.origin, rays.unit, range_out, float(pixel_m))


def _support(n: np.ndarray, r: float, yaw: float, r2: float | None = None) -> np.ndarray:
    """(M,) the support function of the footprint in directions ``n`` (M, 2) (unit): ``r``
    for a circle (``yaw`` NaN); for a rectangle of half widths ``r`` along its face normal
    at ``yaw`` and ``r2`` (default ``r``: a square) across it, ``r |cos| + r2 |sin|`` of
    the angle to that normal."""
    if np.isnan(yaw):
        return np.full(len(n), r)
    a = np.arctan2(n[:, 1], n[:, 0]) - yaw
    return r * np.abs(np.cos(a)) + (r if r2 is None else r2) * np.abs(np.sin(a))


def _axes(yaw: float) -> np.ndarray:
    """(2, 2) rows: the rectangle's face normals, at ``yaw`` and a quarter turn on."""
    return np.array([[np.cos(yaw), np.sin(yaw)], [-np.sin(yaw), np.cos(yaw)]])


def _footprint_sdf(p: np.ndarray, c: np.ndarray, r: float, yaw: float, r2: float | None = None) -> np.ndarray:
    """(M,) signed distance (m) of points ``p`` (M, 2) from the footprint: a circle of radius
    ``r`` (``yaw`` NaN) or a rectangle of half widths ``r`` and ``r2`` (:func:`_support`)."""
    rel = p - c
    if np.isnan(yaw):
        return np.linalg.norm(rel, axis=1) - r
    q = np.abs(rel @ _axes(yaw).T) - np.array([r, r if r2 is None else r2])
    return np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0)


def outside_share(fit: UprightOutlineFit, xy: np.ndarray, tol: float) -> float:
    """The share (0-1) of the points ``xy`` (N, 2, table frame, m) that lie more than ``tol``
    (m) outside ``fit``'s footprint (0 for no points)."""
    if len(xy) == 0:
        return 0.0
    return float(np.mean(_footprint_sdf(np.asarray(xy, float), fit.c, fit.r, fit.yaw) > tol))


def _support_point(n: np.ndarray, c: np.ndarray, r: float, yaw: float, r2: float | None = None) -> np.ndarray:
    """(M, 2) the footprint's point farthest along each direction ``n`` (M, 2) (unit): on a
    circle (``yaw`` NaN) ``c + r n``, on a rectangle its corner on that side."""
    if np.isnan(yaw):
        return c + r * n
    ax = _axes(yaw)
    signs = np.where(n @ ax.T >= 0, 1.0, -1.0) * np.array([r, r if r2 is None else r2])
    return c + signs @ ax


def _grazing(o: np.ndarray, d: np.ndarray, c: np.ndarray, r: float, yaw: float = float("nan"),
             r2: float | None = None, top: float = float("inf")) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per ray (origin ``o`` (3,), directions ``d`` (M, 3), table frame) and an upright
    prism standing on z = 0 (axis ``c`` (2,), footprint :func:`_footprint_sdf` of ``r``,
    ``yaw`` and ``r2``): the signed distance (M,) by which the ray misses it (negative: it
    passes through), the height (M,) at which it passes the footprint's outline (the
    support point of its line's side, :func:`_support_point`), and the range (M,) along
    the ray where it grazes: there, or where it meets the table first (below z = 0 there:
    then the miss is the table point's distance from the footprint), or where it crosses
    the prism's ``top`` (m) first (above it there: then the miss is that point's distance
    from the footprint, the top face's outline)."""
    dxy = d[:, :2]
    n2 = np.maximum(np.sum(dxy * dxy, axis=1), 1e-12)
    t_s = (dxy @ (c - o[:2])) / n2
    near = o[:2] + t_s[:, None] * dxy - c  # the line's closest point to the axis, from the axis
    dist = np.maximum(np.linalg.norm(near, axis=1), 1e-12)
    n = near / dist[:, None]
    res = dist - _support(n, r, yaw, r2)
    t_g = t_s if np.isnan(yaw) else np.sum((_support_point(n, c, r, yaw, r2) - o[:2]) * dxy, axis=1) / n2
    z_g = o[2] + t_g * d[:, 2]
    foot = z_g < 0  # it meets the table before it passes the outline
    with np.errstate(divide="ignore", invalid="ignore"):
        t0 = np.where(d[:, 2] < 0, -o[2] / d[:, 2], np.inf)
    if foot.any():
        res[foot] = _footprint_sdf(o[:2] + t0[foot, None] * dxy[foot], c, r, yaw, r2)
    over = z_g > top  # it passes above the top where it passes the outline: it grazes the top face's edge
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = np.where(d[:, 2] < 0, (top - o[2]) / d[:, 2], np.inf)
    if over.any():
        res[over] = _footprint_sdf(o[:2] + t1[over, None] * dxy[over], c, r, yaw, r2)
    return res, z_g, np.where(foot, t0, np.where(over, t1, t_g))


def _misses(o: np.ndarray, d: np.ndarray, x: np.ndarray, top: float = float("inf")) -> tuple[np.ndarray, np.ndarray,
                                                                                               np.ndarray]:
    """:func:`_grazing` of the parameters ``x``: ``cx, cy, r`` (a circle) or ``cx, cy, r,
    yaw`` (a square); ``top`` (m): the height over which a ray grazes the top face's edge."""
    if len(x) == 3:
        return _grazing(o, d, x[:2], float(x[2]), top=top)
    return _grazing(o, d, x[:2], float(x[2]), float(x[3]), top=top)


def _through(misses: np.ndarray, pixel_m: float) -> int:
    """How many of the rays whose ``misses`` (M,, m, :func:`_grazing`; negative: through it)
    a fit leaves pass through its footprint by more than a pixel (``pixel_m``) and
    ``INSIDE_SIGMAS`` sigmas of the misses (their median absolute value, scaled): an outline's
    ray grazes or misses the object, so such rays contradict the fit (a square grown out to
    a cup's handle on one flank leaves that flank's body rays 15 mm inside it)."""
    sigma = 1.4826 * float(median(np.abs(misses)))
    return int(np.count_nonzero(misses < -(pixel_m + INSIDE_SIGMAS * sigma)))


def _circle_jacobian(o: np.ndarray, d: np.ndarray, c: np.ndarray, top: float = float("inf")) -> np.ndarray:
    """(M, 3) the derivatives of :func:`_grazing`'s misses of a circle by ``cx, cy, r``: a
    miss is the distance from ``c`` of a point (the ray's closest approach to the axis, or
    where it meets the table or crosses the ``top``) minus ``r``, and that point's own move
    with ``c`` changes the distance only to second order (it is the nearest on its line) or
    not at all (the table's and the top's points do not depend on ``c``)."""
    dxy = d[:, :2]
    n2 = np.maximum(np.sum(dxy * dxy, axis=1), 1e-12)
    t_s = (dxy @ (c - o[:2])) / n2
    z_s = o[2] + t_s * d[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(z_s < 0, np.where(d[:, 2] < 0, -o[2] / d[:, 2], np.inf), t_s)
        t = np.where(z_s > top, np.where(d[:, 2] < 0, (top - o[2]) / d[:, 2], np.inf), t)
    rel = o[:2] + t[:, None] * dxy - c
    u = rel / np.maximum(np.linalg.norm(rel, axis=1), 1e-12)[:, None]
    return np.concatenate([-u, -np.ones((len(d), 1))], axis=1)


def _gauss_newton(o: np.ndarray, d: np.ndarray, x: np.ndarray, scale: float,
                  top: float = float("inf"), hard_inside: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Tukey-weighted Gauss-Newton of the parameters ``x`` (:func:`_misses`: a circle's or a
    square's) on the rays' misses; returns ``x`` and the final weights (M,).
    ``hard_inside``: the rays that pass through the footprint keep their full weight (an
    outline's ray cannot pass through its object; only those that miss it, such as a
    handle's, are outliers)."""
    eps = 1e-5
    w = np.ones(len(d))
    x = np.asarray(x, float).copy()
    for _ in range(ITERATIONS):
        res = _misses(o, d, x, top)[0]
        s = max(1.4826 * float(median(np.abs(res))), scale)
        w = np.clip(1.0 - (res / (4.685 * s)) ** 2, 0.0, None) ** 2
        if hard_inside:
            w = np.where(res < 0, 1.0, w)
        J = _circle_jacobian(o, d, x[:2], top) if len(x) == 3 else \
            np.stack([(_misses(o, d, x + eps * e, top)[0] - res) / eps for e in np.eye(len(x))], axis=1)
        JW = J * w[:, None]
        step = np.linalg.solve(JW.T @ J + 1e-9 * np.eye(len(x)), -JW.T @ res)
        x = x + step
        x[2] = max(float(x[2]), 1e-3)
        if np.max(np.abs(step)) < STEP_TOL:
            break
    return x, w


def fit_upright(rays: OutlineRays, T_world_table: np.ndarray, c0: np.ndarray, r0: float, top: float,
                occlusion_margin: float, squares: bool = True, over_top: bool = False) -> UprightOutlineFit | None:
    """The axis and footprint of an upright round or square object standing on the table
    plane (``T_world_table`` (4, 4), z up, z = 0 on it) whose outline ``rays`` graze it,
    from the depth fit's guess ``c0`` (2,, table frame) and ``r0`` (m); ``top`` (m): its
    height. Only the rays that graze its lower ``BODY_SHARE`` count (a neck or cap is
    narrower), and only those whose outside neighbour does not lie ``occlusion_margin`` (m)
    in front of where they graze (an occluder's edge is no outline of the object). A circle
    is fitted and, where ``squares`` holds, a square (from ``SQUARE_YAWS`` yaws), which
    wins where the rays miss it by less than ``SQUARE_FIT_RATIO`` of what they miss the
    circle by (a circle through a 48 mm square bottle's corners misses its outline's rays
    by a quarter pixel, as little as a round bottle's does). A winning square that
    ``MIN_SIDE_RAYS`` or more of its rays pass through (:func:`_through`: grown out to a
    cup's handle on one flank) is fitted again from there with those rays at full weight
    and from the guess, and the best square they do not pass through replaces it. (A rectangle's
    second half width, along the view, is held only by the corners' tangents, and drifts:
    4 mm on a square bottle seen face on.) None: too
    few rays, or the flanks and foot not all seen. Which rays graze the lower body depends
    on where the body is: they are selected again from each fit's result, up to
    ``SELECT_PASSES`` times, until the fit moves by less than a pixel.

    ``over_top``: the object is as wide at its top as below (a cup, no neck or cap), and the
    fit is made on all its rays, those that pass over its ``top`` grazing the top face's
    edge there (:func:`_grazing`). Seen steeply from above, a cup's walls hide under its rim
    and its outline is the rim's; an error ``dh`` in ``top`` moves those rays' crossing by
    ``dh`` times the tangent of their angle from the table's normal, small where the view
    is that steep (:func:`~.pose.with_outline` tries it where the lower body's rays do not
    determine a fit)."""
    return _fit_rays(rays, T_world_table, c0, r0, top, occlusion_margin, squares, top if over_top else float("inf"))


def _fit_rays(rays: OutlineRays, T_world_table: np.ndarray, c0: np.ndarray, r0: float, top: float,
              occlusion_margin: float, squares: bool, face: float) -> UprightOutlineFit | None:
    """:func:`fit_upright` on the rays that graze the lower ``BODY_SHARE`` of the object
    (``face`` infinite) or on all of them, those over the top face at height ``face`` (m)
    grazing its edge."""
    R, p = np.asarray(T_world_table, float)[:3, :3], np.asarray(T_world_table, float)[:3, 3]
    o = (rays.origin - p) @ R
    d = rays.dirs @ R
    scale = max(rays.pixel_m, 1e-4)
    x = np.array([c0[0], c0[1], r0], float)
    for _ in range(SELECT_PASSES):  # which rays graze the body depends on where it is: select again
        _, z_s, t = _grazing(o, d, x[:2], float(x[2]), top=face)
        with np.errstate(invalid="ignore"):
            use = ((z_s < BODY_SHARE * top) | np.isfinite(face)) & ~(rays.range_out < t - occlusion_margin)
        if use.sum() < MIN_RAYS:
            return None
        x_new, w = _gauss_newton(o, d[use], x, scale, face)
        moved = float(np.max(np.abs(x_new - x)))
        x = x_new
        if moved < scale:
            break
    d = d[use]
    miss = np.abs(_misses(o, d, x, face)[0])
    circle, held = float(median(miss)), int(np.count_nonzero(miss < scale))
    best = (circle, x, w)

    def square(x0: np.ndarray, hard: bool = False) -> tuple[float, np.ndarray, np.ndarray, int, int]:
        xs, ws = _gauss_newton(o, d, x0, scale, face)
        if hard:  # grown out to a handle: in to the rays through it, then the plain fit from there
            xs, ws = _gauss_newton(o, d, _gauss_newton(o, d, xs, scale, face, hard_inside=True)[0], scale, face)
        signed = _misses(o, d, xs, face)[0]
        miss = np.abs(signed)
        return float(median(miss)), xs, ws, int(np.count_nonzero(miss < scale)), _through(signed, scale)

    def fits(m: float, n_held: int) -> bool:
        # closer to the rays, and to more of them: a square through a part of the outline
        # (two faces of an octagon) misses the rest, which the circle holds
        return m < SQUARE_FIT_RATIO * circle and n_held > held

    tried = [square(np.array([x[0], x[1], x[2] / np.sqrt(2), k * np.pi / 2 / SQUARE_YAWS]))
             for k in range(SQUARE_YAWS if squares else 0)]
    for m, xs, ws, n_held, _ in tried:
        if fits(m, n_held) and m < best[0]:
            best = (m, xs, ws)
    won = [t for t in tried if t[1] is best[1]]
    if won and won[0][4] >= MIN_SIDE_RAYS:
        # its own rays pass through the square (one grown out to a handle's outline on a
        # flank): the squares from there pulled in to them, and from the guess, that they do not
        alt = [square(t[1], hard=True) for t in tried] + \
            [square(np.array([c0[0], c0[1], r0 / np.sqrt(2), k * np.pi / 2 / SQUARE_YAWS])) for k in range(SQUARE_YAWS)]
        alt = [t for t in alt if fits(t[0], t[3]) and t[4] < MIN_SIDE_RAYS]
        if alt:
            m, xs, ws, _, _ = min(alt, key=lambda t: t[0])
            best = (m, xs, ws)
    m, x, w = best
    _, z_s, t_at = _misses(o, d, x, face)
    c = x[:2]
    if len(x) == 3:
        r, yaw, footprint = float(x[2]), float("nan"), np.array([2 * x[2], 2 * x[2]])
    else:
        r, yaw = float(x[2]), float(x[3]) % (np.pi / 2)
        footprint = np.array([2 * r, 2 * r])
    good = w > 0
    foot = good & (z_s < 0)
    # the flanks: rays that graze it more than FLANK_DEG to the left or right of the camera's
    # view of the axis (where they pass nearest to it, or meet the table, or cross the top)
    dxy = d[:, :2]
    t_s = (dxy @ (c - o[:2])) / np.maximum(np.sum(dxy * dxy, axis=1), 1e-12)
    t0 = np.where(d[:, 2] < 0, -o[2] / np.where(d[:, 2] < 0, d[:, 2], -1.0), t_s)
    at = o[:2] + np.where(z_s < 0, t0, np.where(z_s > face, t_at, t_s))[:, None] * dxy - c
    at /= np.maximum(np.linalg.norm(at, axis=1), 1e-12)[:, None]
    view = (o[:2] - c) / max(float(np.linalg.norm(o[:2] - c)), 1e-12)
    across = view[0] * at[:, 1] - view[1] * at[:, 0]
    flank = np.sin(np.radians(FLANK_DEG))
    n_left = int(np.count_nonzero(good & (across > flank)))
    n_right = int(np.count_nonzero(good & (across < -flank)))
    if min(n_left, n_right, int(foot.sum())) < MIN_SIDE_RAYS:
        return None
    return UprightOutlineFit(c, r, yaw, m, (n_left, n_right), int(foot.sum()), footprint)


def object_outline(rgb: np.ndarray, depth: np.ndarray, K: np.ndarray, T_world_camera: np.ndarray,
                   mask: np.ndarray, others: np.ndarray, range_m: float, focal: float,
                   reach_m: float, close_px: int = 0) -> OutlineRays | None:
    """The outline rays (:func:`outline_rays`) of the colour silhouette of an object whose
    depth ``mask`` (H, W) lies ``range_m`` (m) from the camera (focal length ``focal``, px);
    ``reach_m`` (m): how far the silhouette may reach beyond the mask (the foot the depth
    mask misses: the table's noise floor there, plus its flying band). The work is done on
    the crop around the mask that holds the ring (the intrinsics ``K`` shifted to it); the
    crop stops at the image's edges, which cut the outline. ``close_px``: the silhouette's
    gaps closed (:func:`colour_silhouette`). The silhouette (full frame) comes with the
    rays (:attr:`OutlineRays.silhouette`). None: no silhouette."""
    pixel_m = range_m / max(focal, 1e-9)
    margin = int(np.ceil(reach_m / pixel_m)) + 1
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if len(rows) == 0:
        return None
    H, W = mask.shape
    pad = 2 * margin + 1
    r0, r1 = max(0, int(rows[0]) - pad), min(H, int(rows[-1]) + 1 + pad)
    c0, c1 = max(0, int(cols[0]) - pad), min(W, int(cols[-1]) + 1 + pad)
    crop = (slice(r0, r1), slice(c0, c1))
    others_c = np.array(others[crop], bool)
    # the image's edge: where the crop is cut by it, its border is no outline (outline_rays drops it)
    K_c = np.array(K, float)
    K_c[0, 2] -= c0
    K_c[1, 2] -= r0
    sil = colour_silhouette(rgb[crop], mask[crop], others_c, margin, close_px)
    if sil.sum() < MIN_RAYS:
        return None
    cut = np.zeros(sil.shape, bool)  # the crop's border at the image's edge: cut, not outline
    if r0 == 0:
        cut[0] = True
    if r1 == H:
        cut[-1] = True
    if c0 == 0:
        cut[:, 0] = True
    if c1 == W:
        cut[:, -1] = True
    full = np.zeros((H, W), bool)
    full[crop] = sil
    rays = outline_rays(sil, depth[crop], K_c, T_world_camera, others_c | cut, pixel_m, np.asarray(rgb[crop]))
    return rays._replace(silhouette=full)
