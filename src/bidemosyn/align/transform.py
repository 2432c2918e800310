"""Eq. 11: the rigid transform that carries the demo's object onto the capture's, in the world
frame and left-multiplied (docs/architecture.md):

    T_demo_capture = T_world_obj(capture) @ inv(T_world_obj(demo))

so that ``T_world_grasp(capture) = T_demo_capture @ T_world_grasp(demo)``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..errors import UnknownNameError
from ..geometry import T_inv


def T_demo_capture(demo: Any, capture: Any) -> np.ndarray:
    """Eq. 11: ``T_world_obj(capture) · T_world_obj(demo)⁻¹`` (4, 4), from two poses (4, 4)
    or anything with a ``T_world_obj`` (an :class:`~bidemosyn.align.types.ObjectPose`, a
    perception estimate)."""
    T_d = np.asarray(getattr(demo, "T_world_obj", demo), float)
    T_c = np.asarray(getattr(capture, "T_world_obj", capture), float)
    return T_c @ T_inv(T_d)


align = T_demo_capture
"""``T_demo_capture`` (4, 4) from the demo's and the capture's estimate (or poses) of one object."""


def align_all(demo: Mapping[str, Any], capture: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """``T_demo_capture`` per object name of ``capture``; every name must be in ``demo``."""
    out = {}
    for name, est in capture.items():
        if name not in demo:
            raise UnknownNameError("object in the demo's estimates", name, demo)
        out[name] = T_demo_capture(demo[name], est)
    return out
