"""Flying pixels: depths that lie on no surface, mixed between the two sides of a depth edge.

A real RGB-D camera returns, along every depth discontinuity, a band of pixels whose depth
is a blend of the near and the far surface (stereo matching windows and ToF footprints
straddle the edge). Back-projected, they form a veil that hangs from each object's outline
along the viewing rays, which widens the object's footprint and hides its true edge.

Such a pixel differs in depth from the surfaces on *both* of its sides along some image
axis, and lies between them: the depth rises (or falls) steeply across it in both
directions. A surface point, even on a depth edge, continues smoothly on its own side. The
test compares each pixel with the pixels ``band`` image pixels before and after it (so a
band up to that wide is caught, and the edge pixels of either surface are kept) and calls a
step steep when it exceeds what a real surface at the steepest trusted incidence
(``config.flying_incidence_deg`` from the viewing ray) produces over that distance, plus
``config.noise_sigmas`` sigmas of the depth noise measured on the table.
"""

from __future__ import annotations

import math

import numpy as np

from .config import PerceptionConfig


def flying_pixels(depth: np.ndarray, pixel_step: int, focal: float, noise_k: float,
                  config: PerceptionConfig) -> np.ndarray:
    """(h, w) bool: the flying pixels of ``depth`` (h, w) metres (NaN or 0: invalid), an
    image whose neighbouring entries are ``pixel_step`` camera pixels apart (1: the full
    image, the stride: a grid). ``focal`` (px) and ``noise_k`` (sigma = noise_k * z^2, m^-1)
    come from the capture's camera and table."""
    d = np.asarray(depth, np.float32)
    out = np.zeros(d.shape, bool)
    if focal <= 0 or d.size == 0:
        return out
    lag = max(1, math.ceil(config.flying_band_px / pixel_step))
    slope = np.float32(lag * pixel_step / focal * math.tan(math.radians(config.flying_incidence_deg)))
    z = np.where(d > 0, d, np.float32(np.nan))
    # a real surface's step over ``lag`` entries at depth z, plus the noise of two depths
    thr = z * slope + np.float32(config.noise_sigmas * math.sqrt(2.0) * noise_k) * z * z
    with np.errstate(invalid="ignore"):
        for axis in (0, 1):
            n = d.shape[axis]
            if n <= 2 * lag:
                continue
            mid = [slice(None)] * 2
            lo, hi = list(mid), list(mid)
            mid[axis], lo[axis], hi[axis] = slice(lag, n - lag), slice(0, n - 2 * lag), slice(2 * lag, n)
            c, a, b = z[tuple(mid)], z[tuple(lo)], z[tuple(hi)]
            t = thr[tuple(mid)]
            before, after = c - a, b - c
            out[tuple(mid)] |= (before * after > 0) & (np.abs(before) > t) & (np.abs(after) > t)
    return out
