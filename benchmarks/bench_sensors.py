"""Sensor models: time per capture and depth error against the clean render.

For N sampled scenes of a task, each sensor model renders the capture; against the ideal
depth of the same scene, over the pixels whose ideal point lies over the table (inside its
rectangle, at or above its top: the table, the objects and the arms above them), it reports
the median and p95 absolute depth error (mm, over the pixels both have), the hole fraction
(pixels with ideal depth but none from the sensor),
the flying-pixel fraction (valid pixels within 2 px of a depth edge of the ideal render and
more than ``D435Config.edge_jump_m`` off its depth) and the outlier fraction (the same
error away from every edge). With ``--png`` it draws ideal / d435 / stereo depth of the
first capture side by side into that new file.

    MUJOCO_GL=egl OPENBLAS_NUM_THREADS=1 python benchmarks/bench_sensors.py --task pouring --count 10 [--png F.png]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")


def _edge_zone(depth: np.ndarray, jump_m: float, radius_px: int) -> np.ndarray:
    import cv2

    from bidemosyn.twin.sensors.flying_pixels import depth_edges

    edge = depth_edges(depth, jump_m).astype(np.uint8)
    return cv2.dilate(edge, np.ones((2 * radius_px + 1,) * 2, np.uint8)).astype(bool)


def _over_table(capture, workcell) -> np.ndarray:
    """(H, W) bool: pixels whose clean-render point lies over the table rectangle, at or above its top."""
    from bidemosyn.twin.sensors.surface import depth_points

    T = capture.camera.T_world_camera
    p = depth_points(capture.depth, capture.camera.K) @ T[:3, :3].T.astype(np.float32) + T[:3, 3].astype(np.float32)
    (cx, cy), (sx, sy) = workcell.table.center[:2], workcell.table.size
    with np.errstate(invalid="ignore"):
        return ((np.abs(p[..., 0] - cx) <= sx / 2) & (np.abs(p[..., 1] - cy) <= sy / 2)
                & (p[..., 2] >= workcell.table_height - 0.002))


def _errors(ideal: np.ndarray, sensed: np.ndarray, region: np.ndarray, jump_m: float) -> dict[str, float]:
    has = np.isfinite(ideal) & region
    both = has & np.isfinite(sensed)
    err = np.abs(sensed - ideal)
    zone = _edge_zone(ideal, jump_m, 2)  # edges with the background count: flying pixels veil it
    off = both & (err > jump_m)
    return {"median_mm": float(np.median(err[both]) * 1e3), "p95_mm": float(np.percentile(err[both], 95) * 1e3),
            "holes": float(np.mean(has & ~np.isfinite(sensed))), "flying": float(np.sum(off & zone) / both.sum()),
            "outliers": float(np.sum(off & ~zone) / both.sum())}


def _figure(depths: dict[str, np.ndarray], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    valid = depths["ideal"][np.isfinite(depths["ideal"])]
    lo, hi = np.percentile(valid, [1, 99])
    fig, axes = plt.subplots(1, len(depths), figsize=(5.2 * len(depths), 3.3), constrained_layout=True)
    for ax, (name, d) in zip(axes, depths.items()):
        im = ax.imshow(np.ma.masked_invalid(d), cmap="turbo", vmin=lo, vmax=hi, interpolation="nearest")
        im.cmap.set_bad("black")
        ax.set_title(f"{name} (holes black)")
        ax.axis("off")
    fig.colorbar(im, ax=axes, shrink=0.8, label="depth (m)")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="pouring")
    ap.add_argument("--count", type=int, default=10, help="captures per sensor")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--png", type=Path, default=None, help="new PNG file for the depth comparison")
    args = ap.parse_args()
    if args.png is not None and args.png.exists():
        raise SystemExit(f"error: {args.png} exists; give a new file")

    from bidemosyn.twin.render import render_capture
    from bidemosyn.twin.sampler import sample_scenes
    from bidemosyn.twin.scene import build_scene
    from bidemosyn.twin.sensors import D435Config, SENSOR_NAMES, make_sensor, sense_capture
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.workcell import load_workcell

    task = get_task(args.task)
    wc = load_workcell("primary")
    specs = sample_scenes(task, wc, "id", count=args.count, seed=args.seed)
    sensors = {name: make_sensor(name) for name in SENSOR_NAMES}
    jump = D435Config().edge_jump_m
    rows: dict[str, list[dict]] = {name: [] for name in sensors}
    first: dict[str, np.ndarray] = {}
    render_capture(build_scene(task))  # warm the GL context
    for spec in specs:
        scene = build_scene(task, spec.instances, spec.placement)
        meta = spec.meta(task, "primary", args.seed)
        clean = render_capture(scene, meta)
        ideal, region = clean.depth, _over_table(clean, wc)
        for name, sensor in sensors.items():
            t0, c0 = time.perf_counter(), time.process_time()
            cap = sense_capture(scene, sensor, meta)
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            rows[name].append({"wall_s": wall, "cpu_s": cpu, **_errors(ideal, cap.depth, region, jump)})
            if spec is specs[0]:
                first[name] = cap.depth
    print(f"{args.task}, {len(specs)} captures per sensor (960x540), medians over captures; errors over the table")
    print(f"{'sensor':8s} {'wall s':>7s} {'max s':>6s} {'cpu s':>6s} {'median mm':>10s} {'p95 mm':>7s} "
          f"{'holes':>6s} {'flying':>7s} {'outliers':>8s}")
    for name, rs in rows.items():
        m = {k: float(np.median([r[k] for r in rs])) for k in rs[0]}
        print(f"{name:8s} {m['wall_s']:7.3f} {max(r['wall_s'] for r in rs):6.3f} {m['cpu_s']:6.3f} "
              f"{m['median_mm']:10.2f} {m['p95_mm']:7.1f} {m['holes']:6.1%} {m['flying']:7.2%} {m['outliers']:8.2%}")
    if args.png is not None:
        args.png.parent.mkdir(parents=True, exist_ok=True)
        _figure(first, args.png)
        print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
