"""``bidemosyn peer aloha ...``: gym-aloha's scenes, scripted demos, captures and replay (extra ``aloha``)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .common import emit_json, emit_summary, err_console, handle_errors

peer_app = typer.Typer(name="peer", help="Peer simulators: other projects' scenes and success checks.",
                       no_args_is_help=True, add_completion=False)
aloha_app = typer.Typer(name="aloha", help="gym-aloha's ALOHA tasks (insertion, transfer-cube); extra 'aloha'.",
                        no_args_is_help=True, add_completion=False)
peer_app.add_typer(aloha_app, name="aloha")

TASK = typer.Option(..., "--task", help="insertion or transfer-cube")


def register(app: typer.Typer) -> None:
    """Attach ``peer`` to the main app."""
    app.add_typer(peer_app, name="peer")


def _task(name: str):
    from ..peer.aloha.peer_import import peer_module
    from ..peer.aloha.tasks import get_peer_task

    task = get_peer_task(name)
    peer_module("tasks.sim")  # a missing extra fails here, naming 'aloha'
    return task


@aloha_app.command()
@handle_errors
def demo(task: str = TASK, out: Path = typer.Option(..., "--out", help="demo dir to write"),
         seed: int = typer.Option(0, "--seed", help="the peer sampler's seed of the demo scene"),
         json: bool = typer.Option(False, "--json")) -> None:
    """Write the scripted one-shot demo (demo.json, task.yaml, observation/) and execute it once in the peer."""
    from ..peer.aloha.demo_writer import write_demo

    res = write_demo(_task(task), out, seed)
    summary = {"task": task, "demo": str(res.path), "keyposes": res.keyposes,
               "peer_success": res.execution.success, "peer_reward": res.execution.max_reward}
    emit_summary(summary, json, f"wrote {res.path} ({res.keyposes} keyposes; peer reward {res.execution.max_reward})")


@aloha_app.command()
@handle_errors
def capture(task: str = TASK, count: int = typer.Option(..., "--count", min=1),
            seed: int = typer.Option(0, "--seed", help="sampler seed of the first capture (then +1 each)"),
            yaw_deg: float = typer.Option(0.0, "--yaw-deg", min=0.0, max=180.0, help="yaw uniform in ± this (deg)"),
            out: Path = typer.Option(..., "--out", help="folder of capture dirs to write"),
            json: bool = typer.Option(False, "--json")) -> None:
    """Capture dirs from the peer's own scene sampler (plus yaw), with gt.json for evaluation."""
    from ..peer.aloha.capture import write_captures

    t = _task(task)
    dirs = write_captures(t, out, count, seed, yaw_deg)
    summary = {"task": task, "captures": len(dirs), "out": str(out), "seed": seed, "yaw_deg": yaw_deg}
    emit_summary(summary, json, f"wrote {len(dirs)} captures into {out}")


@aloha_app.command()
@handle_errors
def replay(dataset: Path = typer.Argument(..., help="dataset dir written by bidemosyn synthesize"),
           captures: Path = typer.Option(..., "--captures", help="the capture dirs it was synthesized from"),
           demo: Optional[Path] = typer.Option(None, "--demo", help="the seed demo (default: dataset.json's first seed)"),
           json: bool = typer.Option(False, "--json")) -> None:
    """Execute every accepted episode in the peer's physics, beside the oracle and the unchanged demo."""
    from ..peer.aloha.peer_import import peer_module
    from ..peer.aloha.replay import replay as run

    peer_module("tasks.sim")
    report = run(dataset, captures, demo)
    if json:
        emit_json(report)
        return
    s, o, u = report["synthesized"], report["oracle"], report["unchanged"]
    err_console.print(f"{report['task']}: {report['accepted']}/{report['captures']} accepted; peer success: "
                      f"synthesized {s['success']}/{s['episodes']}, oracle {o['success']}/{o['scenes']}, "
                      f"unchanged demo {u['success']}/{u['scenes']}")
