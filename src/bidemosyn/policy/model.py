"""The bimanual diffusion policy: encoder + BiManual UNet + coordinated-noise diffusion.

Training (Eq. 1 and 3): ``A_k = sqrt(ab_k) A_0 + sqrt(1 - ab_k) eps``, eps ~ N(0, Sigma),
and the UNet predicts A_0 from (A_k, E(o), k). We predict x0, not epsilon, because Eq. 3
states the loss on A_0 and because the Mahalanobis weight W = Sigma^-1 is then applied to
the error of the actions themselves: coordinated (same-sign, smooth) errors of the two arms
are cheap, uncoordinated ones are expensive. Inference: DDIM with ``inference_steps``.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from .config import PolicyConfig
from .dp3 import DP3Encoder
from .equibot import EquiBotEncoder
from .equibot_objects import ObjectEquiBotEncoder
from .noise import coordinated_covariance, mahalanobis_loss, noise_factor, sample_noise
from .schedule import cosine_alpha_bar, ddim_sample, ddim_timesteps
from .unet import BimanualUnet1D

STATE_DIM, ACTION_DIM = 26, 14


class BimanualDiffusionPolicy(nn.Module):
    """points (B, N, 3) world + state (B, 26) -> K bimanual actions (B, K, 14) world."""

    def __init__(self, cfg: PolicyConfig, horizon: int):
        super().__init__()
        self.cfg, self.horizon = cfg, horizon
        if cfg.policy == "dp3":
            enc_cls = DP3Encoder
        else:
            enc_cls = ObjectEquiBotEncoder if cfg.frame == "objects" else EquiBotEncoder
        self.encoder = enc_cls(cfg, horizon, STATE_DIM, ACTION_DIM)
        self.unet = BimanualUnet1D(ACTION_DIM, self.encoder.out_dim, cfg.arm_channels, cfg.fused_channels)
        sigma = coordinated_covariance(horizon, cfg.rho, cfg.length_scale, cfg.jitter)
        self.register_buffer("L", torch.as_tensor(noise_factor(sigma), dtype=torch.float32))
        self.register_buffer("alpha_bar", torch.as_tensor(cosine_alpha_bar(cfg.diffusion_steps), dtype=torch.float32))

    def fit_normalizer(self, points: np.ndarray, state: np.ndarray, actions: np.ndarray) -> None:
        """Dataset statistics (stored in the state dict, hence in every checkpoint)."""
        self.encoder.fit(points, state, actions)

    def loss(self, points: torch.Tensor, state: torch.Tensor, actions: torch.Tensor,
             generator: torch.Generator | None = None, full_points: torch.Tensor | None = None) -> torch.Tensor:
        """Mahalanobis x0 loss (Eq. 3) at a random noise level per sample.

        ``full_points`` (B, F, 3): the clouds ``points`` were subsampled from; the
        ``objects`` encoder takes its frame from them (the other encoders ignore them)."""
        cond, frame = self.encoder.encode(points, state, full_points)
        x0 = self.encoder.actions_in(actions, frame)
        B = x0.shape[0]
        t = torch.randint(0, self.cfg.diffusion_steps, (B,), generator=generator, device=x0.device)
        eps = sample_noise(self.L, x0.shape, generator)
        ab = self.alpha_bar[t][:, None, None]
        x_t = ab.sqrt() * x0 + (1 - ab).sqrt() * eps
        return mahalanobis_loss(self.unet(x_t, t, cond), x0, self.L)

    @torch.no_grad()
    def sample(self, points: torch.Tensor, state: torch.Tensor, generator: torch.Generator | None = None,
               full_points: torch.Tensor | None = None) -> torch.Tensor:
        """DDIM sampling of world-frame actions (B, K, 14) (``full_points`` as in :meth:`loss`)."""
        cond, frame = self.encoder.encode(points, state, full_points)
        B = points.shape[0]
        x_T = sample_noise(self.L, (B, self.horizon, ACTION_DIM), generator)
        ts = ddim_timesteps(self.cfg.diffusion_steps, self.cfg.inference_steps)
        # the FiLM conditioning of all DDIM steps in one batched pass
        S = len(ts)
        t_all = torch.as_tensor(ts, device=cond.device).repeat_interleave(B)
        films = [f.reshape(S, B, -1) for f in self.unet.films(t_all, cond.repeat(S, 1))]
        by_t = {int(t): [f[i] for f in films] for i, t in enumerate(ts)}
        x0 = ddim_sample(lambda x, t: self.unet(x, None, None, films=by_t[int(t[0])]), x_T, self.alpha_bar, ts)
        return self.encoder.actions_out(x0, frame)
