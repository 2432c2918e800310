"""EquiBot-style SIM(3)-equivariant observation encoder (appendix C).

1. Centre the object cloud at its centroid ``c`` and divide by its spread ``s`` (RMS
   distance to c): translation and scale drop out.
2. Per point, three vector features: the point, its offset to the mean of its k nearest
   neighbours and their cross product (a PointNet++-style local group), then
   ``encoder_layers`` vector-neuron blocks (``encoder_hidden`` channels), each fed the
   point features concatenated with their cloud-wide mean; mean pooling gives Z (B, C, 3).
3. Two equivariant vectors from Z, orthonormalised, give a canonical rotation R (B, 3, 3)
   with ``R(G x) = G R(x)``. The object-centric canonical frame is (R, c, s).
4. Everything the UNet sees is expressed in that frame, hence invariant: the features
   ``R^T Z``, the TCP position ``R^T (p - c) / s``, the TCP rotation columns ``R^T r``,
   gravity ``R^T g_world`` and the gripper opening; and the actions ``R^T dp / s`` and
   ``R^T w`` (axis-angle steps rotate as vectors). Predictions are mapped back with R, c, s,
   so they rotate, translate and scale with the input cloud.

Action normalisation: with a learnt rotation (``sim3``, ``gravity``) no mean can be
subtracted from vector parts, so they are divided by one RMS scale per keypose step, arm
and part, computed from |dp| / s and |w|, which do not depend on R; the gripper command is
standardised per step and arm. With ``frame="translation"`` (R = I) the canonical actions
(dp / s, w, gripper) are standardised per step and dimension, as DP3 does in the world.
``frame`` (PolicyConfig) picks R: learnt (``sim3``), yaw-only about world z (``gravity``)
or the identity (``translation``).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import torch
from torch import nn

from .config import PolicyConfig
from .dp3 import STD_FLOOR, _t
from .vn import EPS, VNBlock, VNLinear, gram_schmidt

NEIGHBOURS = 8


class Frame(NamedTuple):
    """Canonical object frame: centroid c (B, 3), spread s (B,), rotation R (B, 3, 3)."""

    c: torch.Tensor
    s: torch.Tensor
    R: torch.Tensor


def cloud_spread(points: np.ndarray) -> np.ndarray:
    """RMS distance to the centroid per cloud: points (E, P, 3) -> (E,)."""
    d = points - points.mean(axis=1, keepdims=True)
    return np.sqrt((d**2).sum(-1).mean(-1))


def _rot_in(R: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """R^T v for v (B, ..., 3)."""
    return torch.einsum("bij,b...i->b...j", R, v)


def _rot_out(R: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """R v for v (B, ..., 3)."""
    return torch.einsum("bij,b...j->b...i", R, v)


class EquiBotEncoder(nn.Module):
    """points (B, N, 3) world, state (B, 26) -> invariant embedding and canonical :class:`Frame`."""

    def __init__(self, cfg: PolicyConfig, horizon: int, state_dim: int = 26, action_dim: int = 14):
        super().__init__()
        h = cfg.encoder_hidden
        self.blocks = nn.ModuleList([VNBlock(3, h)] + [VNBlock(2 * h, h) for _ in range(cfg.encoder_layers - 1)])
        self.frame_head = VNLinear(h, 2)
        self.frame_mode = cfg.frame
        self.feat_head = nn.Sequential(nn.Linear(3 * h, cfg.obs_dim), nn.LayerNorm(cfg.obs_dim))
        self.state_mlp = nn.Sequential(nn.Linear(state_dim, cfg.state_embed), nn.ReLU(),
                                       nn.Linear(cfg.state_embed, cfg.state_embed))
        self.out_dim = cfg.obs_dim + cfg.state_embed
        self.register_buffer("p_scale", torch.ones(2))  # RMS |p - c| / s per arm
        self.register_buffer("c_mean", torch.zeros(horizon, action_dim))  # canonical-frame actions
        self.register_buffer("c_std", torch.ones(horizon, action_dim))

    def _load_from_state_dict(self, state_dict, prefix, *args, **kwargs):
        """Read checkpoints of the first layout (v_scale (K, 2, 2), g_mean, g_std (K, 2))."""
        if prefix + "v_scale" in state_dict and prefix + "c_std" not in state_dict:
            v, gm, gs = (state_dict.pop(prefix + k) for k in ("v_scale", "g_mean", "g_std"))
            K = v.shape[0]
            std = torch.cat([v[..., 0:1].expand(K, 2, 3), v[..., 1:2].expand(K, 2, 3), gs[..., None]], dim=-1)
            mean = torch.cat([torch.zeros(K, 2, 6, dtype=gm.dtype), gm[..., None]], dim=-1)
            state_dict[prefix + "c_std"], state_dict[prefix + "c_mean"] = std.reshape(K, 14), mean.reshape(K, 14)
        super()._load_from_state_dict(state_dict, prefix, *args, **kwargs)

    def fit(self, points: np.ndarray, state: np.ndarray, actions: np.ndarray) -> None:
        """Rotation-independent statistics from points (E, P, 3), state (E, 26), actions (E, K, 14)."""
        s = np.maximum(cloud_spread(points), STD_FLOOR)
        c = points.mean(axis=1)
        st = state.reshape(len(state), 2, 13)
        rel = np.linalg.norm(st[:, :, :3] - c[:, None], axis=-1) / s[:, None]
        self.p_scale.copy_(_t(np.maximum(np.sqrt((rel**2).mean(0) / 3), STD_FLOOR)))
        a = actions.reshape(*actions.shape[:2], 2, 7).astype(np.float64)
        canon = a.copy()
        canon[..., :3] /= s[:, None, None, None]  # R = I here; only the norms matter below
        mean = canon.mean(0)
        std = np.maximum(canon.std(0), STD_FLOOR)
        if self.frame_mode != "translation":
            # a learnt rotation: no mean for vector parts, one RMS scale per step, arm and part
            for sl in (slice(0, 3), slice(3, 6)):
                rms = np.sqrt((canon[..., sl] ** 2).sum(-1).mean(0) / 3)
                mean[..., sl] = 0.0
                std[..., sl] = np.maximum(rms, STD_FLOOR)[..., None]
        self.c_mean.copy_(_t(mean.reshape(actions.shape[1:])))
        self.c_std.copy_(_t(std.reshape(actions.shape[1:])))

    # -- point features -------------------------------------------------------------------
    def vector_features(self, points: torch.Tensor) -> tuple[torch.Tensor, Frame]:
        """Equivariant pooled features Z (B, C, 3) and the canonical frame."""
        c = points.mean(dim=1)
        x = points - c[:, None]
        s = x.pow(2).sum(-1).mean(-1).sqrt().clamp_min(EPS)
        x = x / s[:, None, None]
        k = min(NEIGHBOURS, x.shape[1])
        idx = torch.cdist(x, x).topk(k, dim=-1, largest=False).indices  # (B, N, k)
        nbr = torch.gather(x[:, None].expand(-1, x.shape[1], -1, -1), 2,
                           idx[..., None].expand(-1, -1, -1, 3)).mean(2)
        feats = torch.stack([x, nbr - x, torch.cross(x, nbr, dim=-1)], dim=1)  # (B, 3, N, 3)
        f = feats.transpose(2, 3)  # (B, 3, 3, N)
        f = self.blocks[0](f)
        for block in self.blocks[1:]:
            f = block(torch.cat([f, f.mean(dim=-1, keepdim=True).expand_as(f)], dim=1))
        Z = f.mean(dim=-1)  # (B, C, 3)
        return Z, Frame(c, s, self._rotation(self.frame_head(Z)))

    def _rotation(self, v: torch.Tensor) -> torch.Tensor:
        """Canonical rotation (B, 3, 3) from two equivariant vectors v (B, 2, 3)."""
        if self.frame_mode == "sim3":
            return gram_schmidt(v[:, 0], v[:, 1])
        B = v.shape[0]
        if self.frame_mode == "translation":
            return torch.eye(3, dtype=v.dtype, device=v.device).expand(B, 3, 3)
        up = torch.zeros_like(v[:, 0])
        up[:, 2] = 1.0  # gravity frame: e3 = world z (up), e1 = the horizontal part of v1
        h = v[:, 0] - (v[:, 0] * up).sum(-1, keepdim=True) * up
        e1 = h / (h.norm(dim=-1, keepdim=True) + EPS)
        return torch.stack([e1, torch.cross(up, e1, dim=-1), up], dim=-1)

    def canonical_state(self, state: torch.Tensor, fr: Frame) -> torch.Tensor:
        """World state (B, 26) -> canonical-frame state (B, 26) (invariant under SIM(3))."""
        st = state.reshape(-1, 2, 13)
        p = _rot_in(fr.R, st[..., :3] - fr.c[:, None]) / fr.s[:, None, None] / self.p_scale[:, None]
        c0, c1 = st[..., 3:6], st[..., 6:9]
        c2 = torch.cross(c0, c1, dim=-1)
        g_tcp = st[..., 9:12]
        g_world = g_tcp[..., :1] * c0 + g_tcp[..., 1:2] * c1 + g_tcp[..., 2:3] * c2
        parts = [p, _rot_in(fr.R, c0), _rot_in(fr.R, c1), _rot_in(fr.R, g_world), st[..., 12:13]]
        return torch.cat(parts, dim=-1).reshape(-1, 26)

    def encode(self, points: torch.Tensor, state: torch.Tensor,
               full_points: torch.Tensor | None = None) -> tuple[torch.Tensor, Frame]:
        Z, fr = self.vector_features(points)
        feat = self.feat_head(_rot_in(fr.R, Z).flatten(1))
        return torch.cat([feat, self.state_mlp(self.canonical_state(state, fr))], dim=-1), fr

    # -- actions --------------------------------------------------------------------------
    def actions_in(self, actions: torch.Tensor, fr: Frame) -> torch.Tensor:
        """World actions (B, K, 14) -> normalised canonical-frame model space."""
        a = actions.reshape(*actions.shape[:2], 2, 7)
        dp = _rot_in(fr.R, a[..., :3]) / fr.s[:, None, None, None]
        canon = torch.cat([dp, _rot_in(fr.R, a[..., 3:6]), a[..., 6:7]], dim=-1).reshape(actions.shape)
        return (canon - self.c_mean) / self.c_std

    def actions_out(self, x: torch.Tensor, fr: Frame) -> torch.Tensor:
        """Model space (B, K, 14) -> world actions."""
        a = (x * self.c_std + self.c_mean).reshape(*x.shape[:2], 2, 7)
        dp = _rot_out(fr.R, a[..., :3]) * fr.s[:, None, None, None]
        return torch.cat([dp, _rot_out(fr.R, a[..., 3:6]), a[..., 6:7]], dim=-1).reshape(x.shape)
