"""Which placements the station has collected: per object the accepted (cell, yaw) pairs
(a cell is crossed on the page once every yaw of it is collected), the rejected ones with
their stage and reason, and the next placement to suggest.

An object's yaws are offsets (degrees) from the demo's yaw: the twin task's orientations
(``twin capture``'s grid x orientation protocol) or ``--yaws``, and the demo's yaw alone
where none is given or the object's yaw is free (axially symmetric). The coverage is rebuilt
from the dataset's journal (``episodes.jsonl``, whose lines carry each capture's ``meta``:
the station writes every object's ``cell`` and ``yaw_deg`` there), so a resumed run keeps
its pairs.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple

from ..geometry import wrap_deg
from .zones import Zone

DEMO_YAW = (0.0,)
"""The yaw set of an object without one: the demo's yaw only (offset 0 degrees)."""


class Suggestion(NamedTuple):
    """Where to place the objects next: per object a cell of its zone and a yaw offset
    ``yaws_deg`` (degrees from the demo's yaw), one of that object's yaws."""

    cells: dict[str, int]
    yaws_deg: dict[str, float]


def yaw_index(yaws_deg: tuple[float, ...], yaw_dev_deg: float | None) -> int | None:
    """The index of the yaw of ``yaws_deg`` nearest an object's yaw deviation from the demo
    (degrees), or None when it lies more than half the smallest gap between two yaws of the
    set from every one of them (or is None). A one-yaw set takes every yaw."""
    if len(yaws_deg) == 1:
        return 0
    if yaw_dev_deg is None:
        return None
    gaps = [abs(wrap_deg(a - b)) for i, a in enumerate(yaws_deg) for b in yaws_deg[i + 1:]]
    dist = [abs(wrap_deg(yaw_dev_deg - y)) for y in yaws_deg]
    k = min(range(len(yaws_deg)), key=dist.__getitem__)
    return k if dist[k] <= min(gaps) / 2 + 1e-9 else None


