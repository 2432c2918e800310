"""Primitive fits used to remove the visible-surface bias of the centroid.

A camera sees only the near half of a cylinder, so the centroid of its points sits about
2r/pi in front of the axis, in a direction that changes across the workspace. Fitting the
primitive recovers the axis itself. All fits are linear least squares with robust
re-weighting (Tukey biweight), so a mug handle or stray points do not pull them.
"""

from __future__ import annotations

import numpy as np

from .order_stats import median


def _tukey(res: np.ndarray, scale: float) -> np.ndarray:
    s = max(scale, 1e-4)
    w = np.clip(1.0 - (res / (4.685 * s)) ** 2, 0.0, None)
    return w * w


def concentric_circles(xy: np.ndarray, band: np.ndarray, *, weights: np.ndarray | None = None,
                       iterations: int = 4, min_scale: float = 0.0015) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fit circles sharing one centre, one radius per band, to 2-D points.

    Solves ``x^2 + y^2 = 2 cx x + 2 cy y + c_k`` (linear in ``cx, cy, c_k``) for points of
    band ``k``: slices of a bottle (body, shoulder, neck) each get their own radius.

    Args:
        xy: (N, 2) points.
        band: (N,) int band index in ``[0, K)``.
        weights: (N,) prior weights (default 1).
        min_scale: floor of the robust residual scale (m).

    Returns:
        centre (2,), radii (K,) (NaN for empty bands), final weights (N,).
    """
    xy = np.asarray(xy, float)
    band = np.asarray(band, int)
    K = int(band.max()) + 1 if len(band) else 0
    if len(xy) < 3 or K == 0:
        raise ValueError("circle fit needs at least 3 points")
    w0 = np.ones(len(xy)) if weights is None else np.asarray(weights, float)
    origin = (w0 @ xy) / w0.sum()  # the weighted mean
    p = xy - origin
    px, py = p[:, 0], p[:, 1]
    b = np.sum(p * p, axis=1)
    # the normal equations' sums, as products with the weights: per band (one-hot (K, N)
    # times [1, x, y, b]) and over all points ([x^2, x y, y^2, x b, y b])
    onehot = (band == np.arange(K)[:, None]).astype(float)
    per_band = np.stack([np.ones(len(p)), px, py, b], axis=1)
    overall = np.stack([px * px, px * py, py * py, px * b, py * b], axis=1)
    w = w0.copy()
    prior = None if weights is None else w0 > 0  # None: every point counts in the scale
    for _ in range(iterations):
        c, ck = _circles_solve(onehot @ (per_band * w[:, None]), w @ overall)
        radii = np.sqrt(np.clip(ck + c @ c, 0, None))
        res = np.abs(np.hypot(px - c[0], py - c[1]) - radii[band])
        scale = max(1.4826 * median(res if prior is None else res[prior]), min_scale)
        w = w0 * _tukey(res, scale)
        if np.count_nonzero(w) < 3:
            w = w0
            break
    radii = np.sqrt(np.clip(ck + c @ c, 0, None))
    radii[~onehot.any(axis=1)] = np.nan
    return c + origin, radii, w


RIDGE = 1e-12  # added to the normal equations' diagonal: an empty band's offset is 0


def _circles_solve(band_sums: np.ndarray, sums: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weighted least squares of ``b_i = 2 c . p_i + c_k`` (point ``i`` in band ``k``):
    centre ``c`` (2,) and band offsets ``c_k`` (K,), from the weighted sums per band
    ``band_sums`` (K, 4) of ``[1, x, y, b]`` and over all points ``sums`` (5,) of
    ``[x^2, x y, y^2, x b, y b]``. Every point has one band offset, so the offsets'
    block of the normal equations is diagonal: eliminating them (Schur complement)
    leaves a 2x2 system for ``c``, solved in closed form."""
    W = band_sums[:, 0] + RIDGE
    mean = band_sums[:, 1:] / W[:, None]  # per band: weighted mean x, y, b
    D = (band_sums[:, 1:3].T @ mean).tolist()  # [[Sx.mx, Sx.my, Sx.mb], [Sy.mx, Sy.my, Sy.mb]]
    sxx, sxy, syy, sxb, syb = sums.tolist()
    a11, a12, a22 = 4.0 * (sxx - D[0][0]) + RIDGE, 4.0 * (sxy - D[0][1]), 4.0 * (syy - D[1][1]) + RIDGE
    r1, r2 = 2.0 * (sxb - D[0][2]), 2.0 * (syb - D[1][2])
    det = a11 * a22 - a12 * a12
    cx, cy = (r1 * a22 - a12 * r2) / det, (a11 * r2 - a12 * r1) / det
    return np.array([cx, cy]), mean[:, 2] - 2.0 * (mean[:, 0] * cx + mean[:, 1] * cy)


