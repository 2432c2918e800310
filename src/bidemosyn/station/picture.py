"""The picture of a cycle's outcome that the page shows beside the feed.

An accepted cycle's picture is the one ``bidemosyn dataset view`` draws of its episode
(:func:`~bidemosyn.dataset.view.view_of_episode` and
:func:`~bidemosyn.dataset.view.episode_png` on the episode the writer was handed and the
capture as the pipeline read it, nothing read back). A rejected cycle's picture is its
capture with the stage and reason written across the top.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..capture import Capture
from ..dataset import Episode

BANNER_RGB = (255, 140, 0)
"""Colour of a rejection's banner text (RGB)."""


def cycle_picture(outcome, capture: Capture, workcell: str | Path, index: int = 0) -> np.ndarray:
    """(H, W, 3) uint8 RGB at the capture's size: ``episode_png`` of an accepted
    :class:`~bidemosyn.dataset.Episode` (``index``: its place among the dataset's
    episodes, as ``dataset view --episode`` counts), else :func:`rejection_png` of the
    :class:`~bidemosyn.dataset.Rejection`; ``workcell``: the workcell's name or file."""
    from ..dataset.view import episode_png, view_of_episode

    if isinstance(outcome, Episode):
        return episode_png(view_of_episode(outcome, capture, workcell, index))
    return rejection_png(capture, outcome.stage, outcome.reason, outcome.detail)


def rejection_png(capture: Capture, stage: str, reason: str, detail: str = "") -> np.ndarray:
    """(H, W, 3) uint8 RGB: the capture's image, darkened under a banner that reads
    ``rejected at STAGE: REASON`` and the start of ``detail``."""
    import cv2

    img = np.ascontiguousarray(capture.rgb[..., :3].astype(np.uint8).copy())
    s = max(1, int(round(min(img.shape[:2]) / 540)))  # text sizes scale with the image (1 on 960x540)
    lines = [f"{capture.name}: rejected at {stage}: {reason}"]
    if detail:
        lines.append(detail[:100] + ("..." if len(detail) > 100 else ""))
    height = (14 + 26 * len(lines)) * s
    img[:height] = (img[:height].astype(np.float32) * 0.35).astype(np.uint8)
    for i, text in enumerate(lines):
        scale = (0.7 if i == 0 else 0.45) * s
        cv2.putText(img, text, (10 * s, (30 + 26 * i) * s), cv2.FONT_HERSHEY_SIMPLEX, scale, BANNER_RGB,
                    max(1, s + (i == 0)), cv2.LINE_AA)
    return img


def png_bytes(img: np.ndarray) -> bytes:
    """The PNG file of an (H, W, 3) uint8 RGB image (OpenCV, zlib level 1: lossless, fast)."""
    import cv2

    ok, buf = cv2.imencode(".png", np.ascontiguousarray(img[:, :, ::-1]), [cv2.IMWRITE_PNG_COMPRESSION, 1])
    if not ok:
        raise ValueError("OpenCV could not encode the picture as PNG")
    return buf.tobytes()
