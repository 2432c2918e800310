"""Which parts of an object's outline are cut by an occluder rather than by its own edge.

A mask pixel on the outline is *occluded* when pixels just outside the mask are invalid
(no depth) or clearly closer to the camera than the object there: something in front hides
the object's continuation. The outline against the table (farther) is the object's own
edge. Pose estimation uses this to tell a truly short extent from a hidden one.
"""

from __future__ import annotations

import numpy as np


def occluded_outline(depth: np.ndarray, mask: np.ndarray, *, ring: int = 4, margin: float = 0.01) -> np.ndarray:
    """(H, W) bool: outline pixels of ``mask`` next to an occluder.

    Args:
        depth: (H, W) metres, NaN invalid.
        mask: (H, W) bool object mask.
        ring: width (pixels) of the band outside the mask that is inspected.
        margin: how much closer (m) than the object a pixel must be to count as in front.
    """
    import cv2

    out = np.zeros(mask.shape, bool)
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if len(rows) == 0:
        return out
    pad = 2 * ring + 1
    v0, v1 = max(rows[0] - pad, 0), min(rows[-1] + pad + 1, mask.shape[0])
    u0, u1 = max(cols[0] - pad, 0), min(cols[-1] + pad + 1, mask.shape[1])
    m = mask[v0:v1, u0:u1].astype(np.uint8)
    d = depth[v0:v1, u0:u1]
    k = np.ones((2 * ring + 1, 2 * ring + 1), np.uint8)
    band = (cv2.dilate(m, k) > 0) & (m == 0)
    obj_d = np.where(m > 0, np.nan_to_num(d, nan=0.0), 0.0).astype(np.float32)
    near_obj = cv2.dilate(obj_d, k)  # the farthest object depth nearby
    with np.errstate(invalid="ignore"):
        occluder = band & (~np.isfinite(d) | (d < near_obj - margin))
    outline = (m > 0) & (cv2.erode(m, np.ones((3, 3), np.uint8)) == 0)
    out[v0:v1, u0:u1] = outline & (cv2.dilate(occluder.astype(np.uint8), k) > 0)
    return out