def tangent_circle(u: np.ndarray, h: np.ndarray, *, iterations: int = 8,
                   min_scale: float = 0.0015) -> tuple[float, float]:
    """Fit a circle tangent to the line ``h = 0`` (a cylinder lying on the table, seen in
    its cross-section): centre ``(u0, r)``, radius ``r``. Returns ``(u0, r)``.

    Starts from the algebraic general circle, then Gauss-Newton on the geometric residual
    ``|(u, h) - (u0, r)| - r`` with Tukey re-weighting.
    """
    u, h = np.asarray(u, float), np.asarray(h, float)
    if len(u) < 3:
        raise ValueError("tangent circle fit needs at least 3 points")
    m = float(median(u))
    uu = u - m
    A = np.stack([2 * uu, 2 * h, np.ones_like(uu)], axis=1)
    sol = np.linalg.solve(A.T @ A + 1e-12 * np.eye(3), A.T @ (uu * uu + h * h))
    u0, r = float(sol[0]), float(np.clip(abs(sol[1]), 1e-3, None))
    w = np.ones(len(u))
    for _ in range(iterations):
        du, dh = uu - u0, h - r
        dist = np.maximum(np.hypot(du, dh), 1e-9)
        res = dist - r
        J = np.stack([-du / dist, -dh / dist - 1.0], axis=1)
        scale = max(1.4826 * float(median(np.abs(res))), min_scale)
        w = _tukey(np.abs(res), scale)
        JW = J * w[:, None]
        step = np.linalg.solve(JW.T @ J + 1e-9 * np.eye(2), -JW.T @ res)
        u0, r = u0 + step[0], max(r + step[1], 1e-3)
        if np.max(np.abs(step)) < 1e-6:
            break
    return u0 + m, r


def lying_axis(xy: np.ndarray, h: np.ndarray, radius: float, scale: float, *, initial: np.ndarray | None = None,
               keep_within: float = 1.0, max_points: int = 256, coarse_deg: float = 2.0, fine_deg: float = 0.25,
               offset_step: float = 0.001) -> np.ndarray:
    """The horizontal axis direction (2,) of a cylinder of ``radius`` (m) lying on the plane
    ``h = 0`` whose surface the points ``xy`` (N, 2), ``h`` (N,) are on: the direction about
    which the points' cross-section fits the circle tangent to the plane best.

    For each direction (every ``coarse_deg`` over half a turn, then every ``fine_deg``
    around the best) and each offset of the circle's centre across it (steps of
    ``offset_step``, m, within ``1.5 radius`` of the points' median), every point's distance from that circle,
    over ``3 scale``, squared and capped at 1, is summed; the smallest sum wins. Capped, a
    point off the surface (a flying pixel between the cylinder's top and the table beyond,
    a table point raised by noise beside it) costs the same at any direction, so it pulls
    none, where the points' horizontal principal axis turns toward such a veil or, with
    few points (a 50 x 22 mm cap at 1.4 m from a stereo camera: 26-200 of them, most of its
    pixels holes), follows their scatter. ``scale``: the points' noise (m), above 0; at
    most ``max_points`` points are used, evenly spread over them. ``initial`` (2,), a direction found otherwise (the points'
    principal axis), is kept unless the best direction's sum is lower by more than
    ``keep_within`` (one point off the surface: a few noisy points fit many directions
    almost alike)."""
    xy, h = np.asarray(xy, float), np.asarray(h, float)
    if len(xy) > max_points:
        keep = np.linspace(0, len(xy) - 1, max_points).astype(int)
        xy, h = xy[keep], h[keep]
    rel = xy - median(xy, axis=0)
    offsets = np.arange(-1.5 * radius, 1.5 * radius + offset_step / 2, offset_step)
    dh2 = (h - radius) ** 2

    def costs(yaws: np.ndarray) -> np.ndarray:
        across = rel @ np.stack([-np.sin(yaws), np.cos(yaws)])  # (N, Y) offsets across each direction
        d = np.abs(np.sqrt((across[:, :, None] - offsets) ** 2 + dh2[:, None, None]) - radius)
        c = np.minimum(d / (3.0 * scale), 1.0)
        return (c * c).sum(axis=0).min(axis=1)

    coarse = np.deg2rad(np.arange(0.0, 180.0, coarse_deg))
    best = float(coarse[int(np.argmin(costs(coarse)))])
    fine = best + np.deg2rad(np.arange(-coarse_deg, coarse_deg + fine_deg / 2, fine_deg))
    fine_costs = costs(fine)
    if initial is not None:
        start = np.array([float(np.arctan2(initial[1], initial[0]))])
        if float(costs(start)[0]) - float(fine_costs.min()) <= keep_within:
            return np.asarray(initial, float) / float(np.linalg.norm(initial))
    yaw = float(fine[int(np.argmin(fine_costs))])
    return np.array([np.cos(yaw), np.sin(yaw)])


