"""``report.json``: what a synthesis run produced, built from ``episodes.jsonl``.

Contract keys (docs/formats.md)::

    {"captures": int, "accepted": int, "rejected": {stage: {reason: count}},
     "wall_s": float, "timing_ms": {stage: {"median": ms, "p95": ms}}}

Extra keys: ``accept_rate``, ``formats`` (relative paths), ``figures``, ``task`` and whatever
the caller passes in ``report_extra``.
"""

from __future__ import annotations

import json
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

REPORT_NAME = "report.json"
REPORT_KEYS = ("captures", "accepted", "rejected", "wall_s", "timing_ms")


class Report(NamedTuple):
    """The dataset's report (the content of ``report.json``, plus where it lies)."""

    captures: int
    accepted: int
    rejected: dict[str, dict[str, int]]
    wall_s: float
    timing_ms: dict[str, dict[str, float]]
    path: Path
    extra: dict[str, Any]

    def to_json(self) -> dict[str, Any]:
        core = {k: getattr(self, k) for k in REPORT_KEYS}
        return {**self.extra, **core}


def rejection_counts(records: list[dict[str, Any]]) -> dict[str, dict[str, int]]:
    """``{stage: {reason: count}}`` over the rejected lines, sorted for stable output."""
    counts: dict[str, Counter] = defaultdict(Counter)
    for rec in records:
        if not rec["accepted"]:
            counts[str(rec["stage"])][str(rec["reason"])] += 1
    return {s: dict(sorted(c.items())) for s, c in sorted(counts.items())}


def timing_summary(records: list[dict[str, Any]]) -> dict[str, dict[str, float]]:
    """Per-stage median and 95th percentile (ms) over every line that timed that stage."""
    per: dict[str, list[float]] = defaultdict(list)
    for rec in records:
        for stage, ms in (rec.get("timing_ms") or {}).items():
            if isinstance(ms, (int, float)) and np.isfinite(ms):
                per[stage].append(float(ms))
    return {
        s: {"median": float(np.median(v)), "p95": float(np.percentile(v, 95))} for s, v in sorted(per.items())
    }


def build_report(
    records: list[dict[str, Any]], wall_s: float, path: Path, extra: dict[str, Any] | None = None
) -> Report:
    """Summarise journal ``records``; ``extra`` may override ``wall_s`` (e.g. the whole command)."""
    extra = dict(extra or {})
    wall = float(extra.pop("wall_s", wall_s))
    n, acc = len(records), sum(1 for r in records if r["accepted"])
    extra.setdefault("accept_rate", acc / n if n else 0.0)
    for k in REPORT_KEYS:
        extra.pop(k, None)
    return Report(n, acc, rejection_counts(records), wall, timing_summary(records), path, extra)


def write_report(report: Report) -> None:
    tmp = report.path.with_name(f".{report.path.name}.tmp")
    tmp.write_text(json.dumps(report.to_json(), indent=1, sort_keys=False))
    tmp.replace(report.path)


def rejection_markdown(rejected: dict[str, dict[str, int]], total: int) -> str:
    """A markdown table of the rejections: stage, reason, count, share of all captures."""
    lines = ["| stage | reason | count | share |", "|---|---|---:|---:|"]
    rows = [(s, r, c) for s, rs in rejected.items() for r, c in rs.items()]
    for s, r, c in sorted(rows, key=lambda x: (-x[2], x[0], x[1])):
        lines.append(f"| {s} | {r} | {c} | {100.0 * c / max(total, 1):.1f}% |")
    if not rows:
        lines.append("| - | (none) | 0 | 0.0% |")
    return "\n".join(lines) + "\n"
