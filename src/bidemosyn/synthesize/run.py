"""Run the pipeline over a folder of captures with worker processes and a progress bar.

The parent process owns the :class:`~bidemosyn.dataset.DatasetWriter` and prepares the
seeds once; the workers (:mod:`.workers`) each build a :class:`Synthesizer` from them.
Results are written as they arrive; the dataset's arrays are ordered by capture name at finalize, so
the number of workers never changes the dataset. The run's identity (:func:`run_identity`:
the seed demos' digests, the workcell, the task, the settings that shape an episode and the
formats) is recorded in ``dataset.json``; ``resume`` refuses a run that differs from it
before any capture is done.
"""

from __future__ import annotations

import json
import math
import os
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, NamedTuple

from ..console import err_console
from ..dataset import DatasetWriter
from ..dataset.identity import content_sha256
from ..demo import ARMS, load_demo
from ..errors import InputError
from ..geometry import T_to_pose7
from ..robot import RobotModel
from ..workcell import load_named_workcell
from .pipeline import SynthesisConfig, Synthesizer, make_checker
from .seed import Seed, load_seed
from .forkserver import import_in_background
from .workers import WorkerPool, prestart


def list_captures(captures_dir: str | Path) -> list[Path]:
    """Capture dirs under ``captures_dir`` (sub-folders holding a ``camera.json``), sorted."""
    root = Path(captures_dir)
    if not root.is_dir():
        raise InputError("captures folder not found", root)
    dirs = sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith("."))
    if not dirs:
        raise InputError("expected one sub-folder per capture, found none", root)
    return dirs


def check_capture_grids(captures: Sequence[Path]) -> None:
    """The coverage metadata of every capture's ``meta.json``, checked before any capture
    runs: ``grid`` two positive integers ``[rows, cols]`` (or one such pair per object), and
    ``cell`` a row-major index or ``[i, j]`` inside it. An :class:`InputError` names the file
    and field; a ``meta.json`` that is missing or not JSON is left to the capture's own
    loading (a rejection at stage ``load``)."""
    for cap in captures:
        path = cap / "meta.json"
        try:
            meta = json.loads(path.read_text())
        except (OSError, ValueError):
            continue
        if not isinstance(meta, dict) or meta.get("grid") is None:
            continue
        grid, cell = meta["grid"], meta.get("cell")
        grids = grid if isinstance(grid, dict) else {None: grid}
        for name, g in grids.items():
            where = "grid" if name is None else f"grid.{name}"
            if not (isinstance(g, list) and len(g) == 2 and all(_count(v) for v in g)):
                raise InputError(f"expected [rows, cols], two positive integers, got {g!r}", path, where)
        cells = cell if isinstance(cell, dict) else {None: cell}
        for name, c in cells.items():
            g = grids.get(name) if isinstance(grid, dict) else grid
            if c is None or g is None:
                continue
            where = "cell" if name is None else f"cell.{name}"
            if _count(c, 0):
                ok = c < g[0] * g[1]
            else:
                ok = isinstance(c, list) and len(c) == 2 and all(_count(v, 0) and v < n for v, n in zip(c, g))
            if not ok:
                raise InputError(f"expected a cell of the {g[0]} x {g[1]} grid (an index or [i, j]), got {c!r}", path, where)


def _count(v: Any, least: int = 1) -> bool:
    """``v`` is an integer (a float with an integer value too) of at least ``least``."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    return math.isfinite(v) and v == int(v) and v >= least


class SeedCheck(NamedTuple):
    """What the parent learns from the seed demos without perceiving them."""

    workcell: object
    task: str


def check_seeds(demo_dirs: Sequence[str | Path]) -> SeedCheck:
    """Cheap checks of the seed demos: readable, one workcell, one task, one keypose count,
    an ``observation/`` frame each."""
    if not demo_dirs:
        raise InputError("give at least one --demo", field="--demo")
    demos = [load_demo(d) for d in demo_dirs]
    for name, values in (("workcell", {d.workcell for d in demos}), ("task", {d.task for d in demos}),
                         ("keyposes", {len(d.keyposes) for d in demos})):
        if len(values) != 1:
            raise InputError(f"all --demo seeds must share one {name}, got {sorted(map(str, values))}", field=name)
    for d in demos:
        if d.observation_dir is None:
            raise InputError("synthesis needs the demo's first frame: expected an observation/ capture dir", d.path)
    return SeedCheck(load_named_workcell(demos[0].workcell, demos[0].path / "demo.json"), demos[0].task)


def build_synthesizer(demo_dirs: Sequence[str | Path], config: SynthesisConfig) -> Synthesizer:
    """Seeds (deconstructed and perceived) and the workcell's robot, ready for captures."""
    check = check_seeds(demo_dirs)
    checker = make_checker(check.workcell, config)
    return Synthesizer(_load_seeds(demo_dirs, config, check, checker), check.workcell, config, checker)


