"""``bidemosyn twin eval``: a policy (or the training-free baseline) in re-placed twin scenes."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .common import emit_json, err_console, handle_errors


def register(app: typer.Typer) -> None:
    """Add ``eval`` to the ``twin`` sub-app (which must be registered first)."""
    from .twin import DISTRACTORS, EVAL_SENSOR, twin_app

    @twin_app.command("eval")
    @handle_errors
    def eval_(
        checkpoint: Optional[Path] = typer.Option(None, "--checkpoint", help="RUN_DIR of `bidemosyn train`."),
        task: str = typer.Option(..., "--task", help="Twin task."),
        trials: int = typer.Option(30, "--trials", min=1),
        split: str = typer.Option("id", "--split", help="id or ood instances."),
        seed: int = typer.Option(0, "--seed"),
        platform: str = typer.Option("primary", "--platform", help="primary or humanoid (or a workcell path)."),
        sensor: str = EVAL_SENSOR,
        distractors: int = DISTRACTORS,
        baseline: Optional[str] = typer.Option(None, "--baseline", help="'align': perceive, align and execute, no policy."),
        demo: Optional[Path] = typer.Option(None, "--demo", help="Demo dir for --baseline align."),
        json_out: bool = typer.Option(False, "--json"),
    ) -> None:
        """Success rate and failure types over --trials sampled scenes."""
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

        from ..errors import InputError
        from ..evaluation.trials import align_baseline, policy_predictor, run_trials, summary
        from .twin import sensor_model

        model = sensor_model(sensor)

        if baseline is None:
            if checkpoint is None:
                raise InputError("give --checkpoint RUN_DIR (or --baseline align --demo DEMO_DIR)", field="--checkpoint")
            predictor = policy_predictor(checkpoint)
        elif baseline == "align":
            if demo is None:
                raise InputError("--baseline align needs --demo DEMO_DIR", field="--demo")
            predictor = align_baseline(demo)
        else:
            raise InputError(f"unknown baseline {baseline!r}; valid: align", field="--baseline")
        with Progress(f"eval {task}", BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(), console=err_console) as bar:
            job = bar.add_task("", total=trials)
            outcomes = run_trials(task, predictor, trials=trials, split=split, seed=seed, platform=platform,
                                  sensor=model, distractors=distractors, progress=lambda: bar.advance(job))
        doc = summary(task, split, outcomes)
        if json_out:
            emit_json(doc)
            return
        err_console.print(f"{task} ({split}, {platform}): {doc['succeeded']}/{doc['trials']} = {doc['rate']:.1%}")
        for o in outcomes:
            if not o.success:
                err_console.print(f"  trial {o.trial}: {o.failure} ({o.detail})", highlight=False)