@dataclass
class Coverage:
    """Per object: accepted (cell, yaw index) pairs, and rejected pairs with ``"stage: reason"``;
    ``yaws_deg``: per object its yaw offsets (degrees from the demo's; :data:`DEMO_YAW` when absent)."""

    zones: dict[str, Zone]
    yaws_deg: dict[str, tuple[float, ...]] = field(default_factory=dict)
    accepted: dict[str, set[tuple[int, int]]] = field(default_factory=dict)
    rejected: dict[str, dict[tuple[int, int], str]] = field(default_factory=dict)
    counts: dict[str, int] = field(default_factory=lambda: {"accepted": 0, "rejected": 0})

    def __post_init__(self) -> None:
        for n in self.zones:
            self.yaws_deg[n] = tuple(float(y) for y in self.yaws_deg.get(n) or DEMO_YAW)
            self.accepted.setdefault(n, set())
            self.rejected.setdefault(n, {})

    def add(self, record: Mapping[str, Any]) -> None:
        """Count one journal line; its ``meta.cell`` and ``meta.yaw_deg`` mark the pairs."""
        ok = bool(record.get("accepted"))
        self.counts["accepted" if ok else "rejected"] += 1
        for name, pair in record_pairs(record, self.zones, self.yaws_deg).items():
            if ok:
                self.accepted[name].add(pair)
                self.rejected[name].pop(pair, None)
            elif pair not in self.accepted[name]:
                self.rejected[name][pair] = f"{record.get('stage')}: {record.get('reason')}"

    def pairs(self, cells: Mapping[str, int | None], yaw_dev_deg: Mapping[str, float | None]) -> dict[str, tuple[int, int] | None]:
        """Per object its (cell, yaw index) pair, None outside its zone or off its yaws."""
        out: dict[str, tuple[int, int] | None] = {}
        for n, c in cells.items():
            k = yaw_index(self.yaws_deg.get(n, DEMO_YAW), yaw_dev_deg.get(n))
            out[n] = None if c is None or k is None else (c, k)
        return out

    def is_new(self, pairs: Mapping[str, tuple[int, int] | None]) -> bool:
        """True when every object sits in its zone at one of its yaws and at least one of
        them on a (cell, yaw) pair not accepted yet."""
        if not pairs or any(p is None for p in pairs.values()):
            return False
        return any(p not in self.accepted.get(n, set()) for n, p in pairs.items())

    def jobs(self) -> list[dict[str, tuple[int, int]]]:
        """Every placement to collect, in order: cell by cell (row-major), in each cell yaw by
        yaw; each object in that cell of its own zone at that yaw of its set (its last one
        where its set is shorter), as ``twin capture --cells all`` orders its scenes."""
        n_cells = min(z.cells for z in self.zones.values())
        n_yaws = max(len(self.yaws_deg[n]) for n in self.zones)
        return [{n: (c, min(k, len(self.yaws_deg[n]) - 1)) for n in self.zones}
                for c in range(n_cells) for k in range(n_yaws)]

    def suggest(self) -> Suggestion | None:
        """The first placement of :meth:`jobs` whose pairs no object has collected (else the
        first with one pair not collected yet), untried pairs before rejected ones. None
        when every pair is collected."""
        jobs = self.jobs()
        free = [j for j in jobs if all(p not in self.accepted[n] for n, p in j.items())]
        if not free:
            free = [j for j in jobs if any(p not in self.accepted[n] for n, p in j.items())]
        if not free:
            return None
        untried = [j for j in free if all(p not in self.rejected[n] for n, p in j.items())]
        job = (untried or free)[0]
        return Suggestion({n: c for n, (c, _) in job.items()}, {n: self.yaws_deg[n][k] for n, (_, k) in job.items()})

    def collected_cells(self, name: str) -> list[int]:
        """The cells of ``name`` collected at every one of its yaws."""
        n_yaws = len(self.yaws_deg[name])
        done: dict[int, int] = {}
        for c, _ in self.accepted[name]:
            done[c] = done.get(c, 0) + 1
        return sorted(c for c, k in done.items() if k == n_yaws)

    def to_json(self) -> dict[str, Any]:
        """``accepted``: per object the cells collected at every yaw; ``pairs``: the accepted
        ``[cell, yaw_deg]`` pairs; ``rejected``: per object ``{cell: "stage: reason"}`` of
        its rejected pairs in cells not collected; ``yaws_deg`` and the ``counts``."""
        rejected = {}
        for n, v in self.rejected.items():
            full = set(self.collected_cells(n))
            rejected[n] = {str(c): r for (c, _), r in sorted(v.items()) if c not in full}
        return {
            "accepted": {n: self.collected_cells(n) for n in self.zones},
            "pairs": {n: [[c, self.yaws_deg[n][k]] for c, k in sorted(v)] for n, v in self.accepted.items()},
            "rejected": rejected,
            "yaws_deg": {n: list(v) for n, v in self.yaws_deg.items()},
            "counts": dict(self.counts),
        }


def record_pairs(record: Mapping[str, Any], zones: Mapping[str, Zone],
                 yaws_deg: Mapping[str, tuple[float, ...]] | None = None) -> dict[str, tuple[int, int]]:
    """Object -> (cell, yaw index) of a journal line: ``meta.cell`` (an index shared by every
    object, or ``{object: index}``) and ``meta.yaw_deg`` (``{object: degrees from the demo's
    yaw}``; an object with one yaw needs none). Cells outside a zone's grid and yaws off the
    object's set are left out."""
    meta = record.get("meta") or {}
    cell = meta.get("cell")
    if cell is None:
        return {}
    per = cell if isinstance(cell, dict) else {n: cell for n in zones}
    yaws = meta.get("yaw_deg") if isinstance(meta.get("yaw_deg"), dict) else {}
    out = {}
    for name, c in per.items():
        if name in zones and isinstance(c, int) and not isinstance(c, bool) and 0 <= c < zones[name].cells:
            y = yaws.get(name)
            k = yaw_index((yaws_deg or {}).get(name, DEMO_YAW), float(y) if isinstance(y, (int, float)) else None)
            if k is not None:
                out[name] = (c, k)
    return out


def coverage_from_records(zones: dict[str, Zone], records: Iterable[Mapping[str, Any]],
                          yaws_deg: Mapping[str, tuple[float, ...]] | None = None) -> Coverage:
    """The coverage of a dataset's journal lines."""
    cov = Coverage(zones, dict(yaws_deg or {}))
    for r in records:
        cov.add(r)
    return cov
