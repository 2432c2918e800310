"""Policy benchmark: training throughput, inference latency, projected training time.

    PYTHONPATH=src python benchmarks/bench_policy.py [--schedule fast|paper]
        [--steps 10] [--calls 30] [--policies dp3,equibot] [--json]

For each policy at the schedule's defaults: optimiser steps on a synthetic DP3 batch with
``torch.set_num_threads(2)`` (samples/s, median of timed steps after 2 warm-up steps),
then ``Policy.predict`` latency with ``torch.set_num_threads(1)`` (median ms per call, 8
DDIM steps; wall time and the calling thread's CPU time, which is what a call costs on a
core of its own), and the projected wall time of the default epochs on 1000 demos.
The machine's 2 cores may be shared: run it on a quiet machine, and read the load average
printed with the figures.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path


def bench(policy: str, schedule: str, steps: int, calls: int, tmp: Path, threads: int = 2) -> dict:
    import torch

    from bidemosyn.policy.config import PolicyConfig, TrainConfig, schedule_defaults
    from bidemosyn.policy.data import load_episodes
    from bidemosyn.policy.inference import Policy
    from bidemosyn.policy.model import BimanualDiffusionPolicy
    from bidemosyn.policy.sampling import subsample
    from bidemosyn.policy.synthetic import write_synthetic_dp3

    d = schedule_defaults(schedule, policy)
    cfg = TrainConfig(epochs=d["epochs"], batch_size=d["batch_size"],
                      policy=PolicyConfig(policy=policy, points=d["points"], encoder_hidden=d["encoder_hidden"]))
    ds = tmp / "ds"
    if not ds.exists():
        write_synthetic_dp3(ds, episodes=128, points=1024, seed=0)
    eps = load_episodes(ds)
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    model = BimanualDiffusionPolicy(cfg.policy, eps.horizon)
    model.fit_normalizer(eps.points[..., :3], eps.state, eps.actions)
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.lr)
    g = torch.Generator().manual_seed(0)
    pts_all, st_all, ac_all = (torch.as_tensor(x) for x in (eps.points[..., :3], eps.state, eps.actions))
    times = []
    for i in range(steps + 2):
        idx = torch.randint(0, len(eps.state), (cfg.batch_size,), generator=g)
        t0 = time.perf_counter()
        pts = subsample(pts_all[idx], cfg.policy.points, g)
        loss = model.loss(pts, st_all[idx], ac_all[idx], g, full_points=pts_all[idx])  # as train.py
        opt.zero_grad()
        loss.backward()
        opt.step()
        if i >= 2:
            times.append(time.perf_counter() - t0)
    step_s = statistics.median(times)
    sps = cfg.batch_size / step_s
    torch.set_num_threads(1)
    model.eval()
    pol = Policy(model, cfg, eps.horizon, eps.task, ds)
    lat, cpu = [], []
    for i in range(calls + 3):
        t0, c0 = time.perf_counter(), time.thread_time()
        pol.predict(eps.points[i % len(eps.points)], eps.state[i % len(eps.state)], seed=i)
        if i >= 3:
            lat.append((time.perf_counter() - t0) * 1000)
            cpu.append((time.thread_time() - c0) * 1000)
    return {"policy": policy, "schedule": schedule, "train_threads": threads, "points": cfg.policy.points, "batch_size": cfg.batch_size,
            "encoder_hidden": cfg.policy.encoder_hidden, "epochs": cfg.epochs,
            "params": sum(p.numel() for p in model.parameters()), "step_ms": step_s * 1000,
            "samples_per_s": sps, "projected_1000_demos_min": 1000 * cfg.epochs / sps / 60,
            "infer_ms_median": statistics.median(lat), "infer_ms_p90": sorted(lat)[int(0.9 * (len(lat) - 1))],
            "infer_cpu_ms_median": statistics.median(cpu)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--schedule", default="fast", choices=["fast", "paper"])
    ap.add_argument("--policies", default="dp3,equibot")
    ap.add_argument("--steps", type=int, default=10)
    ap.add_argument("--calls", type=int, default=30)
    ap.add_argument("--threads", type=int, default=2, help="torch threads for the training steps")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for policy in args.policies.split(","):
            rows.append(bench(policy, args.schedule, args.steps, args.calls, Path(tmp), args.threads))
    load = os.getloadavg()
    if args.json:
        print(json.dumps({"rows": rows, "loadavg": load}))
        return
    print(f"load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} cores")
    print(f"{'policy':8} {'sched':5} {'pts':>5} {'batch':>5} {'hid':>4} {'params':>8} {'step ms':>8} "
          f"{'samples/s':>9} {'1000 demos':>11} {'infer ms (p90)':>15} {'infer CPU ms':>12}")
    for r in rows:
        print(f"{r['policy']:8} {r['schedule']:5} {r['points']:5d} {r['batch_size']:5d} {r['encoder_hidden']:4d} "
              f"{r['params']:8d} {r['step_ms']:8.0f} {r['samples_per_s']:9.0f} "
              f"{r['projected_1000_demos_min']:7.1f} min {r['infer_ms_median']:7.1f} ({r['infer_ms_p90']:.1f}) "
              f"{r['infer_cpu_ms_median']:12.1f}")


if __name__ == "__main__":
    main()
