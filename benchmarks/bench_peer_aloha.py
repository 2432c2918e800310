"""bidemosyn on gym-aloha's tasks, judged by the peer's own reward (extra ``aloha``).

For each task (insertion, transfer-cube) and each yaw range (0: the peer's sampler as is;
20: plus a yaw uniform in ±20 degrees), through the CLI:

1. ``bidemosyn peer aloha demo --task T --out ROOT/T/demo`` (sampler seed 0);
2. ``bidemosyn peer aloha capture --task T --count N --seed S --yaw-deg Y --out ROOT/T/yawY/captures``
   (S = 1000 without yaw, 2000 with yaw: scenes other than the demo's);
3. ``bidemosyn synthesize --demo DEMO --captures DIR --out DS --workers 1``: acceptance and
   the rejections of report.json;
4. ``bidemosyn peer aloha replay DS --captures DIR --json``: the peer's success of the
   synthesized episodes, the oracle and the unchanged demo on the same scenes.

    MUJOCO_GL=egl OPENBLAS_NUM_THREADS=1 python benchmarks/bench_peer_aloha.py --root ROOT [--count 30]

Writes ROOT/results.json (merged with the runs already there, one row per task and yaw) and prints one line per run; targets: acceptance >= 90 %,
synthesized success >= 95 % of the oracle's on the accepted scenes, unchanged demo <= 10 %.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

TASKS = ("insertion", "transfer-cube")
YAWS = (0.0, 20.0)


def cli(*args: str) -> dict:
    cmd = [sys.executable, "-m", "bidemosyn", *args, "--json"]
    out = subprocess.run(cmd, check=True, stdout=subprocess.PIPE, text=True, env={**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")})
    return json.loads(out.stdout)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", type=Path, required=True)
    ap.add_argument("--count", type=int, default=30)
    ap.add_argument("--tasks", default=",".join(TASKS))
    ap.add_argument("--yaws", default=",".join(str(y) for y in YAWS))
    args = ap.parse_args()
    path = args.root / "results.json"
    results = [r for r in (json.loads(path.read_text()) if path.is_file() else [])]
    for task in args.tasks.split(","):
        demo = args.root / task / "demo"
        if not (demo / "demo.json").is_file():
            cli("peer", "aloha", "demo", "--task", task, "--out", str(demo))
        for yaw in (float(y) for y in args.yaws.split(",")):
            run = args.root / task / f"yaw{yaw:g}"
            caps, ds = run / "captures", run / "dataset"
            if not caps.is_dir():
                cli("peer", "aloha", "capture", "--task", task, "--count", str(args.count),
                    "--seed", str(2000 if yaw else 1000), "--yaw-deg", str(yaw), "--out", str(caps))
            shutil.rmtree(ds, ignore_errors=True)
            t0 = time.perf_counter()
            syn = cli("synthesize", "--demo", str(demo), "--captures", str(caps), "--out", str(ds), "--workers", "1")
            syn_s = time.perf_counter() - t0
            report = json.loads((ds / "report.json").read_text())
            rep = cli("peer", "aloha", "replay", str(ds), "--captures", str(caps))
            (run / "replay.json").write_text(json.dumps(rep, indent=1))  # per capture: rewards of the three plans
            row = {"task": task, "yaw_deg": yaw, "captures": syn["captures"], "accepted": syn["accepted"],
                   "accept_rate": syn["accept_rate"], "rejected": report.get("rejected", {}), "synthesize_s": round(syn_s, 1),
                   "synthesized": rep["synthesized"], "oracle": rep["oracle"], "unchanged": rep["unchanged"],
                   "synthesized_over_oracle": rep["synthesized_over_oracle"]}
            results = [r for r in results if (r["task"], r["yaw_deg"]) != (task, yaw)] + [row]
            print(f"{task} yaw ±{yaw:g}: accepted {syn['accepted']}/{syn['captures']}; peer success synthesized "
                  f"{rep['synthesized']['success']}/{rep['synthesized']['episodes']}, oracle {rep['oracle']['success']}/"
                  f"{rep['oracle']['scenes']} (on accepted {rep['oracle']['rate_on_accepted']}), unchanged "
                  f"{rep['unchanged']['success']}/{rep['unchanged']['scenes']}; rejected {row['rejected']}", flush=True)
            path.write_text(json.dumps(results, indent=1))  # after every run: a later failure keeps it


if __name__ == "__main__":
    main()
