"""From a continuous kinesthetic-teaching log to keyposes (appendix A).

The demonstrator pauses at semantic boundaries. A pause is a run of samples where both
arms move slower than ``speed_threshold`` (m/s) and turn slower than
``angular_threshold`` (rad/s) for at least ``min_pause`` seconds. Each pause gives one
keypose (its middle sample, or the first or last sample when it holds one); a gripper switch is a boundary too and gives the keypose
just before and just after the switch. The first and last samples are always keyposes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..demo import ARMS, ArmState, Keypose, Stream
from ..geometry import pose7_to_T, quat_mul, quat_conj
from ..errors import ConfigError


@dataclass(frozen=True)
class PauseDetection:
    """Thresholds of pause detection (named parameters of :func:`stream_to_keyposes`)."""

    speed_threshold: float = 0.01  # m/s
    angular_threshold: float = 0.05  # rad/s
    min_pause: float = 0.3  # s

    def __post_init__(self) -> None:
        for name in ("speed_threshold", "angular_threshold", "min_pause"):
            if getattr(self, name) <= 0:
                raise ConfigError(f"{name} must be positive, got {getattr(self, name)}", name)


def arm_speeds(t: np.ndarray, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-sample translational (m/s) and angular (rad/s) speed, (N,) each, from (N, 7) poses."""
    dt = np.diff(t)
    v = np.linalg.norm(np.diff(pose[:, :3], axis=0), axis=1) / dt
    dq = quat_mul(pose[1:, 3:], quat_conj(pose[:-1, 3:]))
    w = 2 * np.arctan2(np.linalg.norm(dq[:, 1:], axis=1), np.abs(dq[:, 0])) / dt
    # a sample's speed is the larger of its two neighbouring intervals
    pad = lambda x: np.maximum(np.r_[x[:1], x], np.r_[x, x[-1:]])  # noqa: E731
    return pad(v), pad(w)


def pause_intervals(stream: Stream, params: PauseDetection = PauseDetection()) -> list[tuple[int, int]]:
    """Inclusive sample ranges ``(start, end)`` where both arms are still long enough."""
    still = np.ones(len(stream.t), bool)
    for arm in ARMS:
        v, w = arm_speeds(stream.t, stream.pose(arm))
        still &= (v < params.speed_threshold) & (w < params.angular_threshold)
    out, start = [], None
    for i, s in enumerate(np.r_[still, False]):
        if s and start is None:
            start = i
        elif not s and start is not None:
            if stream.t[i - 1] - stream.t[start] >= params.min_pause:
                out.append((start, i - 1))
            start = None
    return out


def keypose_indices(stream: Stream, params: PauseDetection = PauseDetection()) -> list[int]:
    """Sorted sample indices of the keyposes of a stream."""
    n = len(stream.t)
    idx = {0, n - 1}
    switches = set()
    for arm in ARMS:
        g = stream.gripper(arm)
        switches.update((np.flatnonzero(np.diff(g) != 0) + 1).tolist())
    for start, end in pause_intervals(stream, params):
        inside = sorted(s for s in switches if start < s <= end)
        if inside or start == 0 or end == n - 1:
            continue  # represented by a switch below, or by the first or last sample
        idx.add((start + end) // 2)
    for s in switches:
        idx.update((s - 1, s))
    return sorted(idx)


def stream_to_keyposes(stream: Stream, params: PauseDetection = PauseDetection()) -> list[Keypose]:
    """Keyposes (world-frame TCP poses and gripper commands) found in a stream."""
    out = []
    for i in keypose_indices(stream, params):
        states = [ArmState(pose7_to_T(stream.pose(a)[i]), int(stream.gripper(a)[i])) for a in ARMS]
        out.append(Keypose(float(stream.t[i]), states[0], states[1]))
    return out
