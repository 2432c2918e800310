"""A gripper signal -> the binary command of the stream (0 open, 1 closed).

An arm's gripper is read from the channel ``{arm}_gripper`` when a log has it, else from the
workcell's finger joints (``gripper_joints``). What a ``{arm}_gripper`` value means is
``gripper_value``:

- ``closure`` (default): 0 open .. 1 closed, as the demo format; closed above the threshold (0.5).
- ``opening``: 0 closed .. 1 open (normalised); closed below the threshold (0.5).
- ``width``: the finger gap in metres; closed below the threshold (default half the
  workcell's ``gripper_max_opening``).

Finger joints are normalised by the model's open and closed finger positions to an opening
(0 closed .. 1 open) and closed below the threshold (0.5) whatever ``gripper_value`` says.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError

GRIPPER_VALUES = ("closure", "opening", "width")


def check_gripper_value(kind: str) -> str:
    if kind not in GRIPPER_VALUES:
        raise ConfigError(f"gripper_value must be one of {', '.join(GRIPPER_VALUES)}, got {kind!r}", "gripper_value")
    return kind


def default_threshold(kind: str, max_opening: float) -> float:
    """The threshold used when none is given: 0.5 normalised, or half the maximum width (m)."""
    return 0.5 * max_opening if check_gripper_value(kind) == "width" else 0.5


def command_from_value(values: np.ndarray, kind: str, threshold: float) -> np.ndarray:
    """(N,) int commands from (N,) ``{arm}_gripper`` values of kind ``kind``."""
    values = np.asarray(values, float)
    if check_gripper_value(kind) == "closure":
        return (values > threshold).astype(int)
    return (values < threshold).astype(int)


def opening_from_fingers(q: np.ndarray, q_open: np.ndarray, q_closed: np.ndarray) -> np.ndarray:
    """(N,) mean normalised opening (0 closed .. 1 open) of (N, k) finger joint positions."""
    span = np.where(np.abs(q_open - q_closed) > 1e-12, q_open - q_closed, 1.0)
    return np.mean((np.asarray(q, float) - q_closed) / span, axis=1)
