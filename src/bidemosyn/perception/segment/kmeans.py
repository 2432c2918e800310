"""Small vectorised helpers of the classic segmenter: 2-means and RGB -> CIE Lab."""

from __future__ import annotations

import numpy as np


def rgb_to_lab(rgb: np.ndarray) -> np.ndarray:
    """CIE Lab (N, 3) float32 (L in [0, 100]) of uint8 RGB colours (N, 3)."""
    import cv2

    img = np.ascontiguousarray(rgb, np.uint8).reshape(-1, 1, 3).astype(np.float32) / 255.0
    return cv2.cvtColor(img, cv2.COLOR_RGB2LAB).reshape(-1, 3)


def kmeans2(x: np.ndarray, *, iterations: int = 12, seed: int = 0) -> np.ndarray:
    """Labels (N,) in {0, 1} of a 2-means clustering of features (N, D); the two seeds
    are a random point's farthest point and that point's farthest point."""
    rng = np.random.default_rng(seed)
    a = x[np.argmax(np.sum((x - x[rng.integers(len(x))]) ** 2, axis=1))]
    b = x[np.argmax(np.sum((x - a) ** 2, axis=1))]
    centres = np.stack([a, b])
    labels = np.zeros(len(x), int)
    for _ in range(iterations):
        d = np.sum((x[:, None, :] - centres[None]) ** 2, axis=2)
        new = np.argmin(d, axis=1)
        if np.array_equal(new, labels) and _ > 0:
            break
        labels = new
        for k in (0, 1):
            if np.any(labels == k):
                centres[k] = x[labels == k].mean(axis=0)
    return labels
