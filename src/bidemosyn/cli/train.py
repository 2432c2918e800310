"""``bidemosyn train``: train a bimanual diffusion policy on a DP3 zarr dataset."""

from __future__ import annotations

from pathlib import Path
from collections.abc import Callable
from typing import Any, Optional

import typer

from ..errors import InputError, UnknownNameError
from ..policy.config import PolicyConfig, TrainConfig
from .common import emit_json, err_console, handle_errors
from .options import FIELDS, config_options

SCHEDULE = "the schedule's"
EPOCHS = "the schedule's: fast = 150 for 1000 demos, more for fewer, up to 1000; paper = 500"


def register(app: typer.Typer) -> None:
    @app.command()
    @handle_errors
    @config_options(TrainConfig, "train_fields", exclude=("policy",), unset={"epochs": EPOCHS, "batch_size": SCHEDULE})
    @config_options(PolicyConfig, "policy_fields", unset={"points": SCHEDULE, "encoder_hidden": SCHEDULE})
    def train(
        ctx: typer.Context,
        dataset: Path = typer.Option(..., "--dataset", help="Dataset dir holding zarr/data.zarr (or the .zarr itself)."),
        out: Path = typer.Option(..., "--out", help="Run dir: checkpoint.pt, train.json, loss.png."),
        schedule: str = typer.Option("fast", "--schedule", help="fast (2-core CPU, <= 30 min for 1000 demos) | paper"),
        train_fields: dict[str, Any] = FIELDS,
        policy_fields: dict[str, Any] = FIELDS,
        resume: bool = typer.Option(False, "--resume", help="Continue RUN_DIR/checkpoint.pt (its config) up to "
                                    "--epochs; of the config options only --epochs, --device and --threads may "
                                    "change, any other given with a different value is refused."),
        stop_at: Optional[int] = typer.Option(None, "--stop-at", help="End this run after epoch N (continue with --resume)."),
        json_out: bool = typer.Option(False, "--json", help="Print the result as one JSON document."),
    ) -> None:
        """Train a DP3- or EquiBot-style policy that predicts the K keyposes of both arms."""
        from dataclasses import replace

        from ..policy.checkpoint import load_checkpoint
        from ..policy.config import epochs_for, schedule_defaults
        from ..policy.data import count_episodes
        from ..policy.train import train as run_train

        epochs = train_fields["epochs"]
        if stop_at is not None and stop_at < 1:
            raise InputError(f"expected an epoch >= 1, got {stop_at}", field="--stop-at")
        if out.exists() and not out.is_dir():
            raise InputError("is a file; --out takes a run folder (new, or the run to --resume)", out)
        if resume:
            state = load_checkpoint(out)
            saved = TrainConfig.from_json(state["train_config"])
            _refuse_conflicts(ctx, saved, state, dataset, train_fields, policy_fields)
            cfg = _named(lambda: replace(saved, epochs=saved.epochs if epochs is None else epochs,
                                         device=train_fields["device"], threads=train_fields["threads"]))
        else:
            d = _named(lambda: schedule_defaults(schedule, policy_fields["policy"]))
            if epochs is None:
                d["epochs"] = epochs_for(schedule, policy_fields["policy"], count_episodes(dataset))
            pcfg = _named(lambda: PolicyConfig(**_or_schedule(policy_fields, d)))
            cfg = _named(lambda: TrainConfig(**_or_schedule(train_fields, d), policy=pcfg))
        err_console.print(f"training {cfg.policy.policy} ({cfg.policy.points} points, batch {cfg.batch_size}, "
                          f"{cfg.epochs} epochs, {cfg.device}) -> {out}", highlight=False)
        res = run_train(dataset, out, cfg, resume=resume, stop_at=stop_at)
        summary = {"run_dir": str(res.run_dir), "epochs_done": res.epochs, "epochs": cfg.epochs, "steps": res.steps,
                   "final_loss": res.final_loss, "samples_per_s": res.samples_per_s, "wall_s": res.wall_s,
                   "offline_train_errors": res.offline}
        if json_out:
            emit_json(summary)
        else:
            err_console.print(
                f"done: {res.steps} steps, loss {res.final_loss:.4f}, {res.samples_per_s:.0f} samples/s; "
                f"train-set keypose error {res.offline['position_m'] * 1000:.1f} mm / "
                f"{res.offline['rotation_rad']:.3f} rad -> {res.run_dir}", highlight=False)


RESUMABLE = ("epochs", "device", "threads")
"""The settings a resumed run may change; every other one is the checkpoint's."""


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def _named(build: Callable[[], Any]) -> Any:
    """``build()``, with an :class:`InputError` about a config field re-raised naming its
    command-line option (``field 'batch_size'`` -> ``--batch-size``)."""
    try:
        return build()
    except InputError as exc:
        if exc.field is None or exc.path is not None:
            raise
        msg = str(exc).split(": ", 1)[-1]
        raise InputError(msg, field=_flag(exc.field)) from None
    except UnknownNameError as exc:
        raise InputError(str(exc), field=_flag(exc.kind)) from None


def _refuse_conflicts(ctx: typer.Context, saved: TrainConfig, state: dict[str, Any], dataset: Path,
                      train_fields: dict[str, Any], policy_fields: dict[str, Any]) -> None:
    """With ``--resume``: an error naming the first option given on the command line whose
    value differs from the run being resumed (its checkpoint's config and dataset)."""
    from ..policy.data import zarr_path

    def given(name: str) -> bool:
        source = ctx.get_parameter_source(name)
        return source is not None and source.name == "COMMANDLINE"

    if given("schedule"):
        raise InputError("a resumed run keeps its checkpoint's settings; --schedule applies to a new run only "
                         "(leave it out, or train into a new --out)", field="--schedule")
    stored = state.get("dataset")  # as given then: comparable only where it still names a dataset from here
    if stored and Path(stored).is_dir() and zarr_path(dataset).resolve() != Path(stored).resolve():
        raise InputError(f"the run being resumed trained on {stored}, not {zarr_path(dataset)}; give that "
                         "--dataset, or train into a new --out", field="--dataset")
    for values, config in ((train_fields, saved), (policy_fields, saved.policy)):
        for name, value in values.items():
            if name in RESUMABLE or not given(name) or value == getattr(config, name):
                continue
            raise InputError(f"{value!r} conflicts with the run being resumed, which has {getattr(config, name)!r}; "
                             f"leave {_flag(name)} out to continue it, or train into a new --out", field=_flag(name))


def _or_schedule(values: dict[str, Any], schedule: dict[str, Any]) -> dict[str, Any]:
    """The options' values, the schedule's where an option was left unset (None)."""
    return {k: schedule[k] if v is None and k in schedule else v for k, v in values.items()}
