"""The fork server of ``bidemosyn synthesize --workers N``, started as early as possible.

This module imports nothing heavy, so the CLI can call :func:`prestart_for_command` before
it imports its sub-commands (~0.5 s of imports on one core): the fork server then imports
the pipeline, and the format writers and figures, on the other core meanwhile, and the
synthesis workers forked from it later have nothing left to import, not even after their
last capture. :mod:`bidemosyn.synthesize.workers` forks from it.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Sequence

PRELOAD = (
    "numpy", "cv2", "imagecodecs", "mujoco", "fpsample", "bidemosyn.synthesize.pipeline",
    "bidemosyn.synthesize.seed", "bidemosyn.perception", "bidemosyn.perception.segment.classic",
    "bidemosyn.perception.occlusion", "bidemosyn.perception.specs", "bidemosyn.robot", "bidemosyn.dataset",
    "numpy.ma", "scipy.spatial", "imagecodecs._png",
)
"""Modules the fork server imports before forking the workers: everything a worker imports
on its captures, so that no worker imports anything itself (``scipy.spatial``, about 0.35 s
of CPU, would otherwise be imported by each worker on its first capture). Imports only:
the fork server runs no pipeline code, since a first OpenCV call starts threads, and a
process forked from a threaded one can deadlock."""

FINALIZE_PRELOAD = ("pyarrow", "pyarrow.parquet", "h5py", "zarr")
"""The format writers' imports (~0.4 s of CPU), preloaded as well when the fork server
starts with the command (:func:`prestart_for_command`): paid while the parent imports the
CLI and prepares the seeds instead of after the last capture. Without the early start they
would delay the workers (the fork server would finish after the seeds)."""

PARENT_PRELOAD = ("matplotlib.pyplot",)
"""The figures' imports (~0.35 s of CPU): the parent draws the figures while the workers
build the formats, and imports these in a background thread once the workers run
(:func:`import_in_background`), where it idles; in the fork server they would delay the
workers' start by about as much."""

EXIT_MODULE = "bidemosyn.synthesize.forkserver_exit"
"""Imported last by the fork server: it then exits without the interpreter's teardown."""

THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def prestart(finalize_imports: bool = False) -> None:
    """Start the fork server now (it imports :data:`PRELOAD`, and :data:`FINALIZE_PRELOAD`
    with ``finalize_imports``, in its own process); later worker pools fork from it. Cheap
    and safe to call more than once: the first call chooses the imports."""
    from multiprocessing import forkserver

    for var in THREAD_VARS:
        os.environ.setdefault(var, "1")  # read by the fork server's numpy: one thread per worker
    preload = PRELOAD
    if finalize_imports:
        preload += FINALIZE_PRELOAD
    preload += (EXIT_MODULE,)
    mp.get_context("forkserver").set_forkserver_preload(list(preload))
    forkserver.ensure_running()


def import_in_background(modules: Sequence[str] = PARENT_PRELOAD) -> None:
    """Import ``modules`` in a daemon thread (headless matplotlib); a later import of one
    of them waits for it (the import lock). A failed import is left to that later import."""
    import threading

    os.environ.setdefault("MPLBACKEND", "Agg")

    def run() -> None:
        import importlib

        for name in modules:
            try:
                importlib.import_module(name)
            except Exception:  # noqa: BLE001 - reported by the import that needs it
                return

    threading.Thread(target=run, name="bidemosyn-preload", daemon=True).start()


def workers_option(argv: Sequence[str]) -> int | None:
    """The ``--workers`` of a ``bidemosyn synthesize`` command line (``sys.argv``): its
    value, 1 when the option is absent (the command's default), None for another command
    or a value that is not an integer (the CLI then reports it)."""
    args = list(argv[1:])
    if not args or args[0] != "synthesize":
        return None
    value = "1"
    for i, a in enumerate(args):
        if a == "--workers" and i + 1 < len(args):
            value = args[i + 1]
        elif a.startswith("--workers="):
            value = a.split("=", 1)[1]
    try:
        return int(value)
    except ValueError:
        return None


def prestart_for_command(argv: Sequence[str]) -> bool:
    """Start the fork server, finalize imports included, when ``argv`` is a ``bidemosyn
    synthesize`` command with more than one worker; True if it did. Other commands start
    nothing here (``synthesize`` still calls :func:`prestart` itself when run as a library),
    and so does a child process that imports the CLI while it bootstraps (a worker
    re-importing a console script's ``__main__`` sees the parent's ``sys.argv``)."""
    if getattr(mp.current_process(), "_inheriting", False) or mp.parent_process() is not None:
        return False
    workers = workers_option(argv)
    if workers is None or workers < 2:
        return False
    prestart(finalize_imports=True)
    return True
