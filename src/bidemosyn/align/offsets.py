"""Eq. 12, the instance offset: ``s' = s + λ(Δl, Δw, Δh)`` applied per object axis in
proportion to where a point sits in the demo object's box (module doc of
:mod:`bidemosyn.align.recombine`)."""

from __future__ import annotations

import numpy as np

from ..geometry import T_inv
from .types import ObjectPose


def eq12_point(p_obj: np.ndarray, demo_size: np.ndarray, capture_size: np.ndarray, lam: float) -> np.ndarray:
    """Eq. 12 on a point (3,) of the demo object's frame: where it lies on the capture's
    instance, ``p + λ·Δsize/2·clip(p / (size_demo/2), -1, 1)`` (metres)."""
    half = np.maximum(np.asarray(demo_size, float) / 2, 1e-6)
    delta = (np.asarray(capture_size, float) - np.asarray(demo_size, float)) / 2
    return np.asarray(p_obj, float) + lam * delta * np.clip(np.asarray(p_obj, float) / half, -1.0, 1.0)


def instance_offset(T_world_tcp_aligned: np.ndarray, demo: ObjectPose, capture: ObjectPose, lam: float) -> np.ndarray:
    """Eq. 12 applied to an aligned TCP pose (4, 4): returns the shifted pose."""
    p_obj = (T_inv(capture.T_world_obj) @ T_world_tcp_aligned)[:3, 3]
    shift_obj = eq12_point(p_obj, demo.size, capture.size, lam) - p_obj
    out = T_world_tcp_aligned.copy()
    out[:3, 3] += capture.T_world_obj[:3, :3] @ shift_obj
    return out
