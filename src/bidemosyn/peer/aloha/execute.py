"""Execute a joint path in the peer's physics and judge it with the peer's reward.

The same executor runs every plan (synthesized episodes, the oracle, the unchanged demo):
keyposes' joints plus, per keypose, the via points of the path that leads to it (a dataset's
dense trajectory, planned detours included). Each segment is re-timed at
``MAX_JOINT_SPEED`` (its largest joint change sets its duration, at least
``MIN_SEGMENT``), joint targets are interpolated at the peer's 50 Hz control period, the arms
hold each keypose for ``KEYPOSE_DWELL`` (the peer's arms lag their position targets under
joint friction), and a gripper switch holds them ``GRIP_DWELL`` while the fingers move.
Success is the peer's: the reward reaches ``max_reward`` (ACT's evaluation takes the
episode's highest reward).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from .physics import CONTROL_DT, PeerScene, gripper_ctrl

MAX_JOINT_SPEED = 0.8   # rad/s of the fastest joint on a segment
MIN_SEGMENT = 0.2       # s per keypose-to-keypose segment
KEYPOSE_DWELL = 0.2     # s at every keypose
GRIP_DWELL = 0.6        # s of finger motion at a gripper switch
END_HOLD = 0.6          # s at the last keypose


class Execution(NamedTuple):
    success: bool
    max_reward: int
    final_reward: int
    steps: int


def _steps(seconds: float) -> int:
    return max(1, int(round(seconds / CONTROL_DT)))


def control_targets(joints: np.ndarray, gripper: np.ndarray,
                    via: Sequence[np.ndarray | None] | None = None) -> list[tuple[np.ndarray, np.ndarray]]:
    """(12,) joint and (2,) gripper targets per control period from keyposes' (K, 12) joints,
    (K, 2) gripper commands (keypose k's command holds once it is reached) and ``via[k]``
    (M, 12) points strictly between keypose k-1 and k (None: a straight joint move)."""
    out: list[tuple[np.ndarray, np.ndarray]] = []
    for k in range(len(joints)):
        if k > 0:
            mid = via[k] if via is not None and via[k] is not None else np.zeros((0, joints.shape[1]))
            path = np.vstack([joints[k - 1], mid, joints[k]])
            length = np.abs(np.diff(path, axis=0)).max(axis=1)
            s_knots = np.concatenate([[0.0], np.cumsum(length)])
            n = _steps(max(MIN_SEGMENT, s_knots[-1] / MAX_JOINT_SPEED))
            for s in np.linspace(0, s_knots[-1], n + 1)[1:]:
                q = np.array([np.interp(s, s_knots, path[:, j]) for j in range(path.shape[1])])
                out.append((q, gripper[k - 1]))
        dwell = GRIP_DWELL if k == 0 or np.any(gripper[k] != gripper[k - 1]) else KEYPOSE_DWELL
        out.extend((joints[k], gripper[k]) for _ in range(_steps(dwell)))
    out.extend((joints[-1], gripper[-1]) for _ in range(_steps(END_HOLD)))
    return out


def execute(scene: PeerScene, joints: np.ndarray, gripper: np.ndarray,
            via: Sequence[np.ndarray | None] | None = None) -> Execution:
    """Run keyposes (K, 12) / (K, 2) (bidemosyn's gripper commands, 1 closed) with optional
    via points from the scene's current state; the arms first move from where they stand
    to keypose 0."""
    joints, gripper = np.asarray(joints, float), np.asarray(gripper, float)
    here = np.concatenate([scene.joints("left"), scene.joints("right")])
    joints = np.vstack([here, joints])
    gripper = np.vstack([gripper[:1], gripper])
    via = None if via is None else [None, *via]
    best, r = 0, 0
    targets = control_targets(joints, gripper, via)
    for q, g in targets:
        r = scene.step(q[:6], q[6:], (gripper_ctrl(g[0]), gripper_ctrl(g[1])))
        best = max(best, r)
    return Execution(best >= int(scene.reward.max_reward), best, r, len(targets))
