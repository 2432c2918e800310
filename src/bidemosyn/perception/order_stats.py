"""Medians of small float arrays without ``np.median``'s per-call overhead.

Pose fits take a median of every iteration's residuals (a few hundred to a few thousand
values); ``np.median`` spends more time in its wrapper (dispatch, index bookkeeping, a
``mean`` call and a NaN check) than in its partition there. :func:`median` makes the same
partition and the same arithmetic, so it returns exactly ``np.median``'s value (and dtype):
the middle element, or the sum of the two middle ones halved, NaN when a NaN is present.
"""

from __future__ import annotations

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
