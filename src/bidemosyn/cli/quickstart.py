"""``bidemosyn quickstart``: the main job on the twin's default task.

Every image comes through ``--sensor`` (default ``d435``, a RealSense D435's depth noise,
holes and flying pixels; ``ideal`` for the clean render).

1. the twin records the scripted one-shot demo (``bidemosyn twin demo``);
2. it captures ``--captures`` re-placed scenes drawn over the task's grid cells,
   orientations and id instances (``twin capture --count``);
3. bidemosyn synthesizes a dataset from them (``bidemosyn synthesize``, 2 workers);
4. a sample of the accepted demos is replayed in the twin (``twin replay``).

It prints a summary (captures, accepted, replay success, demos/s) and leaves the plots
(coverage, rejections) and ``summary.json`` in ``--out``. It never replaces a folder: an
explicit ``--out`` must be new or empty, and without one each run takes the first free
``runs/quickstart``, ``runs/quickstart-2``, ...
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import typer

from .common import emit_json, err_console, handle_errors
from .twin import DEFAULT_SENSOR


def register(app: typer.Typer) -> None:
    from .twin import DISTRACTORS, SENSOR

    @app.command()
    @handle_errors
    def quickstart(
        task: str = typer.Option("pouring", help="Twin task to run."),
        out: Path | None = typer.Option(None, help="Output folder, new or empty [default: the first free "
                                                  f"{DEFAULT_OUT}, {DEFAULT_OUT}-2, ...]."),
        captures: int = typer.Option(200, "--captures", min=1, help="Scenes to capture over the task's grid."),
        replay: int = typer.Option(30, "--replay", min=0, help="Accepted demos to replay in the twin."),
        workers: int = typer.Option(2, "--workers", min=1, help="Synthesis worker processes."),
        seed: int = typer.Option(0, "--seed", help="Seed of every random choice."),
        sensor: str = SENSOR,
        distractors: int = DISTRACTORS,
        json_out: bool = typer.Option(False, "--json", help="Print the summary as JSON on stdout."),
    ) -> None:
        """Run the main job on the twin: demo -> captures -> synthesis -> replay."""
        summary = run_quickstart(task, output_dir(out), captures, replay, workers, seed, sensor, distractors)
        if json_out:
            emit_json(summary)


DEFAULT_OUT = Path("runs/quickstart")


def output_dir(out: Path | None) -> Path:
    """The folder a run writes: ``out`` when it is new or empty (else an
    :class:`~bidemosyn.errors.InputError` naming it), or without one the first of
    ``runs/quickstart``, ``runs/quickstart-2``, ... that does not exist or is empty."""
    from ..errors import InputError

    def free(p: Path) -> bool:
        return not p.exists() or (p.is_dir() and not any(p.iterdir()))

    if out is not None:
        if not free(out):
            raise InputError("exists and is not an empty folder; quickstart never replaces files: "
                             "give a new folder, or leave --out out to use the next free runs/quickstart-N",
                             out, "--out")
        return out
    n = 1
    while not free(p := DEFAULT_OUT if n == 1 else DEFAULT_OUT.with_name(f"{DEFAULT_OUT.name}-{n}")):
        n += 1
    return p


def run_quickstart(task_name: str, out: Path, max_captures: int, n_replay: int, workers: int, seed: int,
                   sensor: str = DEFAULT_SENSOR, distractors: int = 0) -> dict:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from ..rendering import check_rendering
    from ..synthesize import SynthesisConfig, synthesize
    from ..twin.demo_writer import write_demo
    from ..twin.groundtruth import write_capture_dir
    from ..twin.sampler import sample_scenes
    from ..twin.scene import build_scene
    from ..twin.sensors import make_sensor
    from ..twin.tasks import get_task
    from ..workcell import load_workcell

    check_rendering()
    task = get_task(task_name)
    model = make_sensor(sensor)
    out.mkdir(parents=True, exist_ok=True)
    err_console.print(f"writing {out}")
    t0 = time.perf_counter()
    err_console.print(f"[bold]1/4[/] recording the scripted {task.name} demo in the twin")
    write_demo(task, out / "demo", sensor=model)
    wc = load_workcell("primary")
    specs = sample_scenes(task, wc, "id", count=max_captures, seed=seed,  # cells, orientations, instances
                          distractors=distractors)
    cap_dir = out / "captures"
    bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(), console=err_console)
    err_console.print(f"[bold]2/4[/] capturing {len(specs)} re-placed scenes")
    t_cap = time.perf_counter()
    with bar:
        job = bar.add_task("capture", total=len(specs))
        for spec in specs:
            scene = build_scene(task, spec.instances, spec.placement, distractors=spec.distractors)
            write_capture_dir(scene, cap_dir / f"{task.name}_id_{spec.index:04d}", spec.meta(task, "primary", seed), model)
            bar.advance(job)
    t_cap = time.perf_counter() - t_cap
    err_console.print(f"[bold]3/4[/] synthesizing with {workers} workers")
    report = synthesize([out / "demo"], cap_dir, out / "dataset", workers=workers, config=SynthesisConfig(seed=seed))
    rep = report.to_json()
    err_console.print("[bold]4/4[/] replaying accepted demos in the twin")
    replayed = _replay_sample(out / "dataset", cap_dir, n_replay, seed)
    ok = sum(r["success"] for r in replayed)
    summary = {
        "task": task.name,
        "sensor": sensor,
        "distractors": distractors,
        "captures": rep["captures"],
        "accepted": rep["accepted"],
        "accept_rate": rep["accepted"] / max(rep["captures"], 1),
        "replayed": len(replayed),
        "replay_succeeded": ok,
        "replay_rate": ok / len(replayed) if replayed else None,
        "synthesis_wall_s": rep["wall_s"],
        "demos_per_s": rep["accepted"] / max(rep["wall_s"], 1e-9),
        "capture_s_per_scene": t_cap / max(len(specs), 1),
        "total_s": time.perf_counter() - t0,
        "rejected": rep["rejected"],
        "replay_failures": [r for r in replayed if not r["success"]],
        "out": str(out),
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    _print_summary(summary)
    return summary


def _replay_sample(dataset: Path, captures: Path, n: int, seed: int) -> list[dict]:
    """Replay ``n`` accepted episodes, drawn with ``seed``, in the twin scenes of their captures."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

    from ..dataset import open_dataset
    from ..twin.replay import episode_plan, replay_episode

    out = []
    with open_dataset(dataset) as ds:
        if len(ds) == 0 or n == 0:
            return out
        pick = np.sort(np.random.default_rng(seed).choice(len(ds), size=min(n, len(ds)), replace=False))
        with Progress("replay", BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(), console=err_console) as bar:
            job = bar.add_task("", total=len(pick))
            for i in pick:
                ep = ds.episode(int(i))
                res = replay_episode(ep.meta.get("task") or _task_of(captures / ep.capture), captures / ep.capture,
                                     *episode_plan(ep))
                out.append({"capture": ep.capture, "success": bool(res.success), "reason": res.reason})
                bar.advance(job)
    return out


def _task_of(capture: Path) -> str:
    return json.loads((capture / "meta.json").read_text())["task"]


def _print_summary(s: dict) -> None:
    from rich.table import Table

    t = Table(title=f"quickstart: {s['task']}", show_header=False)
    t.add_row("captures", str(s["captures"]))
    t.add_row("accepted", f"{s['accepted']} ({s['accept_rate']:.1%})")
    if s["replay_rate"] is not None:
        t.add_row("replay success", f"{s['replay_succeeded']}/{s['replayed']} ({s['replay_rate']:.1%})")
    t.add_row("synthesis", f"{s['synthesis_wall_s']:.1f} s, {s['demos_per_s']:.1f} demos/s")
    t.add_row("total", f"{s['total_s']:.0f} s")
    t.add_row("outputs", f"{s['out']}/dataset (coverage.png, rejections.png, report.json)")
    err_console.print(t)
