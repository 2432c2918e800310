"""Fixtures of the sensor tests: one settled twin scene per module, synthetic frames."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.twin.scene import build_scene
from bidemosyn.twin.tasks import get_task


@pytest.fixture(scope="module")
def pouring_scene():
    """The pouring task's default scene, settled (built once per test module)."""
    return build_scene(get_task("pouring"))


def pinhole_K(width: int = 320, height: int = 240, f: float = 300.0) -> np.ndarray:
    """(3, 3) intrinsics of a small synthetic camera, principal point at the image centre."""
    return np.array([[f, 0, (width - 1) / 2], [0, f, (height - 1) / 2], [0, 0, 1.0]])


def grey(height: int = 240, width: int = 320, level: int = 128) -> np.ndarray:
    """(H, W, 3) uint8 image of one grey level."""
    return np.full((height, width, 3), level, np.uint8)
