"""``bidemosyn quickstart``: the main job on the embedded default.

It runs every stage that this version provides, in order, and prints a summary. Stages
that are not available yet are listed as such rather than faked.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

import typer

from .cli_common import err_console, handle_errors


def register(app: typer.Typer) -> None:
    @app.command()
    @handle_errors
    def quickstart(
        task: str = typer.Option("pouring", help="Task of the twin to run."),
        out: Path = typer.Option(Path("runs/quickstart"), help="Output folder."),
    ) -> None:
        """Run the main job: demo -> deconstruction -> (captures -> synthesis -> replay)."""
        from .deconstruct import deconstruct
        from .demo import load_demo, save_demo
        from .rendering import check_rendering

        check_rendering()
        out.mkdir(parents=True, exist_ok=True)
        demo = load_demo(Path(str(files("bidemosyn") / "examples" / "pouring_sketch")))
        save_demo(demo, out / "demo")
        deco = deconstruct(demo)
        variable = sum(b.label == "variable" for b in deco.blocks)
        err_console.print(
            f"[bold]{task}[/]: demo with {len(demo.keyposes)} keyposes -> {len(deco.blocks)} blocks "
            f"({variable} variable) written to {out / 'demo'}"
        )
        err_console.print("[yellow]twin captures, synthesis and replay are not in this version yet[/]")
