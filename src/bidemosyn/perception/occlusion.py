"""Which parts of an object's outline are cut by an occluder rather than by its own edge.

A mask pixel on the outline is *occluded* when pixels just outside the mask are invalid
(no depth, in a hole wider than a depth sensor's thin holes along every edge) or clearly closer to the camera than the object there:
something in front hides the object's continuation. The outline against the table (farther) is the object's own
edge. Pose estimation uses this to tell a truly short extent from a hidden one.
"""

from __future__ import annotations

import numpy as np


def occluded_outline(depth: np.ndarray, mask: np.ndarray, *, ring: int = 4, margin: float = 0.01,
                     box: tuple[int, int, int, int] | None = None, own: np.ndarray | None = None,
                     min_hole: int = 1) -> np.ndarray:
    """(H, W) bool: outline pixels of ``mask`` next to an occluder.

    Args:
        depth: (H, W) metres, NaN invalid.
        mask: (H, W) bool object mask.
        ring: width (pixels) of the band outside the mask that is inspected.
        margin: how much closer (m) than the object a pixel must be to count as in front.
        box: ``(v0, v1, u0, u1)``, pixel rows ``v0:v1`` and columns ``u0:u1`` that hold every
            mask pixel, when the caller knows them (a larger box gives the same result: the
            filters reach ``2 * ring`` pixels from the mask, the window ``2 * ring + 1``);
            None: found from the mask.
        own: (H, W) bool, pixels of the object itself left out of ``mask`` (its segment's
            valid depths that were rejected: noise, flying pixels); never an occluder.
        min_hole: the narrowest hole (pixels across) that counts as an occluder; a
            narrower one along an edge is the sensor's (steep or flying pixels removed).
    """
    import cv2

    out = np.zeros(mask.shape, bool)
    if box is None:
        rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
        if len(rows) == 0:
            return out
        box = (int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1)
    pad = 2 * ring + 1
    v0, v1 = max(box[0] - pad, 0), min(box[1] + pad, mask.shape[0])
    u0, u1 = max(box[2] - pad, 0), min(box[3] + pad, mask.shape[1])
    m = mask[v0:v1, u0:u1].astype(np.uint8)
    d = depth[v0:v1, u0:u1]
    k = np.ones((2 * ring + 1, 2 * ring + 1), np.uint8)
    band = (cv2.dilate(m, k) > 0) & (m == 0)
    if own is not None:
        band &= ~own[v0:v1, u0:u1]
    obj_d = np.where(m > 0, np.nan_to_num(d, nan=0.0), 0.0).astype(np.float32)
    near_obj = cv2.dilate(obj_d, k)  # the farthest object depth nearby
    hole = ~np.isfinite(d)
    if min_hole > 1:
        hole = cv2.morphologyEx(hole.astype(np.uint8), cv2.MORPH_OPEN, np.ones((min_hole, min_hole), np.uint8)) > 0
    with np.errstate(invalid="ignore"):
        occluder = band & (hole | (d < near_obj - margin))
    outline = (m > 0) & (cv2.erode(m, np.ones((3, 3), np.uint8)) == 0)
    out[v0:v1, u0:u1] = outline & (cv2.dilate(occluder.astype(np.uint8), k) > 0)
    return out
