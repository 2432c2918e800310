"""Finalize a dataset dir: formats from the shards, then report and figures.

Each format is built in a hidden temporary path and swapped in only when complete, so a
kill during finalize leaves the previous build (or none), never a half-written one; running
finalize again (``--resume`` with nothing left to do) rebuilds it.
"""

from __future__ import annotations

import shutil
import time
from pathlib import Path
from typing import Any

from .collect import collect
from .hdf5_format import HDF5_RELPATH, write_hdf5
from .lerobot_format import LEROBOT_RELPATH, write_lerobot
from .plots import plot_coverage, plot_rejections
from .report import REPORT_NAME, Report, build_report, rejection_markdown, write_report
from .zarr_format import ZARR_RELPATH, write_zarr

FORMATS = ("zarr", "lerobot", "hdf5")
_BUILDERS = {
    "zarr": (ZARR_RELPATH, write_zarr),
    "lerobot": (LEROBOT_RELPATH, write_lerobot),
    "hdf5": (HDF5_RELPATH, write_hdf5),
}
COVERAGE_PNG = "coverage.png"
REJECTIONS_PNG = "rejections.png"
REJECTIONS_MD = "rejections.md"


def build_outputs(
    out_dir: Path,
    records: list[dict[str, Any]],
    formats: tuple[str, ...],
    info: dict[str, Any],
    wall_s: float,
    report_extra: dict[str, Any] | None = None,
) -> Report:
    """Write the chosen ``formats``, ``report.json``, ``coverage.png`` and the rejection summary."""
    t0 = time.perf_counter()
    accepted = [r["capture"] for r in records if r["accepted"]]
    built: dict[str, str] = {}
    finalize_ms: dict[str, float] = {}
    if accepted:
        col = collect(out_dir, accepted)
        finalize_ms["collect"] = (time.perf_counter() - t0) * 1e3
        for name in formats:
            t1 = time.perf_counter()
            rel, write = _BUILDERS[name]
            _build_atomically(out_dir / rel, lambda tmp: write(col, tmp, info))
            built[name] = str(rel)
            finalize_ms[name] = (time.perf_counter() - t1) * 1e3
    extra = {
        "task": info.get("task"),
        "formats": built,
        "figures": {"coverage": COVERAGE_PNG, "rejections": REJECTIONS_PNG, "rejections_table": REJECTIONS_MD},
        **(report_extra or {}),
    }
    if not accepted:
        extra.setdefault("warnings", []).append("no accepted episode: no format was written")
    report = build_report(records, wall_s, out_dir / REPORT_NAME, extra)
    t2 = time.perf_counter()
    plot_coverage(records, out_dir / COVERAGE_PNG, title=f"{info.get('task') or ''} coverage".strip())
    plot_rejections(report.rejected, report.captures, out_dir / REJECTIONS_PNG)
    (out_dir / REJECTIONS_MD).write_text(rejection_markdown(report.rejected, report.captures))
    finalize_ms["figures"] = (time.perf_counter() - t2) * 1e3
    report.extra["finalize_ms"] = finalize_ms
    write_report(report)
    return report


def _build_atomically(final: Path, write: Any) -> None:
    """Run ``write(tmp)`` on a fresh temporary path, then replace ``final`` with it."""
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = final.with_name(f".tmp-{final.name}")
    old = final.with_name(f".old-{final.name}")
    for p in (tmp, old):
        _remove(p)
    if final.suffix != ".hdf5":
        tmp.mkdir()
    write(tmp)
    if final.exists():
        final.rename(old)
    tmp.rename(final)
    _remove(old)


def _remove(p: Path) -> None:
    if p.is_dir():
        shutil.rmtree(p)
    elif p.exists():
        p.unlink()
