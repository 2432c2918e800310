"""Imager noise on an 8-bit image: photon shot noise plus read noise, in electrons.

A pixel value ``DN`` (0-255) collects ``DN / 255 * full_well_e`` electrons; its noise has
variance ``electrons + read_noise_e^2`` (Poisson shot noise approximated as Gaussian, and
Gaussian read noise), converted back to DN and rounded.
"""

from __future__ import annotations

import numpy as np


def noise_sigma_dn(full_well_e: float, read_noise_e: float) -> np.ndarray:
    """(256,) float32 RMS noise (DN) of each 8-bit level."""
    gain = full_well_e / 255.0  # electrons per DN
    return (np.sqrt(np.arange(256) * gain + read_noise_e ** 2) / gain).astype(np.float32)


def add_rgb_noise(image: np.ndarray, full_well_e: float, read_noise_e: float, rng: np.random.Generator) -> np.ndarray:
    """uint8 image of the same shape as ``image`` (uint8) with shot and read noise."""
    sigma = noise_sigma_dn(full_well_e, read_noise_e)[image]
    noisy = rng.standard_normal(image.shape, dtype=np.float32)
    noisy *= sigma
    noisy += image
    return np.clip(np.rint(noisy), 0, 255).astype(np.uint8)
