"""Is a mug's handle candidate a handle? Its width across the side it sticks out of, against the demo's.

A handle is a narrow bar: seen from above, the points that stick out of a cup's side span
about the bar's width across that side (9-20 mm on the twin's mugs). A wall that sticks out
of a fitted outline (a rim rectangle shortened by an occluder, a circle fitted too small)
spans the cup's side (44-79 mm). The demo's own estimate measures the handle
(:func:`seen_handle_width`); a capture's candidate is a handle where its points' width
across the candidate's direction stays within that width, scaled by the cup's width against
the demo's cup, widened by the depth noise on both edges (:func:`handle_width_limit`).
The chosen one of several handle-like candidates must hold clearly more points than each
other (:func:`clearly_best`); otherwise the handle's direction is ambiguous.
"""

from __future__ import annotations

import numpy as np

from .order_stats import percentile

WIDTH_PCT = (5.0, 95.0)  # percentiles of the points' offsets across the handle that bound its width
NOISE_SIGMAS = 3.0  # each edge of a handle seen through depth noise moves out by this many sigmas
MIN_POINTS = 20
RIVAL_SIGMAS = 2.0  # the best candidate's count exceeds the second's by this many standard errors of their difference


def seen_handle_width(points_obj: np.ndarray, size: np.ndarray, reach: float) -> float | None:
    """Metres: the width across the handle of a mug's points ``points_obj`` (N, 3) in its
    own frame (x toward the handle, origin the box centre, ``size`` (3,) the box: length
    with the handle, the cup's width, height), the 5th to 95th percentile of the handle's
    points' y (the points beyond the cup's wall by more than ``reach`` m, above the lowest
    quarter of its height), or None: fewer than ``MIN_POINTS`` of them."""
    p = np.asarray(points_obj, float)
    length, cup = float(size[0]), float(size[1])
    wall = -length / 2 + cup  # the cup spans x from -length/2 to its width past that
    sel = (p[:, 0] > wall + reach) & (p[:, 2] > -float(size[2]) / 4)
    if sel.sum() < MIN_POINTS:
        return None
    lo, hi = percentile(p[sel, 1], list(WIDTH_PCT))
    return float(hi - lo)


def handle_width_limit(ref_width: float | None, ref_cup: float, cup: float, sigma: float) -> float:
    """Metres: the widest a handle candidate may span across its direction on a cup
    ``cup`` m wide: the demo's handle ``ref_width`` (m) on its cup ``ref_cup`` m wide,
    scaled to this cup, plus ``NOISE_SIGMAS`` of the horizontal depth noise ``sigma`` (m)
    on each edge; infinite where the demo saw no handle (nothing to compare with)."""
    if ref_width is None or ref_cup <= 0:
        return float("inf")
    return float(ref_width) * float(cup) / float(ref_cup) + 2.0 * NOISE_SIGMAS * float(sigma)


def across_width(rel: np.ndarray, direction: np.ndarray) -> float:
    """Metres: the 5th to 95th percentile span of the offsets ``rel`` (N, 2, from the
    cup's axis or side centre) across the unit ``direction`` (2,)."""
    d = np.asarray(direction, float)
    u = np.asarray(rel, float) @ np.array([-d[1], d[0]])
    lo, hi = percentile(u, list(WIDTH_PCT))
    return float(hi - lo)


def clearly_best(best: int, others: list[int]) -> bool:
    """Whether the chosen candidate's point count ``best`` exceeds each of the ``others``'
    by at least ``RIVAL_SIGMAS`` standard errors of their difference (counts of points
    scatter like Poisson counts: the difference's standard error is the square root of
    their sum). True without others."""
    if not others:
        return True
    b = max(others)
    return best - b >= RIVAL_SIGMAS * float(np.sqrt(best + b))
