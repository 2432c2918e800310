"""``bidemosyn twin ...``: the MuJoCo twin's demo, capture and oracle commands."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .common import emit_json, emit_summary, err_console, handle_errors, new_file

twin_app = typer.Typer(name="twin", help="The MuJoCo twin: scripted demos, captures and the oracle.",
                       no_args_is_help=True, add_completion=False)

TASK = typer.Option(..., "--task", help="plugpen, pouring, unscrew, inserting, pressing, reorient, reorient+unscrew or unscrew+pouring")
PLATFORM = typer.Option("primary", "--platform", help="workcell name or path (primary)")
DEFAULT_SENSOR = "d435"
"""The sensor of ``twin demo``, ``twin capture`` and ``quickstart`` unless ``--sensor`` says
otherwise: a first run sees a depth camera's noise, holes and flying pixels."""
SENSOR_HELP = "sensor model of the captures: d435 (a RealSense D435), stereo or ideal (the clean render; docs/sensors.md)"
SENSOR = typer.Option(DEFAULT_SENSOR, "--sensor", help=SENSOR_HELP)
EVAL_SENSOR = typer.Option("ideal", "--sensor", help=SENSOR_HELP)
"""``twin eval``'s: a policy's observations render clean unless the sensor is named."""
DISTRACTORS = typer.Option(0, "--distractors", min=0, help="objects of other categories (carton, can, cup, paper "
                           "ball, tool) placed around the task objects in each capture (docs/tasks.md)")


def sensor_model(name: str):
    """The sensor model named by ``--sensor``; an unknown name is an error listing the valid ones."""
    from ..twin.sensors import make_sensor

    return make_sensor(name)


def register(app: typer.Typer) -> None:
    """Attach ``twin`` to the main app."""
    app.add_typer(twin_app, name="twin")


def _progress(total: int, label: str):
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    return Progress(TextColumn(label), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                    console=err_console, transient=True)


def _specs(task_name: str, platform: str, split: str, count: Optional[int], cells: Optional[str], seed: int,
           distractors: int = 0):
    from ..errors import InputError
    from ..workcell import load_workcell
    from ..twin.sampler import sample_scenes
    from ..twin.tasks import get_task

    task = get_task(task_name)
    if cells is not None and cells != "all":
        raise InputError(f"--cells accepts only 'all', got {cells!r}")
    task.objects[0].split(split)  # validates the split name
    wc = load_workcell(platform)
    return task, sample_scenes(task, wc, split, count=count, all_cells=cells == "all", seed=seed,
                               distractors=distractors)


@twin_app.command()
@handle_errors
def demo(task: str = TASK, out: Path = typer.Option(..., "--out", help="demo dir to write"),
         platform: str = PLATFORM, sensor: str = SENSOR, json: bool = typer.Option(False, "--json")) -> None:
    """Write the task's scripted one-shot demo (demo.json, stream.npz, observation/, task.yaml)."""
    from ..twin.demo_writer import write_demo
    from ..twin.tasks import get_task

    model = sensor_model(sensor)
    res = write_demo(get_task(task), out, platform, model)
    summary = {"task": task, "sensor": sensor, "demo": str(res.path), "keyposes": res.keyposes,
               "sim_s": res.execution.sim_time}
    emit_summary(summary, json, f"wrote {res.path} ({res.keyposes} keyposes)")


@twin_app.command()
@handle_errors
def capture(task: str = TASK, out: Path = typer.Option(..., "--out", help="folder for the capture dirs"),
            count: Optional[int] = typer.Option(None, "--count", help="number of sampled scenes"),
            cells: Optional[str] = typer.Option(None, "--cells", help="'all': every grid cell x orientation"),
            split: str = typer.Option("id", "--split", help="id or ood instances"),
            seed: int = typer.Option(0, "--seed"), platform: str = PLATFORM, sensor: str = SENSOR,
            distractors: int = DISTRACTORS, json: bool = typer.Option(False, "--json")) -> None:
    """Render one capture dir (rgb, depth, camera, meta, gt, robot_state) per sampled scene."""
    from ..twin.groundtruth import write_capture_dir
    from ..twin.scene import build_scene

    model = sensor_model(sensor)
    task_obj, specs = _specs(task, platform, split, count, cells, seed, distractors)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    with _progress(len(specs), f"capture {task}") as bar:
        job = bar.add_task("", total=len(specs))
        for spec in specs:
            scene = build_scene(task_obj, spec.instances, spec.placement, platform=platform,
                                distractors=spec.distractors)
            name = f"{task}_{split}_{spec.index:04d}"
            write_capture_dir(scene, out / name, spec.meta(task_obj, platform, seed), model)
            written.append(name)
            bar.advance(job)
    emit_summary({"task": task, "split": split, "sensor": sensor, "distractors": distractors, "captures": len(written),
                  "out": str(out)}, json, f"wrote {len(written)} captures to {out}")


@twin_app.command()
@handle_errors
def oracle(task: str = TASK, split: str = typer.Option("id", "--split"),
           count: Optional[int] = typer.Option(None, "--count", help="sample N scenes instead of every cell"),
           seed: int = typer.Option(0, "--seed"), platform: str = PLATFORM,
           map_path: Optional[Path] = typer.Option(None, "--map", help="write the success-map PNG here (a new "
                                                   "file; default: no figure)"),
           unchanged: bool = typer.Option(False, "--unchanged", help="replay the demo unchanged (negative control)"),
           distractors: int = DISTRACTORS, json: bool = typer.Option(False, "--json")) -> None:
    """Execute the demo re-targeted with ground-truth poses over every grid cell (or N scenes)."""
    from ..twin.oracle import success_map, sweep

    if map_path is not None:
        new_file(map_path, "--map")  # before the sweep: fail in a second, not after minutes
    task_obj, specs = _specs(task, platform, split, count, None if count else "all", seed, distractors)
    with _progress(len(specs), f"oracle {task}") as bar:
        job = bar.add_task("", total=len(specs))
        report = sweep(task_obj, specs, unchanged=unchanged, platform=platform,
                       progress=lambda n: bar.advance(job, n))
    if map_path is not None:
        new_file(map_path, "--map").parent.mkdir(parents=True, exist_ok=True)
        success_map(report, task_obj, str(map_path))
    summary = report.to_json() | {"split": split, "map": None if map_path is None else str(map_path),
                                  "unchanged": unchanged, "distractors": distractors}
    if json:
        emit_json(summary)
    else:
        where = f"; map {map_path}" if map_path is not None else ""
        err_console.print(f"{task} ({split}): {report.succeeded}/{report.cells} = {report.rate:.1%}{where}")


@twin_app.command()
@handle_errors
def replay(dataset: Path = typer.Argument(..., help="a synthesized dataset dir"),
           captures: Optional[Path] = typer.Option(None, "--captures", help="folder of the capture dirs"),
           json: bool = typer.Option(False, "--json")) -> None:
    """Execute every accepted episode of a dataset in the twin scene of its capture."""
    from ..twin.replay import replay_dataset

    with _progress(0, "replay") as bar:
        job = bar.add_task("", total=None)
        report = replay_dataset(dataset, captures, progress=lambda i, n: bar.update(job, completed=i, total=n))
    doc = report.to_json()
    emit_summary(doc, json, f"replayed {doc['episodes']} episodes: {doc['succeeded']} succeeded ({doc['rate']:.1%})")
