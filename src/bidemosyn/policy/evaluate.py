"""Offline accuracy of a policy on dataset episodes: integrated keyposes vs the targets.

The predicted actions (K, 14) are integrated from each episode's start state (state row 0,
the robot before the first action) with :func:`bidemosyn.dataset.features.integrate_actions`, and
the reached world-frame TCP poses are compared with the episode's ``tcp_pose`` rows. This is
the quantity the twin executes.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..dataset.features import integrate_actions
from ..geometry import pose7_to_T, rotation_angle
from .inference import keypose_from_state


class OfflineErrors(NamedTuple):
    """Mean errors over episodes, keyposes and arms."""

    position_m: float
    rotation_rad: float
    gripper_accuracy: float
    episodes: int

    def to_json(self) -> dict[str, float]:
        return self._asdict()


def keypose_errors(actions: np.ndarray, start_state: np.ndarray, tcp_pose: np.ndarray,
                   target_actions: np.ndarray) -> OfflineErrors:
    """Errors of predicted actions (E, K, 14) integrated from start states (E, 26), against
    target poses tcp_pose (E, K, 2, 7) and target gripper commands in actions (E, K, 14)."""
    pos, rot, grip = [], [], []
    for a, s0, tcp, tgt in zip(actions, start_state, tcp_pose, target_actions):
        kps = integrate_actions(keypose_from_state(np.asarray(s0, float)), a)
        for k, kp in enumerate(kps):
            for i, arm in enumerate((kp.left, kp.right)):
                T = pose7_to_T(tcp[k, i])
                pos.append(np.linalg.norm(arm.T_world_tcp[:3, 3] - T[:3, 3]))
                rot.append(rotation_angle(arm.T_world_tcp[:3, :3] @ T[:3, :3].T))
                grip.append(float(arm.gripper == int(tgt[k, 7 * i + 6] > 0.5)))
    return OfflineErrors(float(np.mean(pos)), float(np.mean(rot)), float(np.mean(grip)), len(actions))


def offline_errors(model, episodes, points: int, seed: int = 0, device: str = "cpu") -> OfflineErrors:
    """Sample every episode once (batched) with ``model`` and score the keyposes."""
    import torch

    from .sampling import subsample

    gen = torch.Generator(device=device).manual_seed(seed)
    full = torch.as_tensor(episodes.points[..., :3], device=device)
    pts = subsample(full, points, gen)
    state = torch.as_tensor(episodes.state, device=device)
    model.eval()
    pred = model.sample(pts, state, gen, full_points=full).cpu().numpy()
    return keypose_errors(pred, episodes.state, episodes.tcp_pose, episodes.actions)
