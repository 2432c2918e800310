"""The coordinated noise covariance of Eq. 1 and the Mahalanobis loss of Eq. 3.

An action sequence of K keyposes is arranged arm-major as ``(2K, d)``: rows 0..K-1 are
the left arm's steps, rows K..2K-1 the right arm's, d = 7 action dimensions. The noise of
each action dimension is drawn with the ``(2K, 2K)`` covariance

    Sigma = [[S, rho * S_LR], [rho * S_LR^T, S]] + jitter * I,

where S = S_LR is a squared-exponential kernel over the keypose index (temporal smoothness
per arm, and the same smoothness across the arms), and rho in [0, 1] sets how strongly the
two arms' noise is coordinated. ``eps = L z`` with ``L = cholesky(Sigma)`` and z ~ N(0, I).
The loss weight is W = Sigma^-1, evaluated as ``|L^-1 r|^2`` (no explicit inverse).
"""

from __future__ import annotations

import numpy as np
from ..errors import ConfigError


def temporal_kernel(horizon: int, length_scale: float) -> np.ndarray:
    """(K, K) squared-exponential kernel exp(-(i - j)^2 / (2 l^2)) over keypose indices."""
    k = np.arange(horizon, dtype=float)
    return np.exp(-((k[:, None] - k[None, :]) ** 2) / (2.0 * length_scale**2))


def coordinated_covariance(horizon: int, rho: float, length_scale: float = 1.0, jitter: float = 0.05) -> np.ndarray:
    """Sigma (2K, 2K) of Eq. 1: per-arm blocks on the diagonal, ``rho * S_LR`` off it.

    Positive definite for every rho in [0, 1] because ``jitter > 0``.
    """
    if not 0.0 <= rho <= 1.0:
        raise ConfigError(f"rho must lie in [0, 1], got {rho}", "rho")
    S = temporal_kernel(horizon, length_scale)
    sigma = np.block([[S, rho * S], [rho * S.T, S]])
    return sigma + jitter * np.eye(2 * horizon)


def noise_factor(sigma: np.ndarray) -> np.ndarray:
    """Lower-triangular L (2K, 2K) with ``L @ L.T == sigma``."""
    return np.linalg.cholesky(sigma)


def to_arm_major(x):
    """(B, K, 2d) actions (left then right per row) -> (B, 2K, d) arm-major rows."""
    B, K, D = x.shape
    return x.reshape(B, K, 2, D // 2).transpose(1, 2).reshape(B, 2 * K, D // 2)


def from_arm_major(x):
    """Inverse of :func:`to_arm_major`: (B, 2K, d) -> (B, K, 2d)."""
    B, K2, d = x.shape
    return x.reshape(B, 2, K2 // 2, d).transpose(1, 2).reshape(B, K2 // 2, 2 * d)


def sample_noise(L, shape, generator=None):
    """Coordinated noise (B, K, 2d) = arm-major ``L @ z`` with z ~ N(0, I)."""
    import torch

    B, K, D = shape
    z = torch.randn((B, 2 * K, D // 2), generator=generator, device=L.device, dtype=L.dtype)
    return from_arm_major(L @ z)


def mahalanobis_loss(pred, target, L):
    """Mean over the batch of ``sum_d r_d^T Sigma^-1 r_d / (2K d)``, r = pred - target (B, K, 2d).

    Each of the d action dimensions contributes the squared Mahalanobis norm of its (2K,)
    residual over time and arms (Eq. 3), computed by a triangular solve against L.
    """
    import torch

    r = to_arm_major(pred - target)
    y = torch.linalg.solve_triangular(L, r, upper=False)
    return (y**2).sum(dim=(1, 2)).mean() / (r.shape[1] * r.shape[2])
