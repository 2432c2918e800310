"""Which cells the station has collected: accepted cells (crossed on the page), rejected
ones with their stage and reason, and the next placement to suggest.

The coverage is rebuilt from the dataset's journal (``episodes.jsonl``, whose lines carry
each capture's ``meta``: the station writes every object's ``cell`` there), so a resumed
run keeps its cells.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple

from .zones import Zone


class Suggestion(NamedTuple):
    """Where to place the objects next: one cell per object, each at ``yaw_deg`` (degrees)
    from the demo's yaw."""

    cells: dict[str, int]
    yaw_deg: float


@dataclass
class Coverage:
    """Per object: accepted cells, and rejected cells with ``"stage: reason"``."""

    zones: dict[str, Zone]
    accepted: dict[str, set[int]] = field(default_factory=dict)
    rejected: dict[str, dict[int, str]] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=lambda: {"accepted": 0, "rejected": 0})

    def __post_init__(self) -> None:
        for n in self.zones:
            self.accepted.setdefault(n, set())
            self.rejected.setdefault(n, {})

    def add(self, record: Mapping[str, Any]) -> None:
        """Count one journal line; its ``meta.cell`` (an index, or one per object) marks the cells."""
        ok = bool(record.get("accepted"))
        self.counts["accepted" if ok else "rejected"] += 1
        for name, cell in record_cells(record, self.zones).items():
            if ok:
                self.accepted[name].add(cell)
                self.rejected[name].pop(cell, None)
            elif cell not in self.accepted[name]:
                self.rejected[name][cell] = f"{record.get('stage')}: {record.get('reason')}"

    def is_new(self, cells: Mapping[str, int | None]) -> bool:
        """True when every object sits in its zone and at least one of them in a cell not accepted yet."""
        if not cells or any(c is None for c in cells.values()):
            return False
        return any(c not in self.accepted.get(n, set()) for n, c in cells.items())

    def suggest(self) -> Suggestion | None:
        """The first cell index (row-major) that no object has collected, untried cells before
        rejected ones; every object in that cell of its own zone, at the demo's yaw. None
        when every cell is collected."""
        n = min(z.cells for z in self.zones.values())
        free = [c for c in range(n) if all(c not in self.accepted[name] for name in self.zones)]
        if not free:
            free = [c for c in range(n) if any(c not in self.accepted[name] for name in self.zones)]
        if not free:
            return None
        untried = [c for c in free if all(c not in self.rejected[name] for name in self.zones)]
        cell = (untried or free)[0]
        return Suggestion({name: cell for name in self.zones}, 0.0)

    def to_json(self) -> dict[str, Any]:
        return {
            "accepted": {n: sorted(v) for n, v in self.accepted.items()},
            "rejected": {n: {str(c): r for c, r in sorted(v.items())} for n, v in self.rejected.items()},
            "counts": dict(self.counts),
        }


def record_cells(record: Mapping[str, Any], zones: Mapping[str, Zone]) -> dict[str, int]:
    """Object -> cell of a journal line's ``meta.cell`` (an index shared by every object, or
    ``{object: index}``); cells outside a zone's grid are left out."""
    cell = (record.get("meta") or {}).get("cell")
    if cell is None:
        return {}
    per = cell if isinstance(cell, dict) else {n: cell for n in zones}
    out = {}
    for name, c in per.items():
        if name in zones and isinstance(c, int) and not isinstance(c, bool) and 0 <= c < zones[name].cells:
            out[name] = c
    return out


def coverage_from_records(zones: dict[str, Zone], records: Iterable[Mapping[str, Any]]) -> Coverage:
    """The coverage of a dataset's journal lines."""
    cov = Coverage(zones)
    for r in records:
        cov.add(r)
    return cov
