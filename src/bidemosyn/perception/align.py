"""Pose alignment, Eq. 11: the rigid transform that carries the demo's object onto the
capture's, in the world frame and left-multiplied (docs/architecture.md):

    T_demo_capture = T_world_obj(capture) @ inv(T_world_obj(demo))

so that ``T_world_grasp(capture) = T_demo_capture @ T_world_grasp(demo)``.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..errors import UnknownNameError
from .spec import ObjectEstimate


def align(demo: ObjectEstimate | np.ndarray, capture: ObjectEstimate | np.ndarray) -> np.ndarray:
    """``T_demo_capture`` (4, 4) from the demo's and the capture's estimate (or poses) of
    one object (the one Eq. 11 of :func:`bidemosyn.align.T_demo_capture`)."""
    from ..align import T_demo_capture

    return T_demo_capture(demo, capture)


def align_all(demo: Mapping[str, ObjectEstimate], capture: Mapping[str, ObjectEstimate]) -> dict[str, np.ndarray]:
    """``T_demo_capture`` per object name of ``capture``; every name must be in ``demo``."""
    out = {}
    for name, est in capture.items():
        if name not in demo:
            raise UnknownNameError("object in the demo's estimates", name, demo)
        out[name] = align(demo[name], est)
    return out
