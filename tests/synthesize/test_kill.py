"""``kill -9`` of ``bidemosyn synthesize`` (the parent, a worker) at ten seeded moments, each
followed by ``--resume``: nothing lost, nothing duplicated, every format loads and
``dataset verify`` passes.

Each trial resumes the dataset the previous one left, and is itself killed: the captures
phase (startup, just after a shard's rename and before its journal line, halfway through a
journal line, a worker at a random time), then inside finalize (a worker while it builds a
format, just after a format is swapped in, before ``report.json``, the parent at a random
time). A last ``--resume`` must then finish with exit 0. Two more seeds (other timings) run with
``-m slow``.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from bidemosyn.dataset import open_dataset
from bidemosyn.dataset.verify import verify_dataset
from tests.factories import write_twin_pouring

DRIVER = Path(__file__).with_name("kill_driver.py")
CAPTURES = 6
SEED = 17
TRIAL_TIMEOUT_S = 120


@pytest.fixture(scope="module")
def pouring6(tmp_path_factory) -> tuple[Path, Path]:
    """(demo dir, captures dir) of six twin pouring scenes."""
    return write_twin_pouring(tmp_path_factory.mktemp("kill"), count=CAPTURES, seed=3)


def _plan(rng: np.random.Generator) -> list[tuple[str, int, float]]:
    """Ten (moment, workers, parameter) trials: N-th occurrence for the driver's moments,
    seconds for the timed kills."""
    return [
        ("parent_timer", 2, float(rng.uniform(0.3, 1.5))),  # during start-up: imports, seeds, fork server
        ("shard_rename", 2, 1),
        ("torn_line", 1, 1),
        ("shard_rename", 1, 1),
        ("worker_timer", 2, float(rng.uniform(0.0, 0.8))),  # seconds after the workers are up
        ("worker_timer", 2, float(rng.uniform(0.0, 0.8))),
        ("worker_in_finalize", 2, 0),  # when a format's temporary path appears
        ("format_swap", 1, int(rng.integers(1, 4))),
        ("report", 1, 1),
        ("parent_timer", 1, float(rng.uniform(0.3, 2.0))),  # a resume with nothing left: finalize
    ]


def _launch(demo: Path, captures: Path, out: Path, workers: int, moment: str, n: int) -> subprocess.Popen:
    args = [sys.executable, str(DRIVER), moment, str(n), "synthesize", "--demo", str(demo), "--captures",
            str(captures), "--out", str(out), "--workers", str(workers), "--resume"]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(Path(__file__).parents[2]), *sys.path])}
    return subprocess.Popen(args, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _processes() -> dict[int, tuple[int, str]]:
    """{pid: (parent pid, command line)} of every process (Linux ``/proc``)."""
    out = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            ppid = int(stat.read_text().rsplit(")", 1)[1].split()[1])
            out[int(stat.parent.name)] = (ppid, (stat.parent / "cmdline").read_bytes().replace(b"\0", b" ").decode())
        except (OSError, ValueError, IndexError):  # the process ended meanwhile
            continue
    return out


def _workers(parent: int) -> list[int]:
    """The pool's workers: children of the fork server, a child of ``parent``."""
    procs = _processes()
    servers = {pid for pid, (ppid, cmd) in procs.items() if ppid == parent and "multiprocessing.forkserver" in cmd}
    return sorted(pid for pid, (ppid, _) in procs.items() if ppid in servers)


def _kill_a_worker(proc: subprocess.Popen, when) -> bool:
    """Wait for ``when()`` while ``proc`` runs and has workers; then SIGKILL one. True if killed."""
    deadline = time.monotonic() + TRIAL_TIMEOUT_S
    while proc.poll() is None and time.monotonic() < deadline:
        workers = _workers(proc.pid)
        if workers and when():
            try:
                os.kill(workers[0], signal.SIGKILL)
                return True
            except ProcessLookupError:
                pass
        time.sleep(0.005)
    return False


