"""The settings of a synthesis run (light to import: the CLI builds its options from them)."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import ConfigError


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

    lam: float = field(default=1.0, metadata={"help": "λ of Eq. 12 (instance offsets)."})
    align: bool = field(default=True, metadata={
        "help": "Align the demo to each capture; --no-align is the ablation that replays the demo unchanged."})
    points: int = field(default=1024, metadata={"help": "Points per episode cloud."})
    seed: int = field(default=0, metadata={"help": "Seed of every random choice."})
    segmenter: str | None = field(default=None, metadata={"help": "Perception backend (default: the task spec's)."})

    def __post_init__(self) -> None:
        from ..align.types import AlignParams  # the align package is heavy to import

        AlignParams(lam=self.lam)  # validates λ
        if self.points < 16:
            raise ConfigError(f"SynthesisConfig.points must be at least 16, got {self.points}", "points")
