"""Axial depth noise of a stereo depth camera and quantisation to its depth unit.

The RMS depth error of stereo at distance ``z`` is ``z^2 * subpixel / (f * B)`` (Intel's
depth-quality formula for its D400 cameras): ``subpixel`` is the RMS disparity error in
pixels of the depth imager, ``f`` its focal length in the same pixels, ``B`` the baseline.
"""

from __future__ import annotations

import numpy as np


def depth_sigma(z_m: np.ndarray, subpixel_px: float, focal_px: float, baseline_m: float) -> np.ndarray:
    """RMS depth error (m) at depth ``z_m`` (m), any shape."""
    return np.asarray(z_m, dtype=np.float64) ** 2 * subpixel_px / (focal_px * baseline_m)


def add_depth_noise(depth: np.ndarray, subpixel_px: float, focal_px: float, baseline_m: float,
                    rng: np.random.Generator) -> np.ndarray:
    """(H, W) float64 depth (m) with zero-mean Gaussian noise of :func:`depth_sigma` per pixel."""
    z = depth.astype(np.float64)
    return z + rng.standard_normal(z.shape) * np.nan_to_num(depth_sigma(z, subpixel_px, focal_px, baseline_m))


def quantise(depth: np.ndarray, unit_m: float) -> np.ndarray:
    """Depth (m) rounded to a multiple of ``unit_m`` (m); NaN stays NaN."""
    return np.round(depth / unit_m) * unit_m
