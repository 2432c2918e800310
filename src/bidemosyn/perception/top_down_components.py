"""Connected regions of points seen from above: the one grid rule that clustering and the
support estimate share."""

from __future__ import annotations

import numpy as np


def top_down_components(xy: np.ndarray, cell: float) -> tuple[np.ndarray, int]:
    """Label each point ``xy`` (N, 2) (m, world x/y) with its top-down connected region:
    points binned into square cells of ``cell`` m, the occupied cells dilated by 3x3 and
    joined 8-connected. Returns ``(labels (N,) int, n)``: labels run 1 .. n - 1 (0 is the
    background, which no point gets)."""
    import cv2

    lo = xy.min(axis=0)
    cells = np.floor((xy - lo) / cell).astype(np.int64)
    shape = tuple(cells.max(axis=0) + 1)
    occ = np.zeros(shape[::-1], np.uint8)
    occ[cells[:, 1], cells[:, 0]] = 1
    occ = cv2.dilate(occ, np.ones((3, 3), np.uint8))
    n, labels = cv2.connectedComponents(occ, connectivity=8)
    return labels[cells[:, 1], cells[:, 0]], int(n)
