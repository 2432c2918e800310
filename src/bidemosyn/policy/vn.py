"""Vector-neuron layers (Deng et al. 2021): features are lists of 3-D vectors.

A feature tensor has shape (B, C, 3, N): C vector channels per point. A linear map mixes
channels only (never the xyz axis), so ``f(x R^T) = f(x) R^T`` for every rotation R. The
non-linearity clips each vector against a learned direction (also a vector feature), so it
commutes with rotations too. No biases: with centred, spread-normalised inputs the whole
stack is SIM(3)-equivariant.
"""

from __future__ import annotations

import math

import torch
from torch import nn

EPS = 1e-6


class VNLinear(nn.Module):
    """(B, C_in, 3, ...) -> (B, C_out, 3, ...), channel mixing only."""

    def __init__(self, c_in: int, c_out: int):
        super().__init__()
        self.weight = nn.Parameter(torch.randn(c_out, c_in) / math.sqrt(c_in))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        B, C = x.shape[:2]
        y = self.weight @ x.reshape(B, C, -1)
        return y.reshape(B, -1, *x.shape[2:])


class VNLeakyReLU(nn.Module):
    """Keep each vector's component along a learned direction non-negative (leaky).

    The direction is one shared vector channel per layer (the cheap variant), predicted
    from the input by a :class:`VNLinear`.
    """

    def __init__(self, c_in: int, slope: float = 0.2):
        super().__init__()
        self.direction = VNLinear(c_in, 1)
        self.slope = slope

    def forward(self, q: torch.Tensor, x: torch.Tensor) -> torch.Tensor:
        d = self.direction(x)
        dot = (q * d).sum(dim=2, keepdim=True)
        dd = (d * d).sum(dim=2, keepdim=True) + EPS
        clipped = torch.where(dot < 0, q - (dot / dd) * d, q)
        return self.slope * q + (1 - self.slope) * clipped


def vn_norm(x: torch.Tensor) -> torch.Tensor:
    """Divide each point's vectors by their RMS length over channels (rotation-invariant scale)."""
    return x / (x.pow(2).sum(dim=2, keepdim=True).mean(dim=1, keepdim=True).sqrt() + EPS)


class VNBlock(nn.Module):
    """VNLinear, per-point length normalisation, VNLeakyReLU."""

    def __init__(self, c_in: int, c_out: int):
        super().__init__()
        self.linear = VNLinear(c_in, c_out)
        self.act = VNLeakyReLU(c_in)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.act(vn_norm(self.linear(x)), x)


def gram_schmidt(v1: torch.Tensor, v2: torch.Tensor) -> torch.Tensor:
    """Rotation (B, 3, 3) whose columns are the orthonormalised v1, v2 and their cross product."""
    e1 = v1 / (v1.norm(dim=-1, keepdim=True) + EPS)
    u2 = v2 - (e1 * v2).sum(-1, keepdim=True) * e1
    e2 = u2 / (u2.norm(dim=-1, keepdim=True) + EPS)
    return torch.stack([e1, e2, torch.cross(e1, e2, dim=-1)], dim=-1)