def synthesize(
    demo_dirs: Sequence[str | Path],
    captures_dir: str | Path,
    out_dir: str | Path,
    *,
    formats: Sequence[str] = ("zarr", "lerobot", "hdf5"),
    workers: int = 1,
    resume: bool = False,
    config: SynthesisConfig = SynthesisConfig(),
    progress: bool = True,
):
    """The whole ``bidemosyn synthesize`` job; returns the dataset's report.

    With several workers (:mod:`.workers`) the fork server starts first and imports the
    pipeline while this process opens the dataset and deconstructs and perceives the seeds
    once; the workers get them ready-made.
    """
    clock = _Phases()
    if workers > 1:
        prestart()  # the fork server imports the pipeline while this process prepares the seeds
    captures = list_captures(captures_dir)
    check_capture_grids(captures)
    check = check_seeds(demo_dirs)
    meta = {
        "task": check.task,
        "workcell": str(check.workcell.path),
        "base_poses": _base_poses(check.workcell),
        "seeds": [str(Path(d).resolve()) for d in demo_dirs],
        "captures_dir": str(Path(captures_dir).resolve()),
        "align": config.align,
        "lambda": config.lam,
        "seed": config.seed,
    }
    run = run_identity(demo_dirs, check, config, formats)
    writer = DatasetWriter(out_dir, formats, resume=resume, meta=meta, run=run)
    pool: WorkerPool | None = None
    try:
        todo = [str(c) for c in captures if c.name not in writer.done_captures()]
        results: Iterator = iter(())
        if todo:  # nothing left (a finished run resumed): no seed is perceived
            checker = make_checker(check.workcell, config)
            seeds = _load_seeds(demo_dirs, config, check, checker)
            clock.mark("seeds_ready")
            if workers > 1:
                pool = WorkerPool(workers, seeds, check.workcell, config)  # waits for the fork server
                results = pool.results(todo)
                import_in_background()  # the figures' imports, here while the workers run: this process draws them
            else:
                synth = Synthesizer(seeds, check.workcell, config, checker)
                results = (synth.run(c) for c in todo)
        clock.mark("workers_started")
        with _progress(progress, len(todo), writer.resumed) as bar:
            for i, item in enumerate(results):
                if i == 0:
                    clock.mark("first_result")
                writer.add(item)
                bar.advance()
        clock.mark("last_result")
        cpu = _cpu_seconds()
        if pool is not None:
            cpu["workers"] = pool.cpu_seconds()
        extra = {"wall_s": clock.phases["last_result"], "workers": workers, "phases_s": clock.phases, "cpu_s": cpu}
        report = writer.finalize(extra, executor=pool)  # the idle workers build the formats and figures
        if pool is not None:
            pool.close(wait=True)
        return report
    finally:
        if pool is not None:
            pool.close()
        writer.close()


def run_identity(demo_dirs: Sequence[str | Path], check: SeedCheck, config: SynthesisConfig,
                 formats: Sequence[str]) -> dict[str, Any]:
    """What the dataset's episodes depend on (``dataset.json["run"]``): the task, the seed
    demos (path and sha256 of their files), the workcell file's sha256, the settings of
    :class:`SynthesisConfig` and the formats. ``--workers`` is not part of it."""
    return {
        "task": check.task,
        "demos": [{"path": str(Path(d).resolve()), "sha256": content_sha256(Path(d))} for d in demo_dirs],
        "workcell_sha256": content_sha256(Path(check.workcell.path)),
        "points": config.points,
        "align": config.align,
        "lambda": config.lam,
        "seed": config.seed,
        "segmenter": config.segmenter,
        "formats": list(formats) if not isinstance(formats, str) else [formats],
    }


class _Phases:
    """Seconds from the start of :func:`synthesize` to each named moment; ``process_start``
    (negative) is the interpreter start-up and imports before it."""

    def __init__(self) -> None:
        self._t0 = time.perf_counter()
        self.phases: dict[str, float] = {"process_start": -round(_process_age(), 3)}

    def mark(self, name: str) -> None:
        self.phases[name] = round(time.perf_counter() - self._t0, 3)


def _load_seeds(demo_dirs: Sequence[str | Path], config: SynthesisConfig, check: SeedCheck, checker=None) -> list[Seed]:
    """The seeds, each validated on its own observation with ``checker`` (default: a new one
    for the workcell; an error names the keypose, arm and check that reject it)."""
    checker = checker or make_checker(check.workcell, config)
    return [load_seed(d, segmenter=config.segmenter, workcell=check.workcell, seed=config.seed, checker=checker)
            for d in demo_dirs]


def _process_age() -> float:
    """Seconds since this process started (Linux ``/proc``; 0 elsewhere)."""
    try:
        with open("/proc/self/stat") as f:
            start_ticks = int(f.read().rsplit(")", 1)[1].split()[19])
        with open("/proc/uptime") as f:
            uptime = float(f.read().split()[0])
    except (OSError, ValueError, IndexError):
        return 0.0
    return max(0.0, uptime - start_ticks / os.sysconf("SC_CLK_TCK"))


def _cpu_seconds() -> dict[str, float]:
    """User + system CPU seconds of this process so far (its workers: ``WorkerPool.cpu_seconds``)."""
    import resource  # Unix only: the module stays importable elsewhere

    own = resource.getrusage(resource.RUSAGE_SELF)
    return {"parent": round(own.ru_utime + own.ru_stime, 2), "workers": 0.0}


def _base_poses(workcell) -> dict[str, list[float]]:
    """Each arm's base pose7 in the world frame (dataset metadata)."""
    robot = RobotModel.from_workcell(workcell)
    return {a.value: T_to_pose7(robot.arms[a].T_world_base).tolist() for a in ARMS}


class _progress:
    """A rich progress bar on stderr (or nothing)."""

    def __init__(self, enabled: bool, total: int, done: int):
        self.enabled, self.total, self.done = enabled, total, done

    def __enter__(self):
        if self.enabled:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

            self._p = Progress("synthesize", BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(), console=err_console)
            self._p.start()
            self._task = self._p.add_task("captures", total=self.total)
            if self.done:
                err_console.print(f"resuming: {self.done} captures already done")
        return self

    def advance(self) -> None:
        if self.enabled:
            self._p.advance(self._task)

    def __exit__(self, *exc) -> None:
        if self.enabled:
            self._p.stop()
