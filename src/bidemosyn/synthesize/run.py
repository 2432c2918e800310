"""Run the pipeline over a folder of captures with worker processes and a progress bar.

The parent process owns the :class:`~bidemosyn.dataset.DatasetWriter`; workers each build
their own :class:`Synthesizer` (robot model, IK solver, perceived seeds) once. Results are
written as they arrive; the dataset's arrays are ordered by capture name at finalize, so
the number of workers never changes the dataset.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from ..errors import InputError
from .pipeline import SynthesisConfig, Synthesizer
from .seed import load_seed

_WORKER: Synthesizer | None = None


def list_captures(captures_dir: str | Path) -> list[Path]:
    """Capture dirs under ``captures_dir`` (sub-folders holding a ``camera.json``), sorted."""
    root = Path(captures_dir)
    if not root.is_dir():
        raise InputError("captures folder not found", root)
    dirs = sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith("."))
    if not dirs:
        raise InputError("expected one sub-folder per capture, found none", root)
    return dirs


def build_synthesizer(demo_dirs: Sequence[str | Path], config: SynthesisConfig) -> Synthesizer:
    """Seeds and workcell from the demo dirs (all must share one workcell)."""
    from ..demo import load_demo
    from ..workcell import load_workcell

    names = {load_demo(d).workcell for d in demo_dirs}
    if len(names) != 1:
        raise InputError(f"all --demo seeds must use one workcell, got {sorted(names)}", field="workcell")
    workcell = load_workcell(names.pop())
    seeds = [load_seed(d, segmenter=config.segmenter, workcell=workcell, seed=config.seed) for d in demo_dirs]
    tasks = {s.demo.task for s in seeds}
    if len(tasks) != 1:
        raise InputError(f"all --demo seeds must show one task, got {sorted(tasks)}", field="task")
    k = {len(s.demo.keyposes) for s in seeds}
    if len(k) != 1:
        raise InputError(f"all --demo seeds need the same number of keyposes, got {sorted(k)}", field="keyposes")
    return Synthesizer(seeds, workcell, config)


def _init_worker(demo_dirs: list[str], config: SynthesisConfig) -> None:
    global _WORKER
    import cv2

    cv2.setNumThreads(1)  # one worker per core: no oversubscription
    _WORKER = build_synthesizer(demo_dirs, config)


def _work(capture: str):
    assert _WORKER is not None
    return _WORKER.run(capture)


def iter_results(synth_or_dirs: Any, captures: Sequence[Path], config: SynthesisConfig, workers: int) -> Iterator:
    """Results (episode or rejection) for ``captures``, in completion order."""
    if workers <= 1:
        synth = synth_or_dirs if isinstance(synth_or_dirs, Synthesizer) else build_synthesizer(synth_or_dirs, config)
        for c in captures:
            yield synth.run(c)
        return
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")  # read by the fresh fork server's numpy
    ctx = mp.get_context("forkserver")  # no GL context or OMPL state is inherited
    ctx.set_forkserver_preload(["numpy", "mujoco", "bidemosyn.synthesize.pipeline"])
    with ctx.Pool(workers, initializer=_init_worker, initargs=([str(d) for d in synth_or_dirs], config)) as pool:
        yield from pool.imap_unordered(_work, [str(c) for c in captures], chunksize=4)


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
    """The whole ``bidemosyn synthesize`` job; returns the dataset's report."""
    from ..dataset import DatasetWriter

    t0 = time.perf_counter()
    if not demo_dirs:
        raise InputError("give at least one --demo", field="--demo")
    captures = list_captures(captures_dir)
    synth = build_synthesizer(demo_dirs, config)  # fails early on bad seeds, in the parent
    wc = synth.workcell
    meta = {
        "task": synth.seeds[0].demo.task,
        "workcell": str(wc.path),
        "base_poses": _base_poses(synth),
        "seeds": [str(Path(d).resolve()) for d in demo_dirs],
        "align": config.align,
        "lambda": config.lam,
        "seed": config.seed,
    }
    writer = DatasetWriter(out_dir, formats, resume=resume, meta=meta)
    try:
        todo = [c for c in captures if c.name not in writer.done_captures()]
        source = synth if workers <= 1 else list(demo_dirs)
        with _progress(progress, len(todo), writer.resumed) as bar:
            for item in iter_results(source, todo, config, workers):
                writer.add(item)
                bar.advance()
        return writer.finalize({"wall_s": round(time.perf_counter() - t0, 3), "workers": workers})
    finally:
        writer.close()


def _base_poses(synth: Synthesizer) -> dict[str, list[float]]:
    from ..demo import ARMS
    from ..geometry import T_to_pose7

    robot = synth.checker.robot
    return {a.value: T_to_pose7(robot.arms[a].T_world_base).tolist() for a in ARMS}


class _progress:
    """A rich progress bar on stderr (or nothing)."""

    def __init__(self, enabled: bool, total: int, done: int):
        self.enabled, self.total, self.done = enabled, total, done

    def __enter__(self):
        if self.enabled:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

            from ..cli_common import err_console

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
