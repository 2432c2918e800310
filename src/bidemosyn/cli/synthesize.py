"""``bidemosyn synthesize``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from ..dataset.writer import WriterConfig
from ..synthesize.config import SynthesisConfig
from .common import emit_json, err_console, handle_errors
from .options import FIELDS, config_options


def register(app: typer.Typer) -> None:
    @app.command()
    @handle_errors
    @config_options(WriterConfig, "writer", only=("formats",))
    @config_options(SynthesisConfig, "synthesis", flags={"lam": "--lambda"})
    def synthesize(
        demo: list[Path] = typer.Option(..., "--demo", help="Seed demo dir; repeat for few-shot synthesis."),
        captures: Path = typer.Option(..., "--captures", help="Folder of capture dirs."),
        out: Path = typer.Option(..., "--out", help="Dataset dir to write."),
        writer: dict[str, Any] = FIELDS,
        workers: int = typer.Option(1, "--workers", min=1, help="Worker processes."),
        synthesis: dict[str, Any] = FIELDS,
        resume: bool = typer.Option(False, "--resume", help="Continue an interrupted run in --out."),
        json_out: bool = typer.Option(False, "--json", help="Print report.json on stdout."),
    ) -> None:
        """One demo plus many captures in, a validated dataset out."""
        from ..synthesize import synthesize as run

        WriterConfig(formats=writer["formats"])  # an empty or unknown --formats fails here, before any work
        try:
            config = SynthesisConfig(**synthesis)
        except ValueError as exc:
            from ..errors import InputError

            raise InputError(str(exc)) from None
        report = run(
            demo, captures, out, formats=writer["formats"],
            workers=workers, resume=resume, config=config, progress=True,
        )
        doc = report.to_json()
        if json_out:
            emit_json(doc)
        else:
            err_console.print(
                f"{doc['accepted']}/{doc['captures']} captures accepted in {doc['wall_s']:.1f} s "
                f"({doc['accepted'] / max(doc['wall_s'], 1e-9):.1f} demos/s) -> {out}"
            )
