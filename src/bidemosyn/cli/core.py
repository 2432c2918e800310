"""Core sub-commands: version, doctor and deconstruct."""

from __future__ import annotations

from pathlib import Path

import typer

from .common import emit_json, err_console, handle_errors


def register(app: typer.Typer) -> None:
    @app.command()
    def version() -> None:
        """Print the bidemosyn version."""
        from .. import __version__

        typer.echo(__version__)

    @app.command()
    @handle_errors
    def doctor() -> None:
        """Check that this machine can render headless (EGL/Mesa) and plan (OMPL)."""
        from ..rendering import check_rendering

        check_rendering()
        import ompl  # noqa: F401

        err_console.print("[green]ok[/]: MuJoCo renders headless and OMPL imports")

    @app.command()
    @handle_errors
    def deconstruct(
        demo_dir: Path = typer.Argument(..., help="Demo dir holding demo.json."),
        json_out: bool = typer.Option(False, "--json", help="Print one JSON document on stdout."),
        spec: Path = typer.Option(None, "--spec", help="Task spec YAML (default: DEMO_DIR/task.yaml if present)."),
    ) -> None:
        """Split a one-shot demo into blocks and AEPs, labelled variable or invariant."""
        from ..deconstruct import deconstruct as run
        from ..demo import load_demo
        from ..deconstruct.collision_hook import collision_hook_for
        from ..taskspec import find_task_spec, load_task_spec

        demo = load_demo(demo_dir)
        task_spec = load_task_spec(spec) if spec else find_task_spec(demo_dir)
        hook, note = collision_hook_for(demo)
        if note:
            err_console.print(f"[dim]{note}[/]")
        deco = run(demo, spec=task_spec, collision_free=hook)
        if json_out:
            emit_json(deco.to_json())
            return
        from rich.table import Table

        table = Table(title=f"{demo.task}: {len(demo.keyposes)} keyposes, {len(deco.blocks)} blocks")
        for col in ("#", "kind", "label", "anchor", "keyposes", "AEPs", "rule"):
            table.add_column(col, overflow="fold")
        for b in deco.blocks:
            table.add_row(
                str(b.index), b.kind.value, b.label, b.anchor, f"{b.first}-{b.last}", str(len(b.aeps)), b.rule
            )
        from rich.console import Console

        Console().print(table)
