"""Point subsampling shared by training and inference."""

from __future__ import annotations

import torch


def subsample(points: torch.Tensor, n: int, generator: torch.Generator | None = None) -> torch.Tensor:
    """n random points of each cloud: (B, P, C) -> (B, n, C).

    Without replacement when P >= n, with replacement otherwise.
    """
    B, P, C = points.shape
    if P >= n:
        idx = torch.rand((B, P), generator=generator, device=points.device).argsort(dim=1)[:, :n]
    else:
        idx = torch.randint(0, P, (B, n), generator=generator, device=points.device)
    return torch.gather(points, 1, idx[..., None].expand(-1, -1, C))
