"""Worker processes of ``bidemosyn synthesize``: started early, given the seeds once.

Start-up is what limits a run of a few hundred captures, so it is paid once, not once per
worker, and in parallel with the parent's own work:

- :func:`~bidemosyn.synthesize.forkserver.prestart` launches the fork server at once (the CLI does it
  before importing its sub-commands); it imports the pipeline (:data:`PRELOAD`: numpy,
  MuJoCo, OpenCV, the robot and perception code) on the second core while the parent
  imports the CLI, opens the dataset and prepares the seeds. Workers are forked from
  that clean process: no GL context, OpenCV thread pool, OMPL state or lock of the parent
  is inherited, whatever the parent did before (a plain ``fork`` of a parent that had used
  OpenCV's threads deadlocks).
- The parent deconstructs and perceives the seed demos once and hands them (pickled, about
  1 MB per seed) to :class:`WorkerPool` with the robot-mask renders made on the way
  (:func:`~bidemosyn.perception.robot_mask.cached_renders`): workers whose captures share
  the demo frame's camera and joint state never open a GL context.

A worker that dies (killed, out of memory) would leave its capture's result missing and the
pool's iterator waiting for ever; :class:`WorkerPool` watches its processes while it waits
and raises :class:`WorkerDiedError` instead. The captures finished so far are in the
dataset, and ``--resume`` does the rest.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import pickle
from collections.abc import Iterator, Sequence
from typing import Any

from ..dataset import Episode, prepare_episode
from ..errors import BiDemoSynError
from ..perception.robot_mask import cached_renders, load_renders
from .forkserver import PRELOAD, prestart
from .pipeline import SynthesisConfig, Synthesizer

__all__ = ["PRELOAD", "WorkerPool", "prestart"]

CHUNKSIZE = 1  # captures per task message: a round trip costs ~0.1 ms, a capture 60 ms (up to 1 s when it re-plans): one each, so no worker waits idle at the end while the other finishes a batch

POLL_S = 0.5  # how often a waiting parent checks that every worker is alive (s)
ABANDON_S = 5.0  # how long the pool's own shutdown may take once a worker has died (s)

_WORKER: Synthesizer | None = None
_INIT_ERROR: BaseException | None = None


class WorkerDiedError(BiDemoSynError):
    """A worker process ended while the run waited for it."""


class WorkerPool:
    """``workers`` processes that turn capture dirs into prepared episodes or rejections,
    each with a :class:`Synthesizer` built from ``seeds`` (no seed is perceived again)."""

    def __init__(self, workers: int, seeds: Sequence[Any], workcell: Any, config: SynthesisConfig):
        prestart()
        blob = pickle.dumps((list(seeds), cached_renders()), protocol=pickle.HIGHEST_PROTOCOL)
        ctx = mp.get_context("forkserver")
        self._pool: Any = None
        self._died, self._how = False, ""
        try:
            self._pool = ctx.Pool(workers, initializer=_init_worker, initargs=(blob, workcell, config))
        except (OSError, EOFError) as exc:  # a worker died while it was being started (its pipe broke)
            raise WorkerDiedError(f"a worker process ended while it started ({type(exc).__name__}: {exc}); "
                                  "run the same command with --resume") from None
        self._started = {p.pid: p for p in self._pool._pool}  # the pool replaces a dead worker with a new pid

    def results(self, captures: Sequence[str]) -> Iterator[Any]:
        """Outcomes of ``captures`` in completion order; :class:`WorkerDiedError` if a worker dies."""
        it = self._pool.imap_unordered(_work, captures, chunksize=CHUNKSIZE)
        while True:
            try:
                yield it.next(timeout=POLL_S)
            except StopIteration:
                return
            except mp.TimeoutError:
                self.check_alive()

    def submit(self, fn: Any, *args: Any) -> Any:
        """Run ``fn(*args)`` in a worker (a picklable top-level function); ``.result()``
        waits for its value. The dataset's finalize jobs run here once the captures are done."""
        return _Job(self._pool.apply_async(fn, args), self)

    def check_alive(self) -> None:
        """Raise :class:`WorkerDiedError` if a worker has ended (the pool's workers only end
        when it is closed)."""
        how = self._death()
        if how is not None:
            raise WorkerDiedError(
                f"a worker process ended during the run ({how}; out of memory or killed?). The captures "
                "finished so far are kept in the dataset: run the same command with --resume to do the rest")

    def _death(self) -> str | None:
        """How a worker ended (``"killed by signal 9"``), or None while all live."""
        if not self._died and self._pool is not None:
            dead = [p for p in self._started.values() if p.exitcode is not None]
            replaced = any(p.pid not in self._started for p in list(self._pool._pool))
            if dead or replaced:
                code = dead[0].exitcode if dead else None
                self._died = True
                self._how = f"killed by signal {-code}" if code is not None and code < 0 else f"exit code {code}"
        return self._how if self._died else None

    def cpu_seconds(self) -> float:
        """User + system CPU seconds used so far by the workers and the fork server (Linux
        ``/proc``; the fork server's children are not this process's, so ``getrusage``
        misses them)."""
        from multiprocessing import forkserver

        pids = [p.pid for p in (self._pool._pool if self._pool is not None else [])]
        pids.append(getattr(forkserver._forkserver, "_forkserver_pid", None))
        return round(sum(_proc_cpu(p) for p in pids if p), 2)

    def close(self, wait: bool = False) -> None:
        """Stop the workers: at once (``terminate``), or with ``wait`` once their jobs are
        done, letting them exit normally (their libraries' semaphores, e.g. numcodecs'
        lock, are then released, not reported leaked). Safe to call twice."""
        if self._pool is None:
            return
        if self._death() is not None:  # also one that died after its last job: its lock would stop the join
            self._abandon()
        else:
            if wait:
                self._pool.close()
            else:
                self._pool.terminate()
            self._pool.join()
        self._pool = None

    def _abandon(self) -> None:
        """Stop a pool one of whose workers died. A worker killed while it waited for a task
        (or sent a result) still holds the queue's lock, so ``terminate`` would wait for it
        for ever: the locks are released, every worker is killed (none has anything to
        save: results reach the parent whole or not at all), and ``terminate`` runs in a
        daemon thread given :data:`ABANDON_S` seconds."""
        import threading

        pool = self._pool
        for lock in (pool._inqueue._rlock, getattr(pool._outqueue, "_wlock", None)):
            try:
                if lock is not None:
                    lock.release()
            except ValueError:  # not held: nothing to release
                pass
        for proc in list(pool._pool):
            if proc.exitcode is None:
                proc.kill()
        stopper = threading.Thread(target=pool.terminate, name="bidemosyn-pool-stop", daemon=True)
        stopper.start()
        stopper.join(ABANDON_S)


class _Job:
    """A pool job with the ``result()`` of :class:`concurrent.futures.Future`."""

    def __init__(self, async_result: Any, pool: WorkerPool):
        self._r, self._pool = async_result, pool

    def result(self) -> Any:
        while True:
            try:
                return self._r.get(timeout=POLL_S)
            except mp.TimeoutError:
                self._pool.check_alive()


def _proc_cpu(pid: int) -> float:
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime + stime


def _init_worker(blob: bytes, workcell: Any, config: SynthesisConfig) -> None:
    global _WORKER, _INIT_ERROR
    import cv2

    cv2.setNumThreads(1)  # one worker per core: no oversubscription
    try:
        seeds, renders = pickle.loads(blob)
        load_renders(renders)
        _WORKER = Synthesizer(seeds, workcell, config)
    except BaseException as exc:  # reported with the first result, not by a dying worker
        _INIT_ERROR = exc


def _work(capture: str) -> Any:
    """One capture in a worker: the episode is converted to its shard here, so the parent
    only writes bytes."""
    if _INIT_ERROR is not None:
        raise _INIT_ERROR
    assert _WORKER is not None
    item = _WORKER.run(capture)
    return prepare_episode(item) if isinstance(item, Episode) else item
