"""Training loop behind ``bidemosyn train``: AdamW, warm-up + cosine LR, EMA, atomic
checkpoints every ``checkpoint_every`` epochs, resume, a loss plot and ``train.json``.

RUN_DIR contents: ``checkpoint.pt`` (see checkpoint.py), ``train.json`` (config, per-epoch
losses, samples/s, wall time, offline keypose errors of the EMA policy on up to 64
training episodes) and ``loss.png``.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..console import err_console
from ..errors import InputError
from ._torch import require_torch
from .checkpoint import load_checkpoint, save_checkpoint
from .config import TrainConfig, auto_threads
from .data import load_episodes
from .evaluate import offline_errors

EVAL_EPISODES = 64


class TrainResult(NamedTuple):
    """What a run did (also written to ``train.json``)."""

    run_dir: Path
    epochs: int
    steps: int
    final_loss: float
    samples_per_s: float
    wall_s: float
    offline: dict


def _lr_lambda(warmup: int, total: int):
    def f(step: int) -> float:
        if step < warmup:
            return (step + 1) / (warmup + 1)
        prog = min(1.0, (step - warmup) / max(1, total - warmup))
        return 0.1 + 0.9 * 0.5 * (1 + math.cos(math.pi * prog))
    return f


def _plot(losses: list[float], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(np.arange(1, len(losses) + 1), losses)
    ax.set_yscale("log")
    ax.set_xlabel("epoch")
    ax.set_ylabel("Mahalanobis x0 loss (Eq. 3)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    tmp = path.with_name(path.stem + ".tmp.png")
    fig.savefig(tmp, dpi=100)
    plt.close(fig)
    tmp.replace(path)


def train(dataset: str | Path, run_dir: str | Path, cfg: TrainConfig, resume: bool = False,
          progress: bool = True, stop_at: int | None = None) -> TrainResult:
    """Train (or resume) a policy on a DP3 zarr dataset; returns the :class:`TrainResult`.

    ``stop_at`` ends this run after that epoch (checkpoint written, LR schedule still the
    one of ``cfg.epochs``), so a long schedule can run in slices continued with ``resume``.
    """
    torch = require_torch("bidemosyn train")
    from .ema import EMA
    from .model import BimanualDiffusionPolicy
    from .sampling import subsample

    if cfg.device == "cuda" and not torch.cuda.is_available():
        raise InputError("CUDA is not available on this machine; use --device cpu", field="device")
    threads = cfg.threads or auto_threads()
    torch.set_num_threads(threads)
    run_dir = Path(run_dir)
    episodes = load_episodes(dataset)
    K, E = episodes.horizon, len(episodes.state)
    dev = torch.device(cfg.device)

    torch.manual_seed(cfg.seed)
    model = BimanualDiffusionPolicy(cfg.policy, K).to(dev)
    state: dict = {}
    if resume:
        state = load_checkpoint(run_dir, map_location=cfg.device)
        saved = TrainConfig.from_json(state["train_config"])
        if saved.policy != cfg.policy:
            raise InputError(f"--resume must keep the checkpoint's policy config {saved.policy}", run_dir, "policy")
        if state["horizon"] != K:
            raise InputError(f"checkpoint predicts K={state['horizon']} keyposes, dataset has K={K}", run_dir, "horizon")
        model.load_state_dict(state["model"])
    else:
        model.fit_normalizer(episodes.points[..., :3], episodes.state, episodes.actions)
    ema = EMA(model, cfg.ema_decay)
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    B = min(cfg.batch_size, E)
    steps_per_epoch = math.ceil(E / B)
    sched = torch.optim.lr_scheduler.LambdaLR(opt, _lr_lambda(cfg.warmup_steps, cfg.epochs * steps_per_epoch))
    epoch0, step, losses, wall0 = 0, 0, [], 0.0
    if resume:
        ema.model.load_state_dict(state["ema"])
        opt.load_state_dict(state["optimizer"])
        sched.load_state_dict(state["scheduler"])
        epoch0, step, losses, wall0 = state["epoch"], state["step"], list(state["losses"]), state.get("train_s", 0.0)

    pts_all = torch.as_tensor(episodes.points[..., :3], device=dev)
    st_all = torch.as_tensor(episodes.state, device=dev)
    ac_all = torch.as_tensor(episodes.actions, device=dev)

    def payload(epoch: int, train_s: float) -> dict:
        return {"train_config": cfg.to_json(), "horizon": K, "model": model.state_dict(),
                "ema": ema.model.state_dict(), "optimizer": opt.state_dict(), "scheduler": sched.state_dict(),
                "epoch": epoch, "step": step, "losses": losses, "train_s": train_s, "task": episodes.task,
                "dataset": str(episodes.path)}

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    stop = cfg.epochs if stop_at is None else max(epoch0, min(cfg.epochs, stop_at))
    t_start, samples = time.perf_counter(), 0
    log_every = max(1, cfg.epochs // 10)
    columns = [TextColumn("[bold]train[/] {task.description}"), BarColumn(), MofNCompleteColumn(),
               TimeRemainingColumn(), TextColumn("loss {task.fields[loss]}")]
    with Progress(*columns, console=err_console, disable=not progress, transient=False) as bar:
        task = bar.add_task(f"{cfg.policy.policy} on {E} episodes", total=cfg.epochs, completed=epoch0, loss="-")
        for epoch in range(epoch0, stop):
            model.train()
            gen = torch.Generator().manual_seed(cfg.seed * 1_000_003 + epoch)
            gen_dev = torch.Generator(device=dev).manual_seed(cfg.seed * 1_000_003 + epoch)
            perm = torch.randperm(E, generator=gen).to(dev)
            total = 0.0
            for i in range(steps_per_epoch):
                idx = perm[i * B:(i + 1) * B]
                pts = subsample(pts_all[idx], cfg.policy.points, gen_dev)
                loss = model.loss(pts, st_all[idx], ac_all[idx], gen_dev, full_points=pts_all[idx])
                opt.zero_grad(set_to_none=True)
                loss.backward()
                torch.nn.utils.clip_grad_norm_(model.parameters(), cfg.grad_clip)
                opt.step()
                sched.step()
                ema.update(model, step)
                step += 1
                samples += len(idx)
                total += float(loss.detach()) * len(idx)
            losses.append(total / E)
            bar.update(task, advance=1, loss=f"{losses[-1]:.4f}")
            if progress and not err_console.is_terminal and (epoch + 1) % log_every == 0:
                # a log file shows no live bar: one plain line per tenth of the run
                err_console.print(f"train epoch {epoch + 1}/{cfg.epochs} loss {losses[-1]:.4f} "
                                  f"{samples / max(time.perf_counter() - t_start, 1e-9):.1f} samples/s", highlight=False)
            if (epoch + 1) % cfg.checkpoint_every == 0 and epoch + 1 < stop:
                save_checkpoint(run_dir, payload(epoch + 1, wall0 + time.perf_counter() - t_start))
    wall = time.perf_counter() - t_start
    train_s = wall0 + wall
    save_checkpoint(run_dir, payload(stop, train_s))

    sel = np.random.default_rng(cfg.seed).permutation(E)[:EVAL_EPISODES]
    offline = offline_errors(ema.model, episodes.subset(np.sort(sel)), cfg.policy.points, cfg.seed, cfg.device).to_json()
    sps = samples / wall if wall > 0 and samples else 0.0
    if losses:
        _plot(losses, run_dir / "loss.png", f"{cfg.policy.policy}: {episodes.task} ({E} episodes)")
    report = {"format": "bidemosyn.train/1", "config": cfg.to_json(), "task": episodes.task,
              "dataset": str(episodes.path), "episodes": E, "horizon": K, "epochs": cfg.epochs, "epochs_done": stop, "steps": step,
              "resumed_from_epoch": epoch0 if resume else None, "losses": losses,
              "samples_per_s": sps, "threads": threads, "wall_s": wall, "train_s_total": train_s,
              "offline_train_errors": offline, "checkpoint": str(run_dir / "checkpoint.pt"),
              "loss_plot": str(run_dir / "loss.png")}
    tmp = run_dir / "train.json.tmp"
    tmp.write_text(json.dumps(report, indent=2))
    tmp.replace(run_dir / "train.json")
    return TrainResult(run_dir, stop, step, losses[-1] if losses else float("nan"), sps, wall, offline)
