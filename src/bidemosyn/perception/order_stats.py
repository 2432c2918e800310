"""Medians of small float arrays without ``np.median``'s per-call overhead.

Pose fits take a median of every iteration's residuals (a few hundred to a few thousand
values); ``np.median`` spends more time in its wrapper (dispatch, index bookkeeping, a
``mean`` call and a NaN check) than in its partition there. :func:`median` makes the same
partition and the same arithmetic, so it returns exactly ``np.median``'s value (and dtype):
the middle element, or the sum of the two middle ones halved, NaN when a NaN is present.
"""

from __future__ import annotations

import math

import numpy as np


def median(a: np.ndarray, axis: int | None = None):
    """``np.median(a, axis=axis)`` of a float array ``a`` (1-D, or 2-D with ``axis=0``):
    a float scalar (1-D) or (C,) array (the column medians). Other inputs (integers, other
    axes, empty arrays) are handed to ``np.median``."""
    a = np.asarray(a)
    if a.dtype.kind != "f" or a.size == 0 or not (a.ndim == 1 or (a.ndim == 2 and axis == 0)):
        return np.median(a, axis=axis)
    n = a.shape[0]
    k = n // 2
    part = np.partition(a, [k - 1, k, -1] if n % 2 == 0 else [k, -1], axis=0)
    # numpy's mean of the middle element(s): a sum that starts from +0.0 (a -0.0 median is
    # +0.0), halved in the array's dtype when there are two
    zero = part.dtype.type(0.0)
    mid = part[k] + zero if n % 2 else (part[k - 1] + part[k] + zero) / part.dtype.type(2)
    last = part[-1]
    if a.ndim == 1:
        return last if np.isnan(last) else mid
    nan = np.isnan(last)
    return np.where(nan, last, mid) if nan.any() else mid


def percentile(a: np.ndarray, q, axis: int | None = None):
    """``np.percentile(a, q, axis=axis)`` (method ``linear``) of a float array ``a`` (1-D,
    or 2-D with ``axis=0``) for a sequence of percentiles ``q`` (K,): a (K,) or (K, C)
    float64 array, the same partition and interpolation arithmetic as numpy's. A scalar
    ``q`` of a float64 ``a`` gives numpy's float64 scalar (1-D) or (C,) array, the same
    values (numpy computes a scalar ``q`` of a float32 array in float32). Other inputs
    (integers, other axes, empty arrays) are handed to numpy."""
    a = np.asarray(a)
    if a.dtype.kind != "f" or a.size == 0 or not (a.ndim == 1 or (a.ndim == 2 and axis == 0)):
        return np.percentile(a, q, axis=axis)
    if isinstance(q, (int, float)):
        if a.dtype != np.float64 or isinstance(q, bool):
            return np.percentile(a, q, axis=axis)
        return percentile(a, [q], axis=axis)[0]
    n = a.shape[0]
    virtual = (n - 1) * np.true_divide(np.asarray(q), 100)  # fractional ranks (K,)
    # the neighbours' ranks; past either end both are the end element
    ranks = [(-1, -1) if v >= n - 1 else (0, 0) if v < 0 else (math.floor(v), math.floor(v) + 1)
             for v in virtual.tolist()]
    lo, hi = [r[0] for r in ranks], [r[1] for r in ranks]
    part = np.partition(a, [0, -1] + lo + hi, axis=0)
    lo = np.array(lo)
    gamma = (virtual - lo).reshape((-1,) + (1,) * (a.ndim - 1))
    # numpy's _lerp: from the lower neighbour below half way, from the upper one above
    lower, upper = part[lo], part[hi]
    diff = upper - lower
    out = lower + diff * gamma
    np.subtract(upper, diff * (1 - gamma), out=out, where=gamma >= 0.5, casting="unsafe")
    nan = np.isnan(part[-1])
    if np.any(nan):  # numpy's copy of the NaN that sorts last (its sign bit too)
        np.copyto(out, part[-1], where=nan)
    return out
