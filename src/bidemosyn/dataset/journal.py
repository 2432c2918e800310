"""``episodes.jsonl``: one line per capture, appended only once the capture is complete.

Each line is (keys of the public contract, docs/formats.md)::

    {"capture": str, "accepted": bool, "stage": str|null, "reason": str|null,
     "objects": {name: {"pose": [...], "T_demo_capture": 4x4}}, "timing_ms": {stage: ms},
     "detail": str, "meta": {...}}

``detail`` and ``meta`` extend the contract, and an accepted line adds ``shape``, ``sha256``
(of its shard file), ``digest`` and ``dense_digest`` (:mod:`~bidemosyn.dataset.checksum`). A line is written with one ``write`` call, then
flushed and fsync'd, so a kill leaves at most one partial *last* line; :func:`read_journal`
drops it and reports where the valid part ends.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, NamedTuple

from ..errors import InputError

JOURNAL_NAME = "episodes.jsonl"
LINE_KEYS = ("capture", "accepted", "stage", "reason", "objects", "timing_ms")


class JournalContents(NamedTuple):
    """Complete lines of a journal and the byte length they span (a torn tail is excluded)."""

    records: list[dict[str, Any]]
    valid_bytes: int


def make_record(
    capture: str,
    accepted: bool,
    stage: str | None,
    reason: str | None,
    objects: dict[str, Any],
    timing_ms: dict[str, float],
    detail: str = "",
    meta: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """One ``episodes.jsonl`` line (JSON-able values only)."""
    return {
        "capture": capture,
        "accepted": bool(accepted),
        "stage": stage,
        "reason": reason,
        "objects": to_jsonable(objects),
        "timing_ms": {str(k): float(v) for k, v in timing_ms.items()},
        "detail": str(detail),
        "meta": to_jsonable(meta or {}),
    }


def read_journal(path: Path) -> JournalContents:
    """Parse ``episodes.jsonl``; an incomplete last line (a kill mid-write) is ignored."""
    if not path.exists():
        return JournalContents([], 0)
    data = path.read_bytes()
    records, pos = [], 0
    while pos < len(data):
        end = data.find(b"\n", pos)
        if end < 0:  # torn tail: no newline yet
            break
        line = data[pos:end]
        try:
            rec = json.loads(line)
            if not isinstance(rec, dict) or any(k not in rec for k in LINE_KEYS):
                raise ValueError(f"expected an object with keys {list(LINE_KEYS)}")
        except ValueError as exc:
            if end + 1 >= len(data):  # a bad final line is a torn write as well
                break
            raise InputError(f"corrupt line {len(records) + 1} ({exc})", path) from None
        records.append(rec)
        pos = end + 1
    return JournalContents(records, pos)


class Journal:
    """Append-only writer of ``episodes.jsonl`` (durable appends when ``durable``)."""

    def __init__(self, path: Path, durable: bool = True):
        self.path, self.durable = path, durable
        self._f = open(path, "ab")

    def append(self, record: dict[str, Any]) -> None:
        self._f.write((json.dumps(record, sort_keys=True) + "\n").encode())
        self._f.flush()
        if self.durable:
            os.fsync(self._f.fileno())

    @property
    def closed(self) -> bool:
        return self._f.closed

    def close(self) -> None:
        if not self._f.closed:
            self._f.close()


def rewrite_journal(path: Path, records: list[dict[str, Any]]) -> None:
    """Replace the journal atomically with ``records`` (used by resume to drop bad lines)."""
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "wb") as f:
        for rec in records:
            f.write((json.dumps(rec, sort_keys=True) + "\n").encode())
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def to_jsonable(value: Any) -> Any:
    """Nested dicts/lists/numpy values -> plain JSON types."""
    t = type(value)
    if t is float:
        return None if value != value else value
    if t is int or t is str or t is bool or value is None:
        return value
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if hasattr(value, "tolist"):
        return to_jsonable(value.tolist())
    if isinstance(value, float) and value != value:
        return None
    return value
