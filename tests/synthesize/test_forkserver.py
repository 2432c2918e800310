"""The CLI starts the fork server early only for ``synthesize`` with several workers."""

from __future__ import annotations

import pytest

from bidemosyn.synthesize import forkserver


@pytest.mark.parametrize(
    "argv, workers",
    [
        (["bidemosyn", "synthesize", "--demo", "d", "--workers", "2"], 2),
        (["bidemosyn", "synthesize", "--workers=3", "--out", "o"], 3),
        (["bidemosyn", "synthesize", "--demo", "d"], 1),  # the command's default
        (["bidemosyn", "synthesize", "--workers", "two"], None),  # typer reports it
        (["bidemosyn", "quickstart", "--workers", "2"], None),
        (["bidemosyn"], None),
    ],
)
def test_workers_option(argv, workers):
    assert forkserver.workers_option(argv) == workers


def test_no_fork_server_for_one_worker_or_another_command(monkeypatch):
    started = []
    monkeypatch.setattr(forkserver, "prestart", lambda finalize_imports=False: started.append(finalize_imports))
    assert not forkserver.prestart_for_command(["bidemosyn", "synthesize", "--workers", "1"])
    assert not forkserver.prestart_for_command(["bidemosyn", "dataset", "--workers", "2"])
    assert started == []
    assert forkserver.prestart_for_command(["bidemosyn", "synthesize", "--workers", "2"])
    assert started == [True]  # with the format writers' and figures' imports


def test_no_fork_server_from_a_bootstrapping_child(monkeypatch):
    import multiprocessing as mp

    started = []
    monkeypatch.setattr(forkserver, "prestart", lambda finalize_imports=False: started.append(finalize_imports))
    monkeypatch.setattr(mp.current_process(), "_inheriting", True, raising=False)
    assert not forkserver.prestart_for_command(["bidemosyn", "synthesize", "--workers", "2"])
    assert started == []


def test_the_fork_servers_exit_module_ends_the_process_at_once(tmp_path):
    """Imported last by the fork server: its handler flushes stdout and leaves before the
    earlier modules' exit handlers (the interpreter's teardown) run."""
    import subprocess
    import sys

    marker = tmp_path / "teardown-ran"
    code = (
        "import atexit, sys\n"
        f"atexit.register(lambda: open({str(marker)!r}, 'w').close())\n"
        "import bidemosyn.synthesize.forkserver_exit\n"
        "sys.stdout.write('flushed')\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0
    assert done.stdout == "flushed"
    assert not marker.exists()
    assert forkserver.EXIT_MODULE == "bidemosyn.synthesize.forkserver_exit"


def test_the_fork_servers_preload_starts_no_thread():
    """Workers are forked from the fork server: a thread there (OpenCV's, a BLAS pool) could
    hold a lock at the fork and deadlock the worker. pyarrow's jemalloc keeps a background
    thread, which jemalloc's own fork handlers make safe."""
    import subprocess
    import sys

    modules = forkserver.PRELOAD + forkserver.FINALIZE_PRELOAD
    code = (
        "import importlib, os\n"
        f"for m in {list(modules)!r}: importlib.import_module(m)\n"
        "for t in os.listdir('/proc/self/task'):\n"
        "    if int(t) != os.getpid(): print(open(f'/proc/self/task/{t}/comm').read().strip())\n"
    )
    env = {**__import__("os").environ, **{v: "1" for v in forkserver.THREAD_VARS}}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env)
    assert done.returncode == 0, done.stderr
    assert [name for name in done.stdout.split() if name != "jemalloc_bg_thd"] == []