def _after(seconds: float):
    """A condition that turns true ``seconds`` after its first call (when the workers are up)."""
    start: list[float] = []

    def due() -> bool:
        start.append(time.monotonic()) if not start else None
        return time.monotonic() - start[0] >= seconds

    return due


def _lines(out: Path) -> list[dict]:
    path = out / "episodes.jsonl"
    if not path.exists():
        return []
    data = path.read_bytes()
    return [json.loads(l) for l in data[: data.rfind(b"\n") + 1].splitlines()]  # a torn last line is left out


@pytest.mark.parametrize("seed", [SEED, pytest.param(1, marks=pytest.mark.slow), pytest.param(2, marks=pytest.mark.slow)])
def test_kill_nine_at_ten_moments_then_resume(pouring6, tmp_path, seed):
    demo, captures = pouring6
    out = tmp_path / "dataset"
    names = sorted(p.name for p in captures.iterdir())
    rng = np.random.default_rng(seed)
    outcomes = []
    for moment, workers, param in _plan(rng):
        proc = _launch(demo, captures, out, workers, moment if moment in ("shard_rename", "torn_line", "format_swap",
                                                                          "report") else "none", int(param))
        killed_worker = False
        if moment == "parent_timer":
            try:
                proc.wait(timeout=param)
            except subprocess.TimeoutExpired:
                proc.send_signal(signal.SIGKILL)
        elif moment == "worker_timer":
            killed_worker = _kill_a_worker(proc, _after(param))
        elif moment == "worker_in_finalize":
            tmp_paths = [out / "zarr" / ".tmp-data.zarr", out / "hdf5" / ".tmp-data.hdf5", out / ".tmp-lerobot"]
            killed_worker = _kill_a_worker(proc, lambda: any(p.exists() for p in tmp_paths))
        try:
            _, err = proc.communicate(timeout=TRIAL_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            proc.kill()
            pytest.fail(f"{moment}: the run hung (a killed worker must end it)")
        outcomes.append((moment, "worker killed" if killed_worker else proc.returncode))
        if moment in ("shard_rename", "torn_line", "format_swap", "report"):
            assert proc.returncode == -signal.SIGKILL, f"{moment}: the moment was not reached:\n{err}"
        elif killed_worker and proc.returncode == 0:  # killed after its last task: the run is whole
            assert sorted(r["capture"] for r in _lines(out)) == names, (moment, "a capture was lost", err)
        elif killed_worker:  # the parent notices, keeps what is done and says to resume
            assert proc.returncode == 2 and "--resume" in err, (moment, proc.returncode, err)
        else:
            assert proc.returncode in (0, -signal.SIGKILL), (moment, proc.returncode, err)
        caps = [r["capture"] for r in _lines(out)]
        assert len(caps) == len(set(caps)), f"{moment}: a capture has two lines"
    assert sum(rc != 0 for _, rc in outcomes) >= 8, outcomes
    assert any(rc == "worker killed" for _, rc in outcomes), outcomes

    proc = _launch(demo, captures, out, 2, "none", 0)
    _, err = proc.communicate(timeout=TRIAL_TIMEOUT_S)
    assert proc.returncode == 0, err
    lines = _lines(out)
    caps = [r["capture"] for r in lines]
    assert sorted(caps) == names, "a capture is lost or duplicated"
    accepted = sorted(r["capture"] for r in lines if r["accepted"])
    assert len(accepted) >= CAPTURES - 1
    for fmt in ("zarr", "hdf5", "lerobot"):
        with open_dataset(out, fmt) as ds:
            assert list(ds.captures) == accepted, fmt
            for ep in ds:
                assert ep.state.shape[1] == 26 and np.all(np.isfinite(ep.point_cloud))
    result = verify_dataset(out)
    assert result.ok, result.problems
    report = json.loads((out / "report.json").read_text())
    assert report["captures"] == CAPTURES and report["accepted"] == len(accepted)
