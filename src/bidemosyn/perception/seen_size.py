"""The size of an object as a camera's view of it measures: the extents of its visible points.

A segmenter's cluster holds the visible surface only: an upright cylinder seen from the
side shows its front half, so its top-down extent along the view is about its radius plus
what its top face adds, whatever its true diameter. Ranking clusters against the demo's
object compares like with like: the cluster's extents against the extents of the demo's
own visible points (:attr:`~.spec.ObjectSpec.seen_size`), not against its fitted box.
"""

from __future__ import annotations

import numpy as np

from .order_stats import percentile


def seen_size(xy: np.ndarray, h: np.ndarray) -> np.ndarray:
    """(3,) ``l >= w, h`` (m) of points with top-down positions ``xy`` (N, 2) (m) and heights
    ``h`` (N,) (m above the table): their 1st-99th percentile extents along the principal
    axes of ``xy``, and the 99th percentile height (the object rests on the table: its top
    is its height). Zero extents for fewer than 3 points."""
    xy = np.asarray(xy, float)
    if len(xy) >= 3:
        mu = xy.mean(axis=0)
        _, vec = np.linalg.eigh(np.cov((xy - mu).T))
        proj = (xy - mu) @ vec[:, ::-1]
        lo, hi = percentile(proj, [1, 99], axis=0)
        lw = hi - lo
    else:
        lw = np.zeros(2)
    return np.array([lw[0], lw[1], float(percentile(np.asarray(h, float), 99)) if len(h) else 0.0])
