"""What alignment takes and produces at its boundary: an object's pose and box, and the
parameters of Eq. 12."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from ..errors import ConfigError


class ObjectPose(NamedTuple):
    """An object's estimated pose ``T_world_obj`` (4, 4) and box size ``(l, w, h)`` (3,)."""

    T_world_obj: np.ndarray
    size: np.ndarray


@dataclass(frozen=True)
class AlignParams:
    """``lam``: the λ of Eq. 12 (the paper uses 0.8-1.0); ``carry_compensation``: see module doc."""

    lam: float = 1.0
    carry_compensation: bool = True

    def __post_init__(self) -> None:
        if not 0.0 <= self.lam <= 2.0:
            raise ConfigError(f"AlignParams.lam: lambda must lie in [0, 2] (the paper uses 0.8-1.0), got {self.lam}", "lam")
