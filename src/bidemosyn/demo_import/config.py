"""``ImportConfig``: how a joint log becomes a stream (the options of ``bidemosyn demo import``).

Light on purpose (the CLI builds its options from it at start-up). The pause thresholds are
those of :class:`~bidemosyn.deconstruct.keyposes.PauseDetection`, which checks them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError
from .gripper import check_gripper_value

MIN_RATE = 10.0


@dataclass(frozen=True)
class ImportConfig:
    """How a joint log becomes a stream (the options of ``bidemosyn demo import``)."""

    rate: float = field(default=20.0, metadata={"help": f"Hz of the stream's common clock (at least {MIN_RATE:g})."})
    gripper_value: str = field(default="closure", metadata={
        "help": "What a left_gripper/right_gripper value means: closure (0 open..1 closed), opening "
                "(0 closed..1 open, normalised) or width (finger gap in metres). Finger joints are always "
                "normalised to an opening."})
    gripper_threshold: float | None = field(default=None, metadata={
        "help": "Closed above this closure, or below this opening (normalised) or width (metres)."})
    speed_threshold: float = field(default=0.01, metadata={
        "help": "A pause: both TCPs slower than this (m/s)."})
    angular_threshold: float = field(default=0.05, metadata={
        "help": "A pause: both TCPs turn slower than this (rad/s)."})
    min_pause: float = field(default=0.3, metadata={
        "help": "A pause lasts at least this long (s)."})

    def __post_init__(self) -> None:
        if not self.rate >= MIN_RATE:
            raise ConfigError(f"rate must be at least {MIN_RATE:g} Hz (the stream format), got {self.rate}", "rate")
        check_gripper_value(self.gripper_value)
        if self.gripper_threshold is not None and not np.isfinite(self.gripper_threshold):
            raise ConfigError(f"gripper_threshold must be finite, got {self.gripper_threshold}", "gripper_threshold")
