"""The turns about an axial object's axis that the oracle tries: the ones that keep it
between the open fingers.

Kept apart from the oracle so that a task script can ask which turns the oracle will try
without importing the oracle (which imports every task).
"""

from __future__ import annotations

from typing import Any

import numpy as np

SYMMETRY_YAWS_DEG = (0.0, 30.0, -30.0, 60.0, -60.0, 90.0, -90.0, 120.0, -120.0, 180.0)


def symmetry_yaws(instance: Any, opening: float, margin: float = 0.002) -> tuple[float, ...]:
    """The candidate yaws (deg) of ``SYMMETRY_YAWS_DEG`` for an axial instance: all of them
    when its cross-section, turned any way, fits between fingers opened ``opening`` (m) with
    ``margin`` to spare (round ones, and polygons whose circumradius fits); else only the
    multiples of 360/sides, which map the polygon onto itself (a square bottle turned by
    30 deg spans its diagonal, wider than the open gripper)."""
    sides = int(getattr(instance, "sides", 0) or 0)
    if sides == 0:
        return SYMMETRY_YAWS_DEG
    circumradius = min(instance.size[:2]) / 2 / np.cos(np.pi / sides)
    if circumradius + margin <= opening / 2:
        return SYMMETRY_YAWS_DEG
    return tuple(d for d in SYMMETRY_YAWS_DEG if abs(d * sides / 360 - round(d * sides / 360)) < 1e-9)
