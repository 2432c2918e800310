"""Offline accuracy of a policy on dataset episodes: integrated keyposes vs the targets.

The predicted actions (K, 14) are integrated from each episode's start keypose with
:func:`bidemosyn.features.integrate_actions`, and the reached world-frame TCP poses are
compared with the episode's ``tcp_pose`` rows. This is the quantity the twin executes.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..demo import ArmState, Keypose
from ..features import integrate_actions
from ..geometry import pose7_to_T, rotation_angle


class OfflineErrors(NamedTuple):
    """Mean errors over episodes, keyposes and arms."""

    position_m: float
    rotation_rad: float
    gripper_accuracy: float
    episodes: int

    def to_json(self) -> dict[str, float]:
        return self._asdict()


def start_keypose(tcp_pose: np.ndarray, gripper: tuple[int, int] = (0, 0)) -> Keypose:
    """Keypose from (2, 7) pose7 rows (left, right)."""
    return Keypose(0.0, ArmState(pose7_to_T(tcp_pose[0]), gripper[0]), ArmState(pose7_to_T(tcp_pose[1]), gripper[1]))


def keypose_errors(actions: np.ndarray, tcp_pose: np.ndarray, target_actions: np.ndarray) -> OfflineErrors:
    """Errors of predicted actions (E, K, 14) given targets tcp_pose (E, K, 2, 7), actions (E, K, 14)."""
    pos, rot, grip = [], [], []
    for a, tcp, tgt in zip(actions, tcp_pose, target_actions):
        kps = integrate_actions(start_keypose(tcp[0]), a)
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
    pts = subsample(torch.as_tensor(episodes.points[..., :3], device=device), points, gen)
    state = torch.as_tensor(episodes.state, device=device)
    model.eval()
    pred = model.sample(pts, state, gen).cpu().numpy()
    return keypose_errors(pred, episodes.tcp_pose, episodes.actions)
