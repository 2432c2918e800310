"""Finalize a dataset dir: formats from the shards, then report and figures.

Each format is built in a hidden temporary path and swapped in only when complete, so a
kill during finalize leaves the previous build (or none), never a half-written one; running
finalize again (``--resume`` with nothing left to do) rebuilds it.
"""

from __future__ import annotations

import shutil
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from .collect import collect
from .shard import Shard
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
    cache: dict[str, Shard] | None = None,
) -> Report:
    """Write the chosen ``formats``, ``report.json``, ``coverage.png`` and the rejection summary."""
    t0 = time.perf_counter()
    accepted = [r["capture"] for r in records if r["accepted"]]
    extra = {
        "task": info.get("task"),
        "formats": {f: str(_BUILDERS[f][0]) for f in formats} if accepted else {},
        "figures": {"coverage": COVERAGE_PNG, "rejections": REJECTIONS_PNG, "rejections_table": REJECTIONS_MD},
        **(report_extra or {}),
    }
    if not accepted:
        extra.setdefault("warnings", []).append("no accepted episode: no format was written")
    report = build_report(records, wall_s, out_dir / REPORT_NAME, extra)
    col = collect(out_dir, accepted, cache) if accepted else None
    finalize_ms: dict[str, float] = {"collect": (time.perf_counter() - t0) * 1e3}

    def timed(fn: Any) -> float:
        t1 = time.perf_counter()
        fn()
        return (time.perf_counter() - t1) * 1e3

    jobs: dict[str, Any] = {
        name: (lambda name=name: _build_atomically(out_dir / _BUILDERS[name][0], lambda tmp: _BUILDERS[name][1](col, tmp, info)))
        for name in (formats if accepted else ())
    }
    jobs["figures"] = lambda: _figures(out_dir, records, report, info)
    # the format builders spend most of their time in C (blosc, parquet, HDF5): run side by side
    with ThreadPoolExecutor(max_workers=len(jobs)) as pool:
        finalize_ms.update(zip(jobs, pool.map(timed, jobs.values())))
    report.extra["finalize_ms"] = finalize_ms
    write_report(report)
    return report


def _figures(out_dir: Path, records: list[dict[str, Any]], report: Report, info: dict[str, Any]) -> None:
    plot_coverage(records, out_dir / COVERAGE_PNG, title=f"{info.get('task') or ''} coverage".strip())
    plot_rejections(report.rejected, report.captures, out_dir / REJECTIONS_PNG)
    (out_dir / REJECTIONS_MD).write_text(rejection_markdown(report.rejected, report.captures))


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
