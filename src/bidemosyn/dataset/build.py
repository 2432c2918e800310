"""Finalize a dataset dir: formats from the shards, then report and figures.

Each format is built in a hidden temporary path and swapped in only when complete, so a
kill during finalize leaves the previous build (or none), never a half-written one; running
finalize again (``--resume`` with nothing left to do) rebuilds it. The sha256 and size of
every file of a format are taken before the swap and recorded in ``dataset.json["files"]``
once all formats are in place; ``report.json`` is written last.
"""

from __future__ import annotations

import shutil
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from .checksum import file_sha256, tree_files
from .collect import Collected, collect
from .shard import Shard
from .hdf5_format import HDF5_RELPATH, write_hdf5
from .lerobot_format import LEROBOT_RELPATH, write_lerobot
from .manifest import record_files
from .plots import plot_coverage, plot_rejections
from .report import REPORT_NAME, Report, build_report, rejection_markdown, write_report
from .zarr_format import ZARR_RELPATH, write_zarr

FORMATS = ("zarr", "lerobot", "hdf5")
_BUILDERS = {
    "zarr": (ZARR_RELPATH, write_zarr),
    "lerobot": (LEROBOT_RELPATH, write_lerobot),
    "hdf5": (HDF5_RELPATH, write_hdf5),
}
_EXPECTED_MS = {"lerobot": 900, "hdf5": 700, "zarr": 550}  # typical finalize_ms of a 400-capture dataset, imports preloaded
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
    executor: Any = None,
) -> Report:
    """Write the chosen ``formats``, ``report.json``, ``coverage.png`` and the rejection summary.

    The builders and the figures run side by side: in threads of this process, or, given an
    ``executor`` (``submit(fn, *args)`` returning an object with ``result()``, e.g. the
    synthesis workers once their captures are done), the builders as jobs in other
    processes, which read the shards themselves (no GIL shared, imports paid there), while
    this process draws the figures.
    """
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
    figures = (out_dir, records, report.rejected, report.captures, info.get("task"))
    jobs: dict[str, tuple[Any, tuple]] = {"figures": (write_figures, figures)}
    if executor is not None:  # the formats in the executor's processes, the figures here meanwhile
        names = sorted(formats if accepted else (), key=lambda n: _EXPECTED_MS.get(n, 0), reverse=True)  # longest first
        futures = {name: executor.submit(build_format, out_dir, name, accepted, info) for name in names}
        finalize_ms = {"figures": write_figures(*figures)}
        built = {name: f.result() for name, f in futures.items()}
    else:
        col = collect(out_dir, accepted, cache) if accepted else None
        finalize_ms = {"collect": (time.perf_counter() - t0) * 1e3}
        jobs.update({name: (build_format, (out_dir, name, accepted, info, col)) for name in (formats if accepted else ())})
        # the format builders spend most of their time in C (blosc, parquet, HDF5): run side by side
        with ThreadPoolExecutor(max_workers=len(jobs)) as pool:
            futures = {name: pool.submit(fn, *args) for name, (fn, args) in jobs.items()}
            finalize_ms["figures"] = futures.pop("figures").result()
            built = {name: f.result() for name, f in futures.items()}
    finalize_ms.update({name: b[0] for name, b in built.items()})
    record_files(out_dir, {name: b[1] for name, b in built.items()})
    report.extra["finalize_ms"] = finalize_ms
    write_report(report)
    return report


def format_paths(out_dir: Path) -> list[Path]:
    """The paths of every format in ``out_dir`` (built or not)."""
    return [out_dir / relpath for relpath, _ in _BUILDERS.values()]


def build_format(out_dir: Path, name: str, accepted: list[str], info: dict[str, Any],
                 col: Collected | None = None) -> tuple[float, dict[str, dict[str, Any]]]:
    """Build format ``name`` of ``out_dir`` atomically from ``col`` (or from the shards of
    ``accepted``); returns the milliseconds it took and ``{relpath: {"sha256", "bytes"}}``
    of its files."""
    t0 = time.perf_counter()
    data = col if col is not None else collect(out_dir, accepted)
    relpath, write = _BUILDERS[name]
    files = _build_atomically(out_dir / relpath, lambda tmp: write(data, tmp, info), Path(relpath).as_posix())
    return (time.perf_counter() - t0) * 1e3, files


def write_figures(out_dir: Path, records: list[dict[str, Any]], rejected: dict[str, dict[str, int]],
                  captures: int, task: str | None) -> float:
    """``coverage.png``, ``rejections.png`` and ``rejections.md``; returns the milliseconds it took."""
    t0 = time.perf_counter()
    plot_coverage(records, out_dir / COVERAGE_PNG, title=f"{task or ''} coverage".strip())
    plot_rejections(rejected, captures, out_dir / REJECTIONS_PNG)
    (out_dir / REJECTIONS_MD).write_text(rejection_markdown(rejected, captures))
    return (time.perf_counter() - t0) * 1e3


def _build_atomically(final: Path, write: Any, relpath: str) -> dict[str, dict[str, Any]]:
    """Run ``write(tmp)`` on a fresh temporary path, checksum its files (named as under
    ``relpath``, the final path in the dataset dir), then replace ``final`` with it."""
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = final.with_name(f".tmp-{final.name}")
    old = final.with_name(f".old-{final.name}")
    for p in (tmp, old):
        _remove(p)
    if final.suffix != ".hdf5":
        tmp.mkdir()
    write(tmp)
    if tmp.is_dir():
        files = {f"{relpath}/{k}": v for k, v in tree_files(tmp, tmp).items()}
    else:
        files = {relpath: file_sha256(tmp)._asdict()}
    if final.exists():
        final.rename(old)
    tmp.rename(final)
    _remove(old)
    return files


def _remove(p: Path) -> None:
    if p.is_dir():
        shutil.rmtree(p)
    elif p.exists():
        p.unlink()
