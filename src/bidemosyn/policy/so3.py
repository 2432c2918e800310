"""Batched rotations as unit quaternions (w, x, y, z) in torch, for composing the axis-angle
steps of an action sequence: ``cumulative`` turns per-step world-frame steps w_k (applied
as ``R_k = exp(w_k) R_{k-1}``, as :func:`bidemosyn.dataset.features.integrate_actions` does) into
the rotation from the start, and ``steps`` undoes it. Both are exact at every angle (no
matrix logarithm, so no trouble near pi).
"""

from __future__ import annotations

import torch

EPS = 1e-12


def aa_to_quat(v: torch.Tensor) -> torch.Tensor:
    """Axis-angle (..., 3) -> unit quaternion (..., 4)."""
    theta = v.norm(dim=-1, keepdim=True)
    half = 0.5 * theta
    # sin(theta/2)/theta, with its limit 1/2 at theta -> 0
    k = torch.where(theta > 1e-8, torch.sin(half) / theta.clamp_min(EPS), 0.5 - theta**2 / 48.0)
    return torch.cat([torch.cos(half), k * v], dim=-1)


def quat_to_aa(q: torch.Tensor) -> torch.Tensor:
    """Unit quaternion (..., 4) -> axis-angle (..., 3), angle in [0, pi]."""
    q = torch.where(q[..., :1] < 0, -q, q)
    w, xyz = q[..., :1], q[..., 1:]
    s = xyz.norm(dim=-1, keepdim=True)
    angle = 2.0 * torch.atan2(s, w)
    k = torch.where(s > 1e-8, angle / s.clamp_min(EPS), 2.0 / w.clamp_min(EPS))
    return k * xyz


def quat_mul(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Hamilton product a * b of quaternions (..., 4)."""
    aw, ax, ay, az = a.unbind(-1)
    bw, bx, by, bz = b.unbind(-1)
    return torch.stack([aw * bw - ax * bx - ay * by - az * bz,
                        aw * bx + ax * bw + ay * bz - az * by,
                        aw * by - ax * bz + ay * bw + az * bx,
                        aw * bz + ax * by - ay * bx + az * bw], dim=-1)


def quat_conj(q: torch.Tensor) -> torch.Tensor:
    return torch.cat([q[..., :1], -q[..., 1:]], dim=-1)


def cumulative(w: torch.Tensor, dim: int = 1) -> torch.Tensor:
    """Per-step axis-angle steps w (..., K, ..., 3) along ``dim`` -> axis-angle of the
    rotation from the start after each step, D_k = exp(w_k) ... exp(w_0)."""
    q = aa_to_quat(w)
    out, acc = [], None
    for qk in q.unbind(dim):
        acc = qk if acc is None else quat_mul(qk, acc)
        out.append(acc)
    return quat_to_aa(torch.stack(out, dim=dim))


def steps(r: torch.Tensor, dim: int = 1) -> torch.Tensor:
    """Inverse of :func:`cumulative`: w_k = log(D_k D_{k-1}^T), D_{-1} = I."""
    q = aa_to_quat(r)
    ident = torch.zeros_like(q.narrow(dim, 0, 1))
    ident[..., 0] = 1.0
    prev = torch.cat([ident, q.narrow(dim, 0, q.shape[dim] - 1)], dim=dim)
    return quat_to_aa(quat_mul(q, quat_conj(prev)))
