"""Flying pixels: depths that lie on no surface, mixed between the two sides of a depth edge.

A real RGB-D camera returns, along every depth discontinuity, a band of pixels whose depth
is a blend of the near and the far surface (stereo matching windows, ToF footprints and
multisampled renders straddle the edge). Back-projected, they form a veil that hangs from
each object's outline along the viewing rays: it widens the object's footprint and hides
its true edge.

Along an image axis, such a pixel sits between two surfaces and belongs to neither: the
pixels ``band`` entries before and after it (past a band up to that wide) lie on surfaces,
each continuing less steeply than ``config.flying_incidence_deg`` from the viewing ray (a
hole beside the band, where the sensor returned nothing, is looked past), and
the pixel's depth differs from both by more than such a surface changes over that distance,
plus ``config.noise_sigmas`` sigmas of the depth noise measured on the table. A point on a
steep wall is kept: the wall goes on steeply beside it.
"""

from __future__ import annotations

import math

import numpy as np

from .config import PerceptionConfig


def flying_pixels(depth: np.ndarray, pixel_step: int, focal: float, noise_k: float,
                  config: PerceptionConfig) -> np.ndarray:
    """(h, w) bool: the flying pixels of ``depth`` (h, w) metres (NaN or 0: invalid), an
    image whose neighbouring entries are ``pixel_step`` camera pixels apart (1: the full
    image; the stride: a grid). ``focal`` (px) and ``noise_k`` (sigma = noise_k * z^2, m^-1)
    come from the capture's camera and table."""
    d = np.asarray(depth, np.float32)
    out = np.zeros(d.shape, bool)
    if focal <= 0 or d.size == 0:
        return out
    lag = max(1, math.ceil(config.flying_band_px / pixel_step))
    z = np.where(d > 0, d, np.float32(np.nan))
    # depth change (m per m of depth) of a surface at the steepest trusted incidence over one entry
    per_entry = np.float32(pixel_step / focal * math.tan(math.radians(config.flying_incidence_deg)))
    noise = np.float32(config.noise_sigmas * math.sqrt(2.0) * noise_k) * z * z  # of a difference of two depths
    flat = z * per_entry + noise
    steep = z * (per_entry * lag) + noise
    reach = lag + config.flying_band_px + 1  # the farthest entry a side's surface is looked for at
    with np.errstate(invalid="ignore"):
        for axis in (0, 1):
            n = d.shape[axis]
            if n <= 2 * reach + 2:
                continue

            def at(offset: int) -> np.ndarray:
                sl = [slice(None)] * 2
                sl[axis] = slice(reach + offset, n - reach + offset)
                return z[tuple(sl)]

            def side(sign: int) -> tuple[np.ndarray, np.ndarray]:
                """The first valid entry ``lag`` or more entries away on one side (a hole
                next to the band is skipped, up to ``flying_band_px`` entries), and the
                entry beyond it."""
                near, beyond = at(sign * lag), at(sign * (lag + 1))
                for extra in range(1, config.flying_band_px + 1):
                    hole = ~np.isfinite(near)
                    near = np.where(hole, at(sign * (lag + extra)), near)
                    beyond = np.where(hole, at(sign * (lag + extra + 1)), beyond)
                return near, beyond

            c = at(0)
            (a, a2), (b, b2) = side(-1), side(1)
            mid = [slice(None)] * 2
            mid[axis] = slice(reach, n - reach)
            s, f = steep[tuple(mid)], flat[tuple(mid)]
            before, after = c - a, b - c
            out[tuple(mid)] |= ((before * after > 0) & (np.abs(before) > s) & (np.abs(after) > s)
                                & (np.abs(a - a2) < f) & (np.abs(b2 - b) < f))
    return out
