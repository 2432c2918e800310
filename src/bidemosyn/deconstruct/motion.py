"""Arm-state distances and the block kinds of Eq. 4 and Eq. 5."""

from __future__ import annotations

from enum import Enum

import numpy as np

from ..demo import ArmState, Keypose
from ..geometry import rotation_angle
from .params import DeconstructionParams


class Kind(str, Enum):
    SINGLE_LEFT = "single-left"
    SINGLE_RIGHT = "single-right"
    DUAL = "dual"


def state_distance(a: ArmState, b: ArmState, p: DeconstructionParams) -> float:
    """``||s_b - s_a||`` in metres: translation + scaled rotation + gripper switch."""
    dp = float(np.linalg.norm(b.T_world_tcp[:3, 3] - a.T_world_tcp[:3, 3]))
    ang = rotation_angle(a.T_world_tcp[:3, :3].T @ b.T_world_tcp[:3, :3])
    return dp + p.rot_scale * ang + p.delta * abs(b.gripper - a.gripper)


def transition_kind(k0: Keypose, k1: Keypose, p: DeconstructionParams) -> Kind | None:
    """Kind of the transition k0 -> k1, or None when neither arm moves more than ζ.

    Eq. 4 (one arm moves at least δ, the other at most ζ) gives a single-arm kind, Eq. 5
    (both at least δ) a dual one. A transition that meets neither (small adjustments) is
    dual when both arms move more than ζ and single for the one arm that does.
    """
    mL = state_distance(k0.left, k1.left, p)
    mR = state_distance(k0.right, k1.right, p)
    if mL >= p.delta and mR <= p.zeta:
        return Kind.SINGLE_LEFT
    if mR >= p.delta and mL <= p.zeta:
        return Kind.SINGLE_RIGHT
    if mL >= p.delta and mR >= p.delta:
        return Kind.DUAL
    activeL, activeR = mL > p.zeta, mR > p.zeta
    if activeL and activeR:
        return Kind.DUAL
    if activeL:
        return Kind.SINGLE_LEFT
    if activeR:
        return Kind.SINGLE_RIGHT
    return None


def active_arms(kind: Kind | None) -> tuple[str, ...]:
    """Arm names that move in a transition of this kind."""
    return {Kind.SINGLE_LEFT: ("left",), Kind.SINGLE_RIGHT: ("right",), Kind.DUAL: ("left", "right")}.get(kind, ())  # type: ignore[arg-type]
