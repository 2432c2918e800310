"""``bidemosyn train``: train a bimanual diffusion policy on a DP3 zarr dataset."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .common import emit_json, err_console, handle_errors


def register(app: typer.Typer) -> None:
    @app.command()
    @handle_errors
    def train(
        dataset: Path = typer.Option(..., "--dataset", help="Dataset dir holding zarr/data.zarr (or the .zarr itself)."),
        policy: str = typer.Option("dp3", "--policy", help="dp3 | equibot"),
        out: Path = typer.Option(..., "--out", help="Run dir: checkpoint.pt, train.json, loss.png."),
        epochs: Optional[int] = typer.Option(None, "--epochs", help="Total epochs (default: fast = 150 for 1000 "
                                             "demos, more for fewer, up to 1000; paper = 500)."),
        device: str = typer.Option("cpu", "--device", help="cpu | cuda"),
        seed: int = typer.Option(0, "--seed"),
        points: Optional[int] = typer.Option(None, "--points", help="Points per cloud (default: the schedule's)."),
        batch_size: Optional[int] = typer.Option(None, "--batch-size", help="Default: the schedule's."),
        schedule: str = typer.Option("fast", "--schedule", help="fast (2-core CPU, <= 30 min for 1000 demos) | paper"),
        rho: float = typer.Option(0.5, "--rho", help="Coordination strength of the noise covariance, in [0, 1]."),
        frame: str = typer.Option("objects", "--frame", help="EquiBot canonical frame: objects | sim3 | gravity | translation."),
        objects: int = typer.Option(2, "--objects", help="Objects in the cloud (EquiBot --frame objects)."),
        rotations: str = typer.Option("steps", "--rotations", help="EquiBot objects: orientations as steps | start."),
        extents: bool = typer.Option(False, "--extents", help="EquiBot objects: feed the objects' extents."),
        object_yaw: bool = typer.Option(False, "--object-yaw", help="EquiBot objects: each object's own yaw "
                                        "(principal axis) for its keyposes; needs --rotations start."),
        anchors: str = typer.Option("own", "--anchors", help="EquiBot objects: keypose anchors own (start pose, "
                                    "own object) | all (also the other arm's object and the objects' tops)."),
        clamp_invariants: float = typer.Option(0.0, "--clamp-invariants", help="EquiBot objects: clip the "
                                               "standardised invariants to +-Z training std (0 = off)."),
        threads: int = typer.Option(0, "--threads", help="torch CPU threads (0 = the cores not busy, >= 1)."),
        resume: bool = typer.Option(False, "--resume", help="Continue RUN_DIR/checkpoint.pt up to --epochs."),
        stop_at: Optional[int] = typer.Option(None, "--stop-at", help="End this run after epoch N (continue with --resume)."),
        json_out: bool = typer.Option(False, "--json", help="Print the result as one JSON document."),
    ) -> None:
        """Train a DP3- or EquiBot-style policy that predicts the K keyposes of both arms."""
        from dataclasses import replace

        from ..policy.checkpoint import load_checkpoint
        from ..policy.config import PolicyConfig, TrainConfig, epochs_for, schedule_defaults
        from ..policy.data import count_episodes
        from ..policy.train import train as run_train

        if resume:
            saved = TrainConfig.from_json(load_checkpoint(out)["train_config"])
            cfg = replace(saved, epochs=epochs or saved.epochs, device=device, threads=threads)
        else:
            d = schedule_defaults(schedule, policy)
            pcfg = PolicyConfig(policy=policy, points=points or d["points"], encoder_hidden=d["encoder_hidden"], rho=rho,
                                frame=frame, objects=objects, rotations=rotations, extents=extents,
                                object_yaw=object_yaw, anchors=anchors,
                                clamp_invariants=clamp_invariants)
            cfg = TrainConfig(epochs=epochs or epochs_for(schedule, policy, count_episodes(dataset)), batch_size=batch_size or d["batch_size"], seed=seed,
                              device=device, threads=threads, policy=pcfg)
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
