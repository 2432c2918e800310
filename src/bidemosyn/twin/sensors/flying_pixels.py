"""Flying pixels: along a depth edge the matching window straddles both surfaces, so the
depth reported there lies between the near and the far side, on the pixel's own ray."""

from __future__ import annotations

import numpy as np


def depth_edges(depth: np.ndarray, jump_m: float) -> np.ndarray:
    """(H, W) bool: pixels with a 4-neighbour whose depth differs by more than ``jump_m`` (m)
    (both pixels of every such pair; holes make no edge)."""
    z = depth.astype(np.float32)
    edge = np.zeros(z.shape, bool)
    with np.errstate(invalid="ignore"):
        h = np.abs(z[:, 1:] - z[:, :-1]) > jump_m
        v = np.abs(z[1:] - z[:-1]) > jump_m
    edge[:, 1:] |= h
    edge[:, :-1] |= h
    edge[1:] |= v
    edge[:-1] |= v
    return edge


def _window(a: np.ndarray, r: int, reduce) -> np.ndarray:
    """``reduce`` (np.fmin / np.fmax) over the (2r+1)^2 window of every pixel, NaN-aware."""
    H, W = a.shape
    pad = np.pad(a, r, constant_values=np.nan)
    out = np.full(a.shape, np.nan, a.dtype)
    for dy in range(2 * r + 1):
        for dx in range(2 * r + 1):
            out = reduce(out, pad[dy:dy + H, dx:dx + W])
    return out


def flying_band(depth: np.ndarray, jump_m: float, band_px: int) -> np.ndarray:
    """(H, W) bool: valid pixels within ``band_px`` pixels (Chebyshev) of a depth edge."""
    edge = depth_edges(depth, jump_m)
    if band_px > 1:
        near = _window(np.where(edge, 1.0, np.nan), band_px - 1, np.fmax)
        edge = np.isfinite(near)
    return edge & np.isfinite(depth)


def add_flying_pixels(depth: np.ndarray, jump_m: float, band_px: int,
                      rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(depth (H, W) float32 m, band (H, W) bool): every band pixel moved to a depth drawn
    uniformly between the nearest and farthest depth within ``band_px`` pixels of it."""
    z = depth.astype(np.float32)
    band = flying_band(z, jump_m, band_px)
    lo, hi = _window(z, band_px, np.fmin), _window(z, band_px, np.fmax)
    t = rng.random(z.shape, dtype=np.float32)
    out = z.copy()
    out[band] = (lo + t * (hi - lo))[band]
    return out, band
