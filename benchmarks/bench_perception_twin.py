"""Perception accuracy and speed on twin captures, the figures of docs/perception.md.

For each task: the twin's scripted demo (its observation/ is perceived as the reference)
and captures of id and ood instances. The metric applies the estimated and the true
``T_demo_capture`` (from gt.json, which only this evaluation reads) to the demo's grasp TCP
pose of each object (the acting arm's TCP at its first gripper close) and compares.
Conditions: clean, stereo-like depth noise (sigma = k z^2), 20% of each object occluded.
A capture that synthesis rejects at its perception checks (``implausible-size``,
``ambiguous-orientation``, ``shape-mismatch``; or whose perception raises, e.g.
``ambiguous-object``) counts in ``fail``, not in the errors: the figures are those of the
estimates synthesis goes on with. ``--sensor d435|stereo`` records the demo's observation and the captures through that twin
sensor model (docs/sensors.md); "clean" is then the sensor's own capture. ``--distractors N``
puts N objects of other categories in every capture (the demo has none).

    OPENBLAS_NUM_THREADS=1 MUJOCO_GL=egl PYTHONPATH=src python benchmarks/bench_perception_twin.py \\
        --root DIR --count 24 [--sensor d435]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from bidemosyn.capture import load_capture  # noqa: E402
from bidemosyn.demo import load_demo  # noqa: E402
from bidemosyn.geometry import T_inv, pose7_to_T  # noqa: E402
from perception_metrics import CONDITIONS, grasp_error, noisy, occluded, print_condition_row, print_condition_row_header  # noqa: E402
from bidemosyn.perception import align, perceive  # noqa: E402
from bidemosyn.align.types import ObjectPose  # noqa: E402
from bidemosyn.perception.collision_shape import collision_boxes  # noqa: E402
from bidemosyn.perception.orientation import ambiguous_orientation  # noqa: E402
from bidemosyn.perception.plausible import implausible_size  # noqa: E402
from bidemosyn.perception.specs import specs_from_demo  # noqa: E402
from bidemosyn.workcell import load_workcell  # noqa: E402

TASKS = ("pouring", "plugpen", "unscrew")
SPLITS = ("id", "ood")


def _cli(*args: str) -> None:
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1] / "src"))
    subprocess.run([sys.executable, "-m", "bidemosyn", *args], check=True, env=env, stdout=subprocess.DEVNULL)


def make(root: Path, count: int, seed: int, sensor: str = "ideal", distractors: int = 0) -> None:
    for task in TASKS:
        if not (root / task / "demo").is_dir():
            _cli("twin", "demo", "--task", task, "--out", str(root / task / "demo"), "--sensor", sensor)
        for split in ("id", "ood"):
            out = root / task / f"captures_{split}"
            if not out.is_dir():
                _cli("twin", "capture", "--task", task, "--out", str(out), "--count", str(count), "--split", split,
                     "--seed", str(seed), "--sensor", sensor, "--distractors", str(distractors))


def _gt(d: Path) -> dict[str, np.ndarray]:
    data = json.loads((d / "gt.json").read_text())["objects"]
    return {n: pose7_to_T(o["pose"]) for n, o in data.items()}


def _grasps(demo) -> dict[str, np.ndarray]:
    """The demo's grasp TCP pose per object: its arm's TCP at the first gripper close."""
    out = {}
    for obj in demo.objects:
        for k in demo.keyposes:
            st = k.arm(obj.arm)
            if st.gripper == 1:
                out[obj.name] = st.T_world_tcp
                break
    return out


def perception_rejection(est: dict, demo_est: dict, specs: list, capture) -> str | None:
    """``reason: why`` where synthesis rejects the estimates ``est`` at its perception checks
    (the pipeline's order: ``implausible-size`` against the demo's estimates ``demo_est``,
    ``ambiguous-orientation``, ``shape-mismatch`` of the collision shapes against the
    points), else None: the figures count the estimates synthesis goes on with."""
    if (why := implausible_size(est, demo_est)) is not None:
        return f"implausible-size: {why}"
    if (why := ambiguous_orientation(est)) is not None:
        return f"ambiguous-orientation: {why}"
    poses = {n: ObjectPose(e.T_world_obj, np.asarray(e.size)) for n, e in est.items()}
    boxes = collision_boxes(specs, poses, {n: e.points for n, e in est.items()},
                            {n: e.depth_sigma for n, e in est.items()}, capture.camera.T_world_camera[:3, 3])
    bad = next((m for m in boxes.mismatch.values() if m), None)
    return None if bad is None else f"shape-mismatch: {bad}"


def _summary(rows: list[tuple]) -> dict:
    """Position (mm) and rotation (deg) median and p95 and the flip share (%) of the rows
    ``(task, object, split, pos_mm, rot_deg, capture)``; rotations over 90 deg are flips,
    left out of the rotation percentiles. NaN where there are none."""
    p = np.array([x[3] for x in rows], float)
    q = np.array([x[4] for x in rows], float)
    ok = q <= 90

    def pct(a: np.ndarray, k: float) -> float:
        return float(np.percentile(a, k)) if len(a) else float("nan")

    return {"objects": len(rows), "pos_mm_median": pct(p, 50), "pos_mm_p95": pct(p, 95),
            "rot_deg_median": pct(q[ok], 50), "rot_deg_p95": pct(q[ok], 95),
            "flip_pct": 100.0 * float(np.mean(~ok)) if len(q) else float("nan")}


def run(root: Path, noise_k: float, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    rows: dict[str, list] = {"clean": [], "noise": [], "occluded": []}
    fails = {c: [] for c in rows}
    times, cpu = [], []
    for task in TASKS:
        demo = load_demo(root / task / "demo")
        specs, seg = specs_from_demo(demo)
        wc = load_workcell(demo.workcell)
        obs = load_capture(demo.observation_dir)
        try:
            demo_est = perceive(obs, specs, seg or "classic", workcell=wc, seed=seed)
        except Exception as exc:  # the demo's own observation does not perceive: every capture fails
            for cond in fails:
                fails[cond] += [(task, split, f"{task} demo: {exc}") for split in SPLITS]
            continue
        gt_demo = _gt(demo.observation_dir)
        grasps = _grasps(demo)
        caps = sorted(p for s in SPLITS for p in (root / task / f"captures_{s}").iterdir() if p.is_dir())
        for i, cdir in enumerate(caps):
            split = cdir.parent.name.removeprefix("captures_")
            cap = load_capture(cdir)
            gt = _gt(cdir)
            try:
                clean = perceive(cap, specs, seg or "classic", reference=demo_est, workcell=wc, seed=seed)
            except Exception as exc:  # a failure is a result (a sensor's capture may not segment)
                for cond in fails:
                    fails[cond].append((task, split, f"{cdir.name}: {exc}"))
                continue
            t0, c0 = time.perf_counter(), time.process_time()
            perceive(cap, specs, seg or "classic", reference=demo_est, workcell=wc, seed=seed)
            times.append((time.perf_counter() - t0) * 1000 / len(specs))
            cpu.append((time.process_time() - c0) * 1000 / len(specs))
            variants = {"clean": cap, "noise": noisy(cap, noise_k, rng),
                        "occluded": occluded(cap, [e.mask for e in clean.values()], 0.2, rng)}
            for cond, c in variants.items():
                try:
                    est = clean if cond == "clean" else perceive(c, specs, seg or "classic", reference=demo_est,
                                                                 workcell=wc, seed=seed)
                except Exception as exc:  # a failure is a result
                    fails[cond].append((task, split, f"{cdir.name}: {exc}"))
                    continue
                if (why := perception_rejection(est, demo_est, specs, cap)) is not None:  # synthesis rejects it too
                    fails[cond].append((task, split, f"{cdir.name}: {why}"))
                    continue
                for s in specs:
                    T_true = gt[s.name] @ T_inv(gt_demo[s.name])
                    G = grasps.get(s.name, gt_demo[s.name])
                    pe, re = grasp_error(align(demo_est[s.name], est[s.name]), T_true, G)
                    rows[cond].append((task, s.name, split, pe, re, cdir.name))
            print(f"\r{task}: {i + 1}/{len(caps)}", end="", file=sys.stderr)
        print(file=sys.stderr)
    out = {}
    for cond, r in rows.items():
        out[cond] = dict(_summary(r), failures=len(fails[cond]))
        out[cond]["per_task_split"] = {
            f"{task}/{split}": dict(_summary([x for x in r if (x[0], x[2]) == (task, split)]),
                                    failures=sum(f[:2] == (task, split) for f in fails[cond]))
            for task in TASKS for split in SPLITS}
        out[cond]["per_object"] = {}
        for key in sorted({(x[0], x[1]) for x in r}):
            sel = [x for x in r if (x[0], x[1]) == key]
            pp, qq = np.array([x[3] for x in sel]), np.array([x[4] for x in sel])
            out[cond]["per_object"][f"{key[0]}/{key[1]}"] = {
                "n": len(sel), "pos_mm_median": float(np.median(pp)), "pos_mm_p95": float(np.percentile(pp, 95)),
                "rot_deg_median": float(np.median(qq[qq <= 90])) if np.any(qq <= 90) else None,
                "flip_pct": 100.0 * float(np.mean(qq > 90))}
        out[cond]["failure_examples"] = [f[2] for f in fails[cond][:3]]
        out[cond]["worst"] = [{"capture": x[5], "object": x[1], "pos_mm": x[3], "rot_deg": x[4]}
                              for x in sorted(r, key=lambda x: -x[3])[:5]]
    out["speed_ms_per_object"] = {"median": float(np.median(times)), "p95": float(np.percentile(times, 95)),
                                  "cpu_median": float(np.median(cpu)), "cpu_p95": float(np.percentile(cpu, 95))}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", type=Path, required=True, help="folder of twin demos and captures (made if missing)")
    ap.add_argument("--count", type=int, default=24, help="captures per task and split when making them")
    ap.add_argument("--noise-k", type=float, default=0.002, help="depth noise sigma = k * z^2 (k in 1/m)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--sensor", default="ideal", help="twin sensor model of the demo observation and captures "
                    "(ideal, d435, stereo); use one --root per sensor")
    ap.add_argument("--distractors", type=int, default=0, help="objects of other categories in every capture "
                    "(twin capture --distractors); use one --root per count")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    make(args.root, args.count, args.seed, args.sensor, args.distractors)
    res = run(args.root, args.noise_k, args.seed)
    if args.json:
        print(json.dumps(res, indent=1))
        return
    print_condition_row_header()
    for cond in CONDITIONS:
        r = res[cond]
        print_condition_row(cond, r)
        for key, o in r["per_object"].items():
            rm = "-" if o["rot_deg_median"] is None else f"{o['rot_deg_median']:.2f}"
            print(f"   {key:18s} n={o['n']:3d} pos med {o['pos_mm_median']:6.2f} p95 {o['pos_mm_p95']:6.2f} mm, "
                  f"rot med {rm} deg, flips {o['flip_pct']:.1f}%")
        for f in r["failure_examples"]:
            print(f"   failure: {f}")
        print("   worst: " + ", ".join(f"{w['capture']} {w['object']} {w['pos_mm']:.0f} mm" for w in r["worst"]))
    s = res["speed_ms_per_object"]
    print(f"speed per object, one BLAS thread: wall {s['median']:.1f} ms median, {s['p95']:.1f} ms p95; "
          f"CPU time {s['cpu_median']:.1f} ms median, {s['cpu_p95']:.1f} ms p95")


if __name__ == "__main__":
    main()
