"""Bimanual conditional 1D UNet: per-arm early stages, fused deeper stages, FiLM conditioning.

Input and output are action sequences (B, K, 14) whose channels are left arm (7) then right
arm (7). The temporal axis is the K keyposes, padded to a multiple of 4 for the two
down-samplings. Early stage (``arm_channels`` per arm): every convolution is grouped with
``groups=2``, so left and right channels never mix; GroupNorm groups lie inside one arm.
Deeper stage and bottleneck (``fused_channels``): ordinary convolutions mix both arms. The
decoder mirrors this; skip connections of the per-arm stage are concatenated arm by arm so
the grouping holds. Every residual block is FiLM-conditioned (scale and bias per channel)
on the observation embedding plus the sinusoidal embedding of the diffusion step.
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import nn
from ..errors import ConfigError


class SinusoidalEmbedding(nn.Module):
    """Diffusion step t (B,) floating -> (B, dim) sin/cos features of the same dtype."""

    def __init__(self, dim: int):
        super().__init__()
        self.dim = dim

    def forward(self, t: torch.Tensor) -> torch.Tensor:
        half = self.dim // 2
        freqs = torch.exp(-math.log(10000.0) * torch.arange(half, device=t.device, dtype=t.dtype) / max(half - 1, 1))
        ang = t[:, None] * freqs[None]
        return torch.cat([ang.sin(), ang.cos()], dim=-1)


class ConvNormAct(nn.Sequential):
    def __init__(self, c_in: int, c_out: int, groups: int):
        super().__init__(
            nn.Conv1d(c_in, c_out, 3, padding=1, groups=groups),
            nn.GroupNorm(8 if c_out % 8 == 0 else groups, c_out),
            nn.Mish(),
        )


class FiLMResBlock(nn.Module):
    """Two convolutions with FiLM between them; ``groups=2`` keeps the arms separate."""

    def __init__(self, c_in: int, c_out: int, cond_dim: int, groups: int = 1):
        super().__init__()
        self.conv1 = ConvNormAct(c_in, c_out, groups)
        self.conv2 = ConvNormAct(c_out, c_out, groups)
        self.film = nn.Sequential(nn.Mish(), nn.Linear(cond_dim, 2 * c_out))
        self.skip = nn.Conv1d(c_in, c_out, 1, groups=groups) if c_in != c_out else nn.Identity()

    def forward(self, x: torch.Tensor, cond: torch.Tensor | None, film: torch.Tensor | None = None) -> torch.Tensor:
        """``film`` (B, 2 C_out), if given, replaces ``self.film(cond)`` (precomputed at inference)."""
        scale, bias = (self.film(cond) if film is None else film)[:, :, None].chunk(2, dim=1)
        h = self.conv1(x) * (1 + scale) + bias
        return self.conv2(h) + self.skip(x)


def _cat_per_arm(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Concatenate two (B, 2C, T) per-arm tensors as [a_L, b_L, a_R, b_R]."""
    aL, aR = a.chunk(2, dim=1)
    bL, bR = b.chunk(2, dim=1)
    return torch.cat([aL, bL, aR, bR], dim=1)


class BimanualUnet1D(nn.Module):
    """x_t (B, K, 14), t (B,), obs embedding (B, obs_dim) -> prediction (B, K, 14)."""

    def __init__(self, action_dim: int, obs_dim: int, arm_channels: int = 32, fused_channels: int = 128,
                 step_dim: int = 64):
        super().__init__()
        if action_dim % 2:
            raise ConfigError(f"action_dim must hold two arms (an even number), got {action_dim}", "action_dim")
        a, f = 2 * arm_channels, fused_channels
        self.step_emb = nn.Sequential(SinusoidalEmbedding(step_dim), nn.Linear(step_dim, 4 * step_dim), nn.Mish(),
                                      nn.Linear(4 * step_dim, step_dim))
        cond = obs_dim + step_dim
        self.enc_arm = FiLMResBlock(action_dim, a, cond, groups=2)
        self.down1 = nn.Conv1d(a, a, 3, stride=2, padding=1, groups=2)
        self.enc_fused = FiLMResBlock(a, f, cond)
        self.down2 = nn.Conv1d(f, f, 3, stride=2, padding=1)
        self.mid = nn.ModuleList([FiLMResBlock(f, f, cond), FiLMResBlock(f, f, cond)])
        self.up2 = nn.ConvTranspose1d(f, f, 4, stride=2, padding=1)
        self.dec_fused = FiLMResBlock(2 * f, a, cond)
        self.up1 = nn.ConvTranspose1d(a, a, 4, stride=2, padding=1, groups=2)
        self.dec_arm = FiLMResBlock(2 * a, a, cond, groups=2)
        self.head = nn.Conv1d(a, action_dim, 1, groups=2)

    def _blocks(self) -> list[FiLMResBlock]:
        return [self.enc_arm, self.enc_fused, *self.mid, self.dec_fused, self.dec_arm]

    def films(self, t: torch.Tensor, obs: torch.Tensor) -> list[torch.Tensor]:
        """FiLM parameters of every block, (B, 2 C) each, for steps t (B,) and embeddings obs (B, D)."""
        cond = torch.cat([obs, self.step_emb(t.to(obs.dtype))], dim=-1)
        return [b.film(cond) for b in self._blocks()]

    def forward(self, x: torch.Tensor, t: torch.Tensor | None, obs: torch.Tensor | None,
                films: list[torch.Tensor] | None = None) -> torch.Tensor:
        """Prediction (B, K, 14); ``films`` (from :meth:`films`) skips recomputing the conditioning."""
        K = x.shape[1]
        pad = (-K) % 4
        h = F.pad(x.transpose(1, 2), (0, pad), mode="replicate")  # (B, 14, T)
        f = self.films(t, obs) if films is None else films
        s1 = self.enc_arm(h, None, f[0])
        s2 = self.enc_fused(self.down1(s1), None, f[1])
        m = self.down2(s2)
        for block, fb in zip(self.mid, f[2:4]):
            m = block(m, None, fb)
        u = self.dec_fused(torch.cat([self.up2(m), s2], dim=1), None, f[4])
        u = self.dec_arm(_cat_per_arm(self.up1(u), s1), None, f[5])
        return self.head(u)[:, :, :K].transpose(1, 2)
