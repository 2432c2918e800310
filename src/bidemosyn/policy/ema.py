"""Exponential moving average of the weights, the copy used for inference."""

from __future__ import annotations

import copy

import torch
from torch import nn


class EMA:
    """Shadow copy of ``model`` updated as ``w_ema = d w_ema + (1 - d) w`` after each step.

    The decay warms up as ``min(max_decay, (1 + step) / (10 + step))`` so early weights do
    not dominate a short run. Buffers (normalisation statistics) are copied as they are.
    """

    def __init__(self, model: nn.Module, max_decay: float = 0.995):
        self.model = copy.deepcopy(model).eval()
        for p in self.model.parameters():
            p.requires_grad_(False)
        self.max_decay = max_decay

    def decay(self, step: int) -> float:
        return min(self.max_decay, (1.0 + step) / (10.0 + step))

    @torch.no_grad()
    def update(self, model: nn.Module, step: int) -> None:
        d = self.decay(step)
        for e, p in zip(self.model.parameters(), model.parameters()):
            e.mul_(d).add_(p.detach(), alpha=1.0 - d)
        for e, b in zip(self.model.buffers(), model.buffers()):
            e.copy_(b)
