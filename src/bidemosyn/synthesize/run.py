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
from typing import NamedTuple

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


class SeedCheck(NamedTuple):
    """What the parent learns from the seed demos without perceiving them."""

    workcell: object
    task: str


def check_seeds(demo_dirs: Sequence[str | Path]) -> SeedCheck:
    """Cheap checks of the seed demos: readable, one workcell, one task, one keypose count,
    an ``observation/`` frame each."""
    from ..demo import load_demo
    from ..workcell import load_workcell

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
    seeds = [load_seed(d, segmenter=config.segmenter, workcell=check.workcell, seed=config.seed) for d in demo_dirs]
    return Synthesizer(seeds, check.workcell, config)


_INIT_ERROR: BaseException | None = None


def _init_worker(demo_dirs: list[str], config: SynthesisConfig) -> None:
    global _WORKER, _INIT_ERROR
    import cv2

    cv2.setNumThreads(1)  # one worker per core: no oversubscription
    try:
        _WORKER = build_synthesizer(demo_dirs, config)
    except BaseException as exc:  # reported with the first result, not by a dying worker
        _INIT_ERROR = exc


def _work(capture: str):
    """One capture in a worker: the episode is converted to its shard here, so the parent
    only writes bytes."""
    from ..dataset import Episode, prepare_episode

    if _INIT_ERROR is not None:
        raise _INIT_ERROR
    assert _WORKER is not None
    item = _WORKER.run(capture)
    return prepare_episode(item) if isinstance(item, Episode) else item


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

    With several workers the parent only checks the seeds; each worker deconstructs and
    perceives them itself while the parent opens the dataset.
    """
    from ..dataset import DatasetWriter

    t0 = time.perf_counter()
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
    try:
        todo = [str(c) for c in captures if c.name not in writer.done_captures()]
        with _progress(progress, len(todo), writer.resumed) as bar:
            for item in _results(demo_dirs, todo, config, workers):
                writer.add(item)
                bar.advance()
        return writer.finalize({"wall_s": round(time.perf_counter() - t0, 3), "workers": workers})
    finally:
        writer.close()


def _results(demo_dirs: Sequence[str | Path], captures: list[str], config: SynthesisConfig, workers: int) -> Iterator:
    """Episodes and rejections for ``captures``, in completion order."""
    if not captures:
        return
    if workers <= 1:
        synth = build_synthesizer(demo_dirs, config)
        yield from (synth.run(c) for c in captures)
        return
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")  # read by the fresh fork server's numpy
    ctx = mp.get_context("forkserver")  # no GL context or OMPL state is inherited
    ctx.set_forkserver_preload(["numpy", "mujoco", "bidemosyn.synthesize.pipeline"])
    with ctx.Pool(workers, initializer=_init_worker, initargs=([str(d) for d in demo_dirs], config)) as pool:
        yield from pool.imap_unordered(_work, captures, chunksize=4)


def _base_poses(workcell) -> dict[str, list[float]]:
    """Each arm's base pose7 in the world frame (dataset metadata)."""
    from ..demo import ARMS
    from ..geometry import T_to_pose7
    from ..robot import RobotModel

    robot = RobotModel.from_workcell(workcell)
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
