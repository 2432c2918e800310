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
import resource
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
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, MUJOCO_GL="egl"))
    wall = time.perf_counter() - t
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
    if proc.returncode != 0:
        sys.exit(proc.stderr)
    report = json.loads(proc.stdout)
    print(f"captures {report['captures']}  accepted {report['accepted']}  workers {args.workers}")
    print(f"command wall time {wall:.2f} s  ->  {report['accepted'] / wall:.1f} accepted demos/s (target >= 30)")
    for stage, t in report["timing_ms"].items():
        print(f"  {stage:10s} median {t['median']:7.1f} ms   p95 {t['p95']:7.1f} ms")
    print(f"rejected: {report['rejected']}")
    phases = report.get("phases_s", {})
    print(f"phases (s from start): {phases}  finalize (ms): "
          f"{ {k: round(v) for k, v in report.get('finalize_ms', {}).items()} }")
    print(f"CPU of the whole command (user+sys, all processes): {cpu:.1f} s "
          f"({cpu / max(wall, 1e-9):.2f} cores busy on average); before finalize: {report.get('cpu_s')}")
    print(f"load average (1 min) before the run {load_before:.1f}, after {os.getloadavg()[0]:.1f} "
          f"({os.cpu_count()} cores)")


if __name__ == "__main__":
    main()
