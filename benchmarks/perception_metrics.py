"""What both perception benchmarks share: the capture degradations, the grasp-level error
metric, and the condition table."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from bidemosyn.capture import Capture
from bidemosyn.geometry import rotation_angle

CONDITIONS = ("clean", "noise", "occluded")


def noisy(cap: Capture, k: float, rng) -> Capture:
    """Stereo-like depth noise: sigma = k * z^2 (k in 1/m)."""
    d = cap.depth + rng.normal(0.0, 1.0, cap.depth.shape).astype(np.float32) * (k * cap.depth**2)
    return Capture(cap.rgb, d.astype(np.float32), cap.camera, cap.meta, cap.robot_joints, cap.path)


def occluded(cap: Capture, masks: Iterable[np.ndarray], frac: float, rng) -> Capture:
    """``frac`` of each mask's pixels, cut by a random straight edge, lose their depth."""
    d = cap.depth.copy()
    for m in masks:
        v, u = np.nonzero(m)
        a = rng.uniform(0, 2 * np.pi)
        proj = u * np.cos(a) + v * np.sin(a)
        cut = proj >= np.quantile(proj, 1 - frac)
        d[v[cut], u[cut]] = np.nan
    return Capture(cap.rgb, d, cap.camera, cap.meta, cap.robot_joints, cap.path)


def grasp_error(T_dc_est: np.ndarray, T_dc_true: np.ndarray, G_demo: np.ndarray) -> tuple[float, float]:
    """(mm, deg) between the demo grasp moved by the estimated and by the true T_demo_capture."""
    a, b = T_dc_est @ G_demo, T_dc_true @ G_demo
    return 1000 * float(np.linalg.norm(a[:3, 3] - b[:3, 3])), float(np.degrees(rotation_angle(a[:3, :3].T @ b[:3, :3])))


def print_condition_row_header() -> None:
    print(f"{'condition':10s} {'objects':>7s} {'fail':>4s} {'pos med':>8s} {'pos p95':>8s} {'rot med':>8s} "
          f"{'rot p95':>8s} {'flips %':>8s}")


def print_condition_row(cond: str, r: dict) -> None:
    print(f"{cond:10s} {r['objects']:7d} {r['failures']:4d} {r['pos_mm_median']:8.2f} {r['pos_mm_p95']:8.2f} "
          f"{r['rot_deg_median']:8.2f} {r['rot_deg_p95']:8.2f} {r['flip_pct']:8.2f}")
