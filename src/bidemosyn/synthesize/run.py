"""Run the pipeline over a folder of captures with worker processes and a progress bar.

The parent process owns the :class:`~bidemosyn.dataset.DatasetWriter` and prepares the
seeds once; the workers (:mod:`.workers`) each build a :class:`Synthesizer` from them.
Results are written as they arrive; the dataset's arrays are ordered by capture name at finalize, so
the number of workers never changes the dataset.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import NamedTuple

from ..console import err_console
from ..dataset import DatasetWriter
from ..demo import ARMS, load_demo
from ..errors import InputError
from ..geometry import T_to_pose7
from ..robot import RobotModel
from ..workcell import load_workcell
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
    return SeedCheck(load_workcell(demos[0].workcell), demos[0].task)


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
    check = check_seeds(demo_dirs)
    meta = {
        "task": check.task,
        "workcell": str(check.workcell.path),
        "base_poses": _base_poses(check.workcell),
        "seeds": [str(Path(d).resolve()) for d in demo_dirs],
        "align": config.align,
        "lambda": config.lam,
        "seed": config.seed,
    }
    writer = DatasetWriter(out_dir, formats, resume=resume, meta=meta)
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
