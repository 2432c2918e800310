"""Robot figures: IK, trajectory validation and planning times on every platform.

    MUJOCO_GL=egl PYTHONPATH=src python benchmarks/bench_robot.py [--samples 1000] [--seed 0]

Prints one row per platform (primary, humanoid, and the Panda pair from the
``example-robot-data`` wheel when installed) against the targets of docs/robot.md:
IK median <= 0.5 ms and >= 99 % success (1 mm, 0.5 deg, seeded from home); an 8-keypose
dual-arm validation <= 10 ms when the straight paths are free; planning <= 100 ms median
on blocked scenes. Timings are wall-clock medians on this machine; the 1-minute load
average is printed too, since a shared machine inflates them.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

from bidemosyn.robot import run_check


def _platforms(tmp: Path) -> list[tuple[str, object]]:
    out: list[tuple[str, object]] = [("primary", "primary"), ("humanoid", "humanoid")]
    try:
        from bidemosyn.workcell import resolve_workcell

        out.append(("panda-pair (example-robot-data)", resolve_workcell("panda-pair")))
    except Exception as exc:  # the extra is optional
        print(f"skipping the Panda pair: {exc}", file=sys.stderr)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--samples", type=int, default=1000, help="IK targets (trajectories and scenes: samples // 10)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    print(f"load average (1 min) at start: {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    header = f"{'platform':34s} {'IK ok':>7s} {'IK ms':>7s} {'valid ms':>9s} {'plan ms':>8s} {'plan ok':>8s} {'cases':>13s} {'s':>5s}"
    print(header)
    print("-" * len(header))
    with tempfile.TemporaryDirectory() as tmp:
        for name, source in _platforms(Path(tmp)):
            t0 = time.perf_counter()
            r = run_check(source, samples=args.samples, seed=args.seed)
            cases = f"{r.n_ik}/{r.n_validate}/{r.n_plan}"
            print(
                f"{name:34s} {r.ik_success:7.1%} {r.ik_ms_median:7.3f} {r.validate_ms_median:9.2f} "
                f"{r.plan_ms_median:8.1f} {r.plan_success:8.1%} {cases:>13s} {time.perf_counter() - t0:5.1f}"
            )
    print("targets:                           >= 99%  <= 0.5   <= 10     <= 100")
    print(f"load average (1 min) at end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
