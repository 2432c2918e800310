"""``JointLog``: named joint (or gripper) channels sampled on one clock, and resampling.

Every reader of :mod:`bidemosyn.demo_import` returns a list of these; a log whose messages
carry different joint sets (two arm drivers publishing on one topic) gives one per set.
A channel named ``left_gripper`` or ``right_gripper`` is that arm's gripper value; any other
channel is a joint by name (an arm joint or a finger joint of the workcell).
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..errors import InputError

HOLD_TOLERANCE = 1e-6
"""Seconds: a sample stamped this much after a query time still counts as already there."""


class JointLog(NamedTuple):
    """Channels sampled together.

    Attributes:
        t: (N,) seconds, strictly increasing (any origin shared by the logs of one source).
        names: (J,) channel names.
        positions: (N, J) values (rad or m for joints; the raw gripper value otherwise).
        path: the source file, for error messages.
        topic: the topic or column the channels came from ("" when the file has one table).
    """

    t: np.ndarray
    names: tuple[str, ...]
    positions: np.ndarray
    path: Path
    topic: str = ""

    @property
    def where(self) -> str:
        """``"topic '/joint_states'"``, or ``"the table"`` for a file without topics."""
        return f"topic '{self.topic}'" if self.topic else "the table"

    def column(self, name: str) -> np.ndarray:
        return self.positions[:, self.names.index(name)]


def make_log(t: np.ndarray, names: tuple[str, ...], positions: np.ndarray, path: Path, topic: str = "") -> JointLog:
    """A checked :class:`JointLog`: samples sorted by time, repeated stamps dropped (the last
    one kept), every value finite, names unique; an :class:`InputError` naming the file and
    topic otherwise."""
    t = np.asarray(t, float)
    positions = np.asarray(positions, float).reshape(len(t), len(names))
    where = f"topic '{topic}'" if topic else "the table"
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise InputError(f"{where} names the channel(s) {', '.join(dup)} twice", path)
    if len(t) == 0:
        raise InputError(f"{where} has no samples", path)
    bad = ~np.isfinite(positions).all(axis=1) | ~np.isfinite(t)
    if bad.any():
        raise InputError(f"{where} has a NaN or infinite value at sample {int(np.flatnonzero(bad)[0])}", path)
    order = np.argsort(t, kind="stable")
    t, positions = t[order], positions[order]
    keep = np.r_[np.diff(t) > 0, True]  # of equal stamps keep the last
    return JointLog(t[keep], tuple(names), positions[keep], Path(path), topic)


def rename(log: JointLog, mapping: dict[str, str]) -> JointLog:
    """The log with channels renamed by ``mapping`` (source name -> new name)."""
    return log._replace(names=tuple(mapping.get(n, n) for n in log.names))


def interpolate(log: JointLog, name: str, t: np.ndarray) -> np.ndarray:
    """Channel ``name`` linearly interpolated at times ``t`` (held at the ends)."""
    return np.interp(t, log.t, log.column(name))


def hold(log: JointLog, name: str, t: np.ndarray) -> np.ndarray:
    """Channel ``name`` at times ``t`` by zero-order hold: the latest sample at or before each
    time (the first sample before the log starts), as a command topic published on change means."""
    i = np.searchsorted(log.t, np.asarray(t, float) + HOLD_TOLERANCE, side="right") - 1
    return log.column(name)[np.clip(i, 0, len(log.t) - 1)]


def find_channel(logs: list[JointLog], name: str) -> JointLog | None:
    """The log that carries channel ``name`` (the one with the most samples when several do)."""
    having = [log for log in logs if name in log.names]
    return max(having, key=lambda log: len(log.t)) if having else None
