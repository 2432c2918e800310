"""Imager noise on an 8-bit image: photon shot noise plus read noise, in electrons.

A pixel value ``DN`` (0-255) collects ``DN / 255 * full_well_e`` electrons; its noise has
variance ``electrons + read_noise_e^2`` (Poisson shot noise approximated as Gaussian, and
Gaussian read noise), converted back to DN and rounded.
"""

from __future__ import annotations

import numpy as np


def add_rgb_noise(image: np.ndarray, full_well_e: float, read_noise_e: float, rng: np.random.Generator) -> np.ndarray:
    """uint8 image of the same shape as ``image`` (uint8) with shot and read noise."""
    gain = np.float32(full_well_e / 255.0)  # electrons per DN
    e = image.astype(np.float32) * gain
    sigma = np.sqrt(e + np.float32(read_noise_e ** 2))
    noisy = e + rng.standard_normal(e.shape, dtype=np.float32) * sigma
    return np.clip(np.rint(noisy / gain), 0, 255).astype(np.uint8)