def min_area_rect(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Smallest rectangle around 2-D points (N, 2): centre (2,), size (2,) with
    ``size[0] >= size[1]``, and the angle (rad) of the longer side."""
    import cv2

    (cx, cy), (a, b), ang = cv2.minAreaRect(np.ascontiguousarray(xy, np.float32))
    theta = np.radians(ang)
    if b > a:
        a, b, theta = b, a, theta + np.pi / 2
    return np.array([cx, cy]), np.array([a, b]), float(theta)


def weighted_skew(t: np.ndarray, w: np.ndarray) -> float:
    """Standardised third moment of ``t`` (N,) under weights ``w`` (N,); 0 when degenerate."""
    sw = float(np.sum(w))
    if sw <= 0 or len(t) < 3:
        return 0.0
    mu = float(np.sum(w * t) / sw)
    d = t - mu
    var = float(np.sum(w * d * d) / sw)
    if var <= 1e-12:
        return 0.0
    return float(np.sum(w * d**3) / sw / var**1.5)


def height_profile(t: np.ndarray, h: np.ndarray, bin_size: float = 0.004) -> tuple[np.ndarray, np.ndarray]:
    """Silhouette along an axis: bin centres (B,) and the highest point of each bin (B,)
    (NaN for empty bins). Independent of point density (distance, end faces)."""
    k = np.floor((t - t.min()) / bin_size).astype(int)
    n = int(k.max()) + 1
    top = np.full(n, -np.inf)
    np.maximum.at(top, k, h)
    top[~np.isfinite(top)] = np.nan
    return t.min() + (np.arange(n) + 0.5) * bin_size, top


def profile_skew(t: np.ndarray, h: np.ndarray, *, bin_size: float = 0.004) -> float:
    """Third moment of the cross-section "mass" along an axis (mass of a bin = square of
    its height): positive when the lighter end lies at +t. Weak for long objects whose
    ends differ over a short length; see :func:`end_contrast`."""
    if len(t) < 3:
        return 0.0
    c, top = height_profile(t, h, bin_size)
    return weighted_skew(c, np.nan_to_num(np.clip(top, 0, None)) ** 2)


def visible_end_contrast(t: np.ndarray, h: np.ndarray, visible: int, *, fraction: float = 0.2,
                         bin_size: float = 0.004) -> float:
    """How much lower the silhouette is at the ``visible`` end of an axis (+1: the +t end,
    -1: the -t end) than along its middle (the bins between the two end ``fraction``s), as
    a share of the middle's median height: 0 for an end as high as the middle, positive for
    a thinner one. The other end, where an occluder cuts the object, takes no part (its
    heights fall toward the cut)."""
    if len(t) < 3:
        return 0.0
    _, top = height_profile(t, h, bin_size)
    n = max(1, int(round(fraction * len(top))))
    end, mid = (top[-n:] if visible > 0 else top[:n]), top[n: len(top) - n]
    if not (np.any(np.isfinite(end)) and np.any(np.isfinite(mid))):
        return 0.0
    body = float(np.nanmedian(mid))
    return float((body - np.nanmedian(end)) / body) if body > 0 else 0.0


def end_contrast(t: np.ndarray, h: np.ndarray, *, fraction: float = 0.2, bin_size: float = 0.004) -> float:
    """Shape asymmetry between the two ends of an axis, in [-1, 1]: the relative
    difference of the silhouette's median height over the first and last ``fraction`` of
    the length (the median: a depth sensor's stray points past an end make a bin or two
    far lower). Positive when the +t end is lower (a marker's tip, a cap's open end)."""
    if len(t) < 3:
        return 0.0
    _, top = height_profile(t, h, bin_size)
    n = max(1, int(round(fraction * len(top))))
    lo, hi = np.nanmedian(top[:n]) if np.any(np.isfinite(top[:n])) else np.nan, \
        np.nanmedian(top[-n:]) if np.any(np.isfinite(top[-n:])) else np.nan
    if not (np.isfinite(lo) and np.isfinite(hi)) or max(lo, hi) <= 0:
        return 0.0
    return float((lo - hi) / max(lo, hi))
