"""Pause detection in a continuous kinesthetic log."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.demo import Stream
from bidemosyn.deconstruct.keyposes import PauseDetection, keypose_indices, pause_intervals, stream_to_keyposes


def piecewise_stream(waypoints, grip_left, hz=20.0, move_s=1.0, pause_s=0.6, seed=0):
    """Left arm visits ``waypoints`` (x only), pausing at each; gripper switches mid-pause."""
    rng = np.random.default_rng(seed)
    ts, xs, gs = [], [], []
    t = 0.0
    for i, (x0, x1) in enumerate(zip(waypoints, waypoints[1:])):
        for s in np.linspace(0, 1, int(move_s * hz), endpoint=False):
            ts.append(t); xs.append(x0 + (x1 - x0) * (3 * s**2 - 2 * s**3)); gs.append(grip_left[i]); t += 1 / hz
        for j in range(int(pause_s * hz)):
            ts.append(t); xs.append(x1); gs.append(grip_left[i + 1] if j >= pause_s * hz / 2 else grip_left[i]); t += 1 / hz
    n = len(ts)
    pose = np.tile([0.0, 0, 0.3, 1, 0, 0, 0], (n, 1))
    pose[:, 0] = np.asarray(xs) + rng.normal(0, 2e-5, n)  # sensor noise
    return Stream(np.asarray(ts), pose, np.asarray(gs, int), np.tile([0.5, 0, 0.3, 1, 0, 0, 0], (n, 1)), np.zeros(n, int))


def test_pauses_become_keyposes():
    s = piecewise_stream([0.0, 0.1, 0.2, 0.35], grip_left=[0, 0, 0, 0])
    assert len(pause_intervals(s)) == 3
    kps = stream_to_keyposes(s)
    xs = [round(k.left.position[0], 3) for k in kps]
    assert xs == [0.0, 0.1, 0.2, 0.35]


def test_gripper_switch_marks_a_boundary():
    s = piecewise_stream([0.0, 0.1, 0.2], grip_left=[0, 1, 1])
    kps = stream_to_keyposes(s)
    grips = [k.left.gripper for k in kps]
    assert grips == [0, 0, 1, 1]  # start, before the close, after it, end
    assert np.isclose(kps[1].left.position[0], 0.1, atol=1e-3) and np.isclose(kps[2].left.position[0], 0.1, atol=1e-3)


def test_thresholds_are_parameters():
    s = piecewise_stream([0.0, 0.1, 0.2], grip_left=[0, 0, 0], pause_s=0.6)
    assert len(pause_intervals(s, PauseDetection(min_pause=0.3))) == 2
    assert len(pause_intervals(s, PauseDetection(min_pause=0.8))) == 0
    assert len(keypose_indices(s, PauseDetection(min_pause=0.8))) == 2  # start and end only
    with pytest.raises(ValueError, match="min_pause must be positive"):
        PauseDetection(min_pause=0)
