"""The right arm's cap-twisting sequence of unscrew, shared by the long-horizon tasks:
grasp the cap from above, twist it counter-clockwise ``N_TWISTS`` x ``TWIST_DEG``, regrasping
between twists, then lift it off. The left arm keeps its pose throughout."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .base import Anchor
from .poses import WORLD, down, lifted
from .unscrew import CAP_GRIP_UP, CAP_YAW_DEG, N_TWISTS, TWIST_DEG

Add = Callable[..., None]


def add_twists(add: Add, left: np.ndarray, cap_w: np.ndarray, pitch: float, right_anchor: Anchor,
               left_anchor: Anchor = WORLD, lift_off: float = 0.06) -> None:
    """Append the twist keyposes through ``add(dt, left, lg, right, rg, la, ra)``; ``cap_w``
    (3,) is the seated cap's centre (world), ``pitch`` the thread's rise per turn (m)."""
    rise = pitch * TWIST_DEG / 360

    def grip(k: int, yaw: float) -> np.ndarray:
        return down("right", np.asarray(cap_w) + [0, 0, CAP_GRIP_UP + k * rise], np.deg2rad(yaw))

    la, ra = left_anchor, right_anchor
    add(1.5, left, 1, lifted(grip(0, CAP_YAW_DEG), 0.06), 0, la, ra)
    add(1.5, left, 1, grip(0, CAP_YAW_DEG), 0, la, ra)
    add(1.0, left, 1, grip(0, CAP_YAW_DEG), 1, la, ra)
    for k in range(N_TWISTS):
        twisted = grip(k + 1, CAP_YAW_DEG + TWIST_DEG)
        add(1.5, left, 1, twisted, 1, la, ra)
        if k < N_TWISTS - 1:
            add(1.0, left, 1, twisted, 0, la, ra)
            add(1.5, left, 1, grip(k + 1, CAP_YAW_DEG), 0, la, ra)
            add(1.0, left, 1, grip(k + 1, CAP_YAW_DEG), 1, la, ra)
    add(2.0, left, 1, lifted(grip(N_TWISTS, CAP_YAW_DEG + TWIST_DEG), lift_off), 1, la, ra)
