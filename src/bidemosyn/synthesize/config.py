"""The settings of a synthesis run (light to import: the CLI builds its options from them)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import ConfigError

MAX_POINTS = 65536
"""Largest ``points`` (points per episode cloud): 65536 points of 6 float32 are 1.5 MiB per
episode, already 64 times the paper's 1024."""


@dataclass(frozen=True)
class SynthesisConfig:
    """Settings of a synthesis run.

    Attributes:
        lam: λ of Eq. 12.
        align: False for the ``--no-align`` ablation (demo keyposes unchanged).
        points: points per episode cloud (FPS).
        seed: seed of every random choice (perception RANSAC, FPS, planning).
        segmenter: perception backend, or None for the task spec's.
    """

    lam: float = field(default=1.0, metadata={"help": "λ of Eq. 12 (instance offsets), unitless, in [0, 2]."})
    align: bool = field(default=True, metadata={
        "help": "Align the demo to each capture; --no-align is the ablation that replays the demo unchanged."})
    points: int = field(default=1024, metadata={"help": f"Points per episode cloud, 16 to {MAX_POINTS}."})
    seed: int = field(default=0, metadata={"help": "Seed of every random choice."})
    segmenter: str | None = field(default=None, metadata={"help": "Perception backend (default: the task spec's)."})

    def __post_init__(self) -> None:
        from ..align.types import AlignParams  # the align package is heavy to import

        if not isinstance(self.lam, (int, float)) or isinstance(self.lam, bool) or not math.isfinite(self.lam):
            raise ConfigError(f"--lambda (SynthesisConfig.lam) must be a finite number, got {self.lam!r}", "lam")
        try:
            AlignParams(lam=self.lam)  # validates λ
        except ConfigError as exc:
            raise ConfigError(f"--lambda (SynthesisConfig.lam): {exc}", "lam") from None
        if not isinstance(self.points, int) or isinstance(self.points, bool) or not 16 <= self.points <= MAX_POINTS:
            raise ConfigError(f"--points (SynthesisConfig.points) must be an integer from 16 to {MAX_POINTS} "
                              f"points per episode cloud, got {self.points!r}", "points")
        if not isinstance(self.seed, int) or isinstance(self.seed, bool) or self.seed < 0:
            raise ConfigError(f"--seed (SynthesisConfig.seed) must be an integer >= 0, got {self.seed!r}", "seed")
        if self.segmenter is not None:
            from ..perception.segment import segmenter_names

            if self.segmenter not in segmenter_names():
                raise ConfigError(f"--segmenter (SynthesisConfig.segmenter): unknown segmenter {self.segmenter!r}; "
                                  f"valid names: {', '.join(segmenter_names())}", "segmenter")
