"""Cosine noise schedule (Nichol & Dhariwal 2021) and the deterministic DDIM sampler.

The network predicts the clean sequence x0 (Eq. 3 compares its output with A_0), so the
DDIM update recovers the noise from the prediction: ``eps = (x_t - sqrt(ab_t) x0) /
sqrt(1 - ab_t)`` and steps to ``x_s = sqrt(ab_s) x0 + sqrt(1 - ab_s) eps`` (eta = 0). The
recovered eps is the coordinated noise of Eq. 1, so its structure is kept along the way.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from ..errors import ConfigError


def cosine_alpha_bar(steps: int, s: float = 0.008, max_beta: float = 0.999) -> np.ndarray:
    """Cumulative signal level alpha_bar_t (steps,), t = 0..steps-1, from clipped betas."""
    f = lambda t: np.cos((t / steps + s) / (1 + s) * np.pi / 2) ** 2  # noqa: E731
    t = np.arange(steps + 1, dtype=float)
    betas = np.minimum(1.0 - f(t[1:]) / f(t[:-1]), max_beta)
    return np.cumprod(1.0 - betas)


def ddim_timesteps(train_steps: int, inference_steps: int) -> np.ndarray:
    """Descending, distinct timesteps from train_steps - 1 down to 0 (inference_steps,)."""
    ts = np.round(np.linspace(train_steps - 1, 0, inference_steps)).astype(int)
    if len(np.unique(ts)) != inference_steps:
        raise ConfigError(f"inference steps: {inference_steps} DDIM steps do not fit in {train_steps} training steps; "
                          f"expected at most {train_steps} distinct steps", "inference_steps")
    return ts


def ddim_sample(
    denoise: Callable, x_T, alpha_bar, timesteps: np.ndarray, clip: float | None = 6.0
):
    """Run DDIM from x_T (B, K, D); ``denoise(x_t, t (B,) long) -> x0`` prediction.

    Returns the final x0 prediction (B, K, D), clipped to [-clip, clip] in model space.
    """
    import torch

    x = x_T
    B = x.shape[0]
    x0 = x
    for i, t in enumerate(timesteps):
        tt = torch.full((B,), int(t), dtype=torch.long, device=x.device)
        x0 = denoise(x, tt)
        if clip is not None:
            x0 = x0.clamp(-clip, clip)
        if i + 1 == len(timesteps):
            break
        ab_t, ab_s = alpha_bar[int(t)], alpha_bar[int(timesteps[i + 1])]
        eps = (x - ab_t.sqrt() * x0) / (1.0 - ab_t).sqrt()
        x = ab_s.sqrt() * x0 + (1.0 - ab_s).sqrt() * eps
    return x0
