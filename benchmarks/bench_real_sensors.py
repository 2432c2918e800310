"""The real-sensor figures of docs/results.md (*Real sensors*) in one table: per sensor, task
and split, with ``--distractors`` objects in every capture, perception (the metric of
``bench_perception_twin.py``: clean and with 20 % of each object occluded) and synthesis
(``eval_synthesis.py``: accepted, and replayed successfully in the twin) against the
targets of the real-sensor work (:class:`Targets`).

Each sensor gets its own folders under ``--root``: ``perception_<sensor>_d<N>`` (the
perception bench's demos and captures, ``--perception-count`` id and ood captures per task)
and ``synthesis_<sensor>_d<N>`` (``--id-count`` id and ``--ood-count`` ood captures per task);
existing folders are reused. The table is printed as Markdown and written with its figures
to ``<root>/real_sensors.json``.

    MUJOCO_GL=egl OPENBLAS_NUM_THREADS=1 python benchmarks/bench_real_sensors.py --root DIR \\
        [--sensors d435,stereo] [--distractors 3] [--perception-count 10] [--id-count 20] [--ood-count 12]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import asdict, dataclass
from pathlib import Path

import bench_perception_twin as perception_bench
import eval_synthesis


@dataclass(frozen=True)
class Targets:
    """The targets each row is held to (units in the names)."""

    pos_mm_median: float = 3.0
    pos_mm_p95: float = 8.0
    rot_deg_median: float = 2.0
    rot_deg_p95: float = 5.0
    flip_pct: float = 0.5
    occluded_pos_mm_p95: float = 15.0  # or a rejection: the accepted estimates' p95
    accept_rate: float = 0.90
    replay_rate: float = 0.97


def _met(row: dict, t: Targets) -> list[str]:
    """The names of the targets ``row`` misses (NaN figures, no estimate at all, miss)."""
    def over(value: float, limit: float) -> bool:
        return not (value <= limit)  # NaN misses too

    clean, occ, syn = row["clean"], row["occluded"], row["synthesis"]
    misses = [name for name, value, limit in (
        ("position median", clean["pos_mm_median"], t.pos_mm_median), ("position p95", clean["pos_mm_p95"], t.pos_mm_p95),
        ("rotation median", clean["rot_deg_median"], t.rot_deg_median), ("rotation p95", clean["rot_deg_p95"], t.rot_deg_p95),
        ("flips", clean["flip_pct"], t.flip_pct),
        ("accepted", -syn["accept_rate"], -t.accept_rate), ("replayed", -syn["replay_rate"], -t.replay_rate))
        if over(value, limit)]
    if occ["objects"]:  # every occluded capture rejected: met
        misses += [name for name, value, limit in (("occluded p95", occ["pos_mm_p95"], t.occluded_pos_mm_p95),
                                                   ("occluded flips", occ["flip_pct"], t.flip_pct)) if over(value, limit)]
    return misses


def _fmt(value: float, digits: int = 1) -> str:
    return "-" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}f}"


def markdown(rows: list[dict]) -> str:
    """The table of ``rows`` (one per sensor, task and split)."""
    head = ("| sensor | task | split | position median / p95 mm | rotation median / p95 ° | flips | "
            "20 % occluded: p95 mm, flips, rejections | accepted | replayed | misses |\n"
            "|---|---|---|---|---|---|---|---|---|---|")
    lines = [head]
    for r in rows:
        c, o, s = r["clean"], r["occluded"], r["synthesis"]
        lines.append(
            f"| `{r['sensor']}` | {r['task']} | {r['split']} | {_fmt(c['pos_mm_median'], 2)} / {_fmt(c['pos_mm_p95'])} "
            f"(n = {c['objects']}, {c['failures']} failed) | {_fmt(c['rot_deg_median'], 2)} / {_fmt(c['rot_deg_p95'])} | "
            f"{_fmt(c['flip_pct'])} % | {_fmt(o['pos_mm_p95'])}, {_fmt(o['flip_pct'])} %, {o['failures']} | "
            f"{s['accepted']}/{s['captures']} | {s['replay_succeeded']}/{s['replayed']} | "
            f"{', '.join(r['misses']) or 'none'} |")
    return "\n".join(lines)


def _synthesis(root: Path, task: str, split: str, count: int, seed: int, sensor: str, distractors: int) -> dict:
    row = eval_synthesis.run_tasks([task], lambda name: eval_synthesis.run_task(
        name, root, count, split, True, 1, seed, "primary", distractors, sensor))[0]
    if row.get("failed"):  # the demo fails on its own observation: nothing accepted
        return {"captures": count, "accepted": 0, "accept_rate": 0.0, "replayed": 0, "replay_succeeded": 0,
                "replay_rate": 0.0, "error": f"{row['error']}: {row['reason']}"}
    return {k: row[k] for k in ("captures", "accepted", "accept_rate", "replayed", "replay_succeeded", "replay_rate",
                                "rejected", "replay_failures")}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", type=Path, required=True, help="folder of the benches' demos and captures (made if missing)")
    ap.add_argument("--sensors", default="d435,stereo", help="twin sensor models, comma-separated")
    ap.add_argument("--distractors", type=int, default=3, help="objects of other categories in every capture")
    ap.add_argument("--perception-count", type=int, default=10, help="perception captures per task and split")
    ap.add_argument("--id-count", type=int, default=20, help="synthesis id captures per task")
    ap.add_argument("--ood-count", type=int, default=12, help="synthesis ood captures per task")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--noise-k", type=float, default=0.002, help="the perception bench's extra-noise condition (not tabled)")
    args = ap.parse_args()
    targets = Targets()
    rows = []
    for sensor in args.sensors.split(","):
        tag = f"{sensor}_d{args.distractors}"
        proot = args.root / f"perception_{tag}"
        perception_bench.make(proot, args.perception_count, args.seed, sensor, args.distractors)
        res = perception_bench.run(proot, args.noise_k, args.seed)
        sroot = args.root / f"synthesis_{tag}"
        sroot.mkdir(parents=True, exist_ok=True)
        for task in perception_bench.TASKS:
            for split, count in (("id", args.id_count), ("ood", args.ood_count)):
                key = f"{task}/{split}"
                row = {"sensor": sensor, "task": task, "split": split, "distractors": args.distractors,
                       "clean": res["clean"]["per_task_split"][key], "occluded": res["occluded"]["per_task_split"][key],
                       "synthesis": _synthesis(sroot, task, split, count, args.seed, sensor, args.distractors)}
                row["misses"] = _met(row, targets)
                rows.append(row)
                print(f"{sensor} {key}: misses {row['misses'] or 'none'}", file=sys.stderr, flush=True)
    table = markdown(rows)
    print(table)
    (args.root / "real_sensors.json").write_text(json.dumps({"targets": asdict(targets), "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
