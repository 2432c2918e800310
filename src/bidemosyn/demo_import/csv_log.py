"""Read a joint log from a CSV file (the ``csv`` module).

The header row is ``t`` followed by channel names: the workcell's arm joints, optionally its
finger joints, and ``left_gripper`` / ``right_gripper``. Each further row is one sample: ``t``
in seconds, joints in rad (m for slide joints), gripper values as ``--gripper-value`` says.
Blank lines and lines starting with ``#`` are skipped.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ..errors import InputError
from .joint_log import JointLog, make_log

TIME_COLUMNS = ("t", "time", "timestamp")


def read_csv_log(path: str | Path) -> list[JointLog]:
    """The CSV file as one log."""
    path = Path(path)
    if not path.is_file():
        raise InputError("CSV file not found", path)
    with path.open(newline="") as f:
        rows = [(i, r) for i, r in enumerate(csv.reader(f), start=1) if r and not r[0].lstrip().startswith("#")]
    if not rows:
        raise InputError("empty CSV file; expected a header row 't, joint names..., left_gripper, right_gripper'", path)
    line, header = rows[0]
    header = [h.strip() for h in header]
    if header[0] not in TIME_COLUMNS:
        raise InputError(f"the first column must be the time 't' (seconds), got {header[0]!r}", path, "header")
    if len(rows) < 2:
        raise InputError("the CSV file has a header but no samples", path)
    values = np.empty((len(rows) - 1, len(header)))
    for k, (line, row) in enumerate(rows[1:]):
        if len(row) != len(header):
            raise InputError(f"line {line}: {len(row)} values, expected {len(header)} (one per header column)", path)
        try:
            values[k] = [float(v) for v in row]
        except ValueError as exc:
            raise InputError(f"line {line}: {exc}", path) from None
    return [make_log(values[:, 0], tuple(header[1:]), values[:, 1:], path)]
