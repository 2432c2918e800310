"""Synthesis throughput, end to end, as a user runs it.

Makes (once, cached in the system temp dir) the twin's pouring demo and N captures of
its grid, then times the whole ``bidemosyn synthesize`` command (start-up included) with
W workers and prints accepted demos per second and the per-stage medians of report.json.

    MUJOCO_GL=egl python benchmarks/bench_synthesize.py [--captures 400] [--workers 2] [--task pouring] [--root DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def make_inputs(task_name: str, n: int, root: Path) -> tuple[Path, Path]:
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.sampler import sample_scenes
    from bidemosyn.twin.scene import build_scene
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.workcell import load_workcell

    demo, caps = root / "demo", root / "captures"
    if (root / "done").exists():
        return demo, caps
    shutil.rmtree(root, ignore_errors=True)
    task = get_task(task_name)
    write_demo(task, demo)
    for spec in sample_scenes(task, load_workcell("primary"), "id", count=n, seed=0):
        scene = build_scene(task, spec.instances, spec.placement)
        write_capture_dir(scene, caps / f"{task_name}_{spec.index:04d}", spec.meta(task, "primary", 0))
    (root / "done").touch()
    return demo, caps


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--captures", type=int, default=400)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--task", default="pouring")
    ap.add_argument("--formats", default="zarr,lerobot,hdf5")
    ap.add_argument("--root", type=Path, default=None,
                    help="Folder for the demo, captures and dataset (default: the system temp dir).")
    args = ap.parse_args()
    base = args.root if args.root is not None else Path(tempfile.gettempdir())
    root = base / f"bidemosyn_bench_{args.task}_{args.captures}"
    t = time.perf_counter()
    demo, caps = make_inputs(args.task, args.captures, root)
    print(f"inputs ready in {time.perf_counter() - t:.1f} s: {demo}, {caps}")
    out = root / "dataset"
    shutil.rmtree(out, ignore_errors=True)
    cmd = [sys.executable, "-m", "bidemosyn", "synthesize", "--demo", str(demo), "--captures", str(caps),
           "--out", str(out), "--workers", str(args.workers), "--formats", args.formats, "--json"]
    load_before = os.getloadavg()[0]
    busy0 = _machine_busy_s()
    t = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=dict(os.environ, MUJOCO_GL="egl"))
    cpu = _tree_cpu_while_running(proc)
    stdout, stderr = proc.communicate()
    wall = time.perf_counter() - t
    others = (_machine_busy_s() - busy0 - cpu) / wall  # cores used by other jobs meanwhile
    if proc.returncode != 0:
        sys.exit(stderr)
    report = json.loads(stdout)
    print(f"captures {report['captures']}  accepted {report['accepted']}  workers {args.workers}")
    print(f"command wall time {wall:.2f} s  ->  {report['accepted'] / wall:.1f} accepted demos/s (target >= 30)")
    for stage, t in report["timing_ms"].items():
        print(f"  {stage:10s} median {t['median']:7.1f} ms   p95 {t['p95']:7.1f} ms")
    print(f"rejected: {report['rejected']}")
    phases = report.get("phases_s", {})
    print(f"phases (s from start): {phases}  finalize (ms): "
          f"{ {k: round(v) for k, v in report.get('finalize_ms', {}).items()} }")
    print(f"CPU of the whole command (user+sys, all its processes): {cpu:.1f} s "
          f"({cpu / max(wall, 1e-9):.2f} cores on average); until the last capture: {report.get('cpu_s')}")
    cpu_s, done = report.get("cpu_s") or {}, max(int(report["captures"]), 1)
    if cpu_s.get("workers"):  # the stage times above are wall times: the CPU per capture compares with bench_capture_cpu.py
        print(f"CPU per capture in the workers (start-up included): {1e3 * cpu_s['workers'] / done:.1f} ms; "
              f"in the parent until the last capture: {1e3 * cpu_s.get('parent', 0.0) / done:.1f} ms")
    print(f"other jobs used {others:.2f} of the {os.cpu_count()} cores meanwhile; load average (1 min) "
          f"before {load_before:.1f}, after {os.getloadavg()[0]:.1f}")


def _machine_busy_s() -> float:
    """Non-idle CPU seconds of the whole machine since boot (``/proc/stat``)."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    return (sum(v) - v[3] - v[4]) / os.sysconf("SC_CLK_TCK")


def _tree_cpu_while_running(proc: subprocess.Popen, period: float = 0.1) -> float:
    """User + system CPU seconds of ``proc`` and all its descendants (the fork server's
    workers are not its children, so ``getrusage`` would miss them), sampled from ``/proc``
    until it exits."""
    tick, last = os.sysconf("SC_CLK_TCK"), {}
    while proc.poll() is None:
        stats = {}
        for pid in filter(str.isdigit, os.listdir("/proc")):
            try:
                with open(f"/proc/{pid}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            stats[int(pid)] = (int(fields[1]), int(fields[11]) + int(fields[12]))
        tree, grew = {proc.pid}, True
        while grew:
            new = {p for p, (ppid, _) in stats.items() if ppid in tree} - tree
            tree |= new
            grew = bool(new)
        last.update({p: stats[p][1] for p in tree if p in stats})
        time.sleep(period)
    return sum(last.values()) / tick


if __name__ == "__main__":
    main()
