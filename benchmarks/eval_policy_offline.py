"""Offline keypose errors of a trained run on DP3 datasets (integrated actions vs tcp_pose).

    PYTHONPATH=src python benchmarks/eval_policy_offline.py RUN_DIR DATASET [DATASET ...]
        [--weights ema|model] [--seed 0]

Make held-out synthetic sets with ``bidemosyn.policy.synthetic.write_synthetic_dp3`` (another
seed; a wider ``yaw_range`` for out-of-distribution yaw), or twin sets with ``bidemosyn twin
capture --split id|ood --seed S`` + ``bidemosyn synthesize`` (docs/policy.md, "Per-object frame").
"""

from __future__ import annotations

import argparse
import json


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("datasets", nargs="+")
    ap.add_argument("--weights", default="ema", choices=["ema", "model"])
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    import torch

    from bidemosyn.policy.data import load_episodes
    from bidemosyn.policy.evaluate import offline_errors
    from bidemosyn.policy.inference import Policy

    torch.set_num_threads(1)
    pol = Policy.load(args.run_dir, weights=args.weights)
    for ds in args.datasets:
        err = offline_errors(pol.model, load_episodes(ds), pol.config.policy.points, args.seed)
        print(json.dumps({"run": args.run_dir, "dataset": ds, **err.to_json()}))


if __name__ == "__main__":
    main()
