"""Synthesis quality on the twin, per task: accepted captures and replay success.

For each task: the twin's scripted demo, N captures over the grid (or every cell with
``--cells all``), ``bidemosyn synthesize`` (or ``--no-align``), then every accepted demo
replayed in the twin scene of its capture. Prints one row per task. With ``--distractors N``
every capture also holds N objects of other categories around the task objects
(:mod:`bidemosyn.twin.distractors`), which the validator must avoid and the replay
simulates.

A task that cannot be synthesized at all (its scripted demo fails in the twin, or the demo
does not validate on its own observation) is recorded as failed, with the error, and the
other tasks still run; the exit status is then 1. ``--sensor`` records the demo's
observation and the captures through a twin sensor model (``ideal``, ``d435``, ``stereo``:
docs/sensors.md).

    MUJOCO_GL=egl python benchmarks/eval_synthesis.py --tasks pouring,plugpen,unscrew [--count 40] [--no-align] \
        [--platform NAME] [--distractors 3] [--sensor d435]
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path


def run_task(task_name: str, root: Path, count: int | None, split: str, align: bool, workers: int, seed: int,
             platform: str = "primary", distractors: int = 0, sensor: str = "ideal") -> dict:
    from bidemosyn.synthesize import SynthesisConfig, synthesize
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.replay import replay_dataset
    from bidemosyn.twin.sampler import sample_scenes
    from bidemosyn.twin.scene import build_scene
    from bidemosyn.twin.sensors import make_sensor
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.workcell import load_workcell

    task = get_task(task_name)
    model = None if sensor == "ideal" else make_sensor(sensor)
    safe = f"{platform_label(platform)}_{task_name}" + ("" if model is None else f"_{sensor}")
    clutter = f"_d{distractors}" if distractors else ""
    demo, caps = root / f"{safe}_demo", root / f"{safe}_{split}{clutter}_captures"
    if not demo.exists():
        write_demo(task, demo, platform=platform, sensor=model)
    if not caps.exists():
        specs = sample_scenes(task, load_workcell(platform), split, count=count, all_cells=count is None, seed=seed,
                              distractors=distractors)
        for spec in specs:
            scene = build_scene(task, spec.instances, spec.placement, platform=platform, distractors=spec.distractors)
            write_capture_dir(scene, caps / f"{safe}_{spec.index:04d}", spec.meta(task, platform, seed), model)
    out = root / f"{safe}_{split}{clutter}_{'align' if align else 'noalign'}_ds"
    t = time.perf_counter()
    rep = synthesize([demo], caps, out, formats=("zarr",), workers=workers, config=SynthesisConfig(align=align, seed=seed),
                     progress=False).to_json()
    wall = time.perf_counter() - t
    replay = replay_dataset(out, caps).to_json() if rep["accepted"] else {"episodes": 0, "succeeded": 0, "rate": 0.0, "failures": []}
    return {"task": task_name, "platform": platform, "sensor": sensor, "split": split, "align": align,
            "distractors": distractors,
            "captures": rep["captures"], "accepted": rep["accepted"],
            "accept_rate": rep["accepted"] / max(rep["captures"], 1), "replayed": replay["episodes"],
            "replay_succeeded": replay["succeeded"], "replay_rate": replay["rate"], "rejected": rep["rejected"],
            "synthesis_s": round(wall, 1), "replay_failures": replay["failures"][:5], "dataset": str(out)}


def platform_label(platform: str) -> str:
    """A file-name-safe label of the workcell ``platform`` (a name or a workcell.yaml path): its name."""
    from bidemosyn.workcell import load_workcell

    return re.sub(r"[^A-Za-z0-9_.-]", "_", load_workcell(platform).name)


def run_tasks(names: Sequence[str], run: Callable[[str], dict], platform: str = "primary",
              report: Callable[[dict], None] | None = None) -> list[dict]:
    """One row per task of ``names`` from ``run(name)``. A task whose run raises a
    :class:`~bidemosyn.errors.BiDemoSynError` (its demo fails in the twin or on its own
    observation, its captures are unreadable) gets the row ``{"task", "platform", "failed":
    True, "error": type, "reason": message}``, and the next task runs. ``report(row)`` is
    called after each task."""
    from bidemosyn.errors import BiDemoSynError

    rows = []
    for name in names:
        try:
            row = run(name)
        except BiDemoSynError as e:
            row = {"task": name, "platform": platform, "failed": True, "error": type(e).__name__, "reason": str(e)}
        rows.append(row)
        if report is not None:
            report(row)
    return rows


def row_line(row: dict, split: str, align: bool) -> str:
    """One printed line of a task's row."""
    head = f"{row['platform']:10s} {row.get('sensor', 'ideal'):6s} {row['task']:18s} {split:3s} {'align' if align else 'no-align':8s}"
    if row.get("failed"):
        return f"{head} FAILED ({row['error']}): {row['reason']}"
    return (f"{head} accepted {row['accepted']}/{row['captures']} ({row['accept_rate']:.1%})"
            f"  replay {row['replay_succeeded']}/{row['replayed']} ({row['replay_rate']:.1%})  rejected {row['rejected']}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--tasks", default="pouring,plugpen,unscrew")
    ap.add_argument("--count", type=int, default=None, help="scenes per task (default: every grid cell)")
    ap.add_argument("--split", default="id")
    ap.add_argument("--no-align", action="store_true")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--platform", default="primary", help="workcell name or path the twin runs on")
    ap.add_argument("--distractors", type=int, default=0, help="objects of other categories in every capture")
    ap.add_argument("--sensor", default="ideal", help="twin sensor model of the demo observation and captures")
    ap.add_argument("--root", type=Path, default=Path(tempfile.gettempdir()) / "bidemosyn_eval_synthesis")
    args = ap.parse_args()
    args.root.mkdir(parents=True, exist_ok=True)
    align = not args.no_align
    rows = run_tasks(args.tasks.split(","),
                     lambda name: run_task(name, args.root, args.count, args.split, align, args.workers, args.seed,
                                           args.platform, args.distractors, args.sensor),
                     args.platform,
                     lambda row: print(row_line(dict(row, sensor=args.sensor), args.split, align), flush=True))
    rows = [dict(row, sensor=args.sensor) for row in rows]
    clutter = f"_d{args.distractors}" if args.distractors else ""
    sensed = "" if args.sensor == "ideal" else f"_{args.sensor}"
    (args.root / f"summary_{platform_label(args.platform)}{sensed}_{args.split}{clutter}_{'align' if align else 'noalign'}.json").write_text(
        json.dumps(rows, indent=1))
    if any(row.get("failed") for row in rows):
        sys.exit(1)


if __name__ == "__main__":
    main()
