"""DP3-style observation encoder: a PointNet MLP over object points plus a 2-layer
proprioception MLP (appendix C), in the world frame with dataset normalisation.

Normalisation (fitted once on the training set, stored as buffers so it travels in the
checkpoint): points are centred by the dataset's mean point and divided by one scalar
spread; state and actions are standardised per dimension (actions per keypose step and
dimension, (K, 14)), with a floor on the standard deviation for constant dimensions.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from .config import PolicyConfig

STD_FLOOR = 1e-3


def _t(x: np.ndarray) -> torch.Tensor:
    return torch.as_tensor(np.asarray(x, np.float32))


class DP3Encoder(nn.Module):
    """points (B, N, 3) world, state (B, 26) -> embedding (B, obs_dim + state_embed)."""

    def __init__(self, cfg: PolicyConfig, horizon: int, state_dim: int = 26, action_dim: int = 14):
        super().__init__()
        h = cfg.encoder_hidden
        self.point_mlp = nn.Sequential(
            nn.Linear(3, h), nn.LayerNorm(h), nn.ReLU(),
            nn.Linear(h, 2 * h), nn.LayerNorm(2 * h), nn.ReLU(),
            nn.Linear(2 * h, 4 * h), nn.LayerNorm(4 * h), nn.ReLU(),
        )
        self.point_head = nn.Sequential(nn.Linear(4 * h, cfg.obs_dim), nn.LayerNorm(cfg.obs_dim))
        self.state_mlp = nn.Sequential(nn.Linear(state_dim, cfg.state_embed), nn.ReLU(),
                                       nn.Linear(cfg.state_embed, cfg.state_embed))
        self.out_dim = cfg.obs_dim + cfg.state_embed
        self.register_buffer("p_mean", torch.zeros(3))
        self.register_buffer("p_scale", torch.ones(()))
        self.register_buffer("s_mean", torch.zeros(state_dim))
        self.register_buffer("s_std", torch.ones(state_dim))
        self.register_buffer("a_mean", torch.zeros(horizon, action_dim))
        self.register_buffer("a_std", torch.ones(horizon, action_dim))

    def fit(self, points: np.ndarray, state: np.ndarray, actions: np.ndarray) -> None:
        """Dataset statistics from points (E, P, 3), state (E, 26), actions (E, K, 14)."""
        p = points.reshape(-1, 3).astype(np.float64)
        mean = p.mean(0)
        self.p_mean.copy_(_t(mean))
        self.p_scale.copy_(_t(max(float(np.sqrt(((p - mean) ** 2).sum(1).mean())), STD_FLOOR)))
        self.s_mean.copy_(_t(state.mean(0)))
        self.s_std.copy_(_t(np.maximum(state.std(0), STD_FLOOR)))
        self.a_mean.copy_(_t(actions.mean(0)))
        self.a_std.copy_(_t(np.maximum(actions.std(0), STD_FLOOR)))

    def encode(self, points: torch.Tensor, state: torch.Tensor,
               full_points: torch.Tensor | None = None) -> tuple[torch.Tensor, None]:
        x = (points - self.p_mean) / self.p_scale
        feat = self.point_head(self.point_mlp(x).max(dim=1).values)
        s = self.state_mlp((state - self.s_mean) / self.s_std)
        return torch.cat([feat, s], dim=-1), None

    def actions_in(self, actions: torch.Tensor, frame: None) -> torch.Tensor:
        """World actions (B, K, 14) -> normalised model space."""
        return (actions - self.a_mean) / self.a_std

    def actions_out(self, x: torch.Tensor, frame: None) -> torch.Tensor:
        """Model space (B, K, 14) -> world actions."""
        return x * self.a_std + self.a_mean
