"""``bidemosyn synthesize``."""

from __future__ import annotations

from pathlib import Path

import typer

from .common import emit_json, err_console, handle_errors


def register(app: typer.Typer) -> None:
    @app.command()
    @handle_errors
    def synthesize(
        demo: list[Path] = typer.Option(..., "--demo", help="Seed demo dir; repeat for few-shot synthesis."),
        captures: Path = typer.Option(..., "--captures", help="Folder of capture dirs."),
        out: Path = typer.Option(..., "--out", help="Dataset dir to write."),
        formats: str = typer.Option("zarr,lerobot,hdf5", "--formats", help="Comma-separated: zarr, lerobot, hdf5."),
        workers: int = typer.Option(1, "--workers", min=1, help="Worker processes."),
        lam: float = typer.Option(1.0, "--lambda", help="λ of Eq. 12 (instance offsets)."),
        resume: bool = typer.Option(False, "--resume", help="Continue an interrupted run in --out."),
        no_align: bool = typer.Option(False, "--no-align", help="Ablation: replay the demo unchanged."),
        segmenter: str = typer.Option(None, "--segmenter", help="Perception backend (default: the task spec's)."),
        points: int = typer.Option(1024, "--points", help="Points per episode cloud."),
        seed: int = typer.Option(0, "--seed", help="Seed of every random choice."),
        json_out: bool = typer.Option(False, "--json", help="Print report.json on stdout."),
    ) -> None:
        """One demo plus many captures in, a validated dataset out."""
        from ..synthesize import SynthesisConfig
        from ..synthesize import synthesize as run

        try:
            config = SynthesisConfig(lam=lam, align=not no_align, points=points, seed=seed, segmenter=segmenter)
        except ValueError as exc:
            from ..errors import InputError

            raise InputError(str(exc), field="--lambda/--points") from None
        report = run(
            demo, captures, out, formats=[f.strip() for f in formats.split(",") if f.strip()],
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
