"""Overlay of masks, centroids and object axes on the capture's RGB image."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from PIL import Image

from ..capture import Capture, project
from .spec import ObjectEstimate

PALETTE = np.array([[255, 80, 80], [80, 200, 255], [255, 210, 60], [160, 100, 255], [80, 255, 140], [255, 120, 220]])


def _project(capture: Capture, p_world: np.ndarray) -> np.ndarray:
    return project(capture.camera, p_world).uv


def overlay(capture: Capture, estimates: Mapping[str, ObjectEstimate], axis_length: float = 0.06) -> np.ndarray:
    """(H, W, 3) uint8: masks tinted, the origin as a dot, x/y/z axes in red/green/blue."""
    import cv2

    img = capture.rgb.astype(np.float32).copy()
    for k, (name, est) in enumerate(estimates.items()):
        col = PALETTE[k % len(PALETTE)]
        img[est.mask] = 0.5 * img[est.mask] + 0.5 * col
    img = np.ascontiguousarray(img.clip(0, 255).astype(np.uint8))
    k = max(1, int(round(min(img.shape[:2]) / 540)))  # drawing sizes scale with the image (1 on 960x540)
    for name, est in estimates.items():
        T = est.T_world_obj
        pts = np.vstack([T[:3, 3], T[:3, 3] + axis_length * T[:3, :3].T])
        uv = np.round(_project(capture, pts)).astype(int)
        o = tuple(int(x) for x in uv[0])
        for a, c in zip(range(3), ((255, 0, 0), (0, 200, 0), (0, 0, 255))):
            cv2.arrowedLine(img, o, tuple(int(x) for x in uv[a + 1]), c, 2 * k, tipLength=0.2)
        cv2.circle(img, o, 4 * k, (255, 255, 255), -1)
        cv2.putText(img, name, (o[0] + 6 * k, o[1] - 6 * k), cv2.FONT_HERSHEY_SIMPLEX, 0.5 * k, (255, 255, 255), k)
    return img


def save_overlay(capture: Capture, estimates: Mapping[str, ObjectEstimate], path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(overlay(capture, estimates)).save(path)
    return path
