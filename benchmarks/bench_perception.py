"""Perception accuracy and speed benchmark.

For every task, instance, grid cell and orientation: perceive the demo's observation and
the capture, apply the estimated and the true ``T_demo_capture`` to the demo's grasp TCP
pose, and compare the two results (position mm, rotation deg, axis flips = rotation error
over 90 deg). Conditions: clean depth, stereo-like noise (sigma = k z^2), and 20% of each
object's pixels occluded (a contiguous band, depth removed).

Scenes come from bidemosyn.perception.synthetic (MuJoCo renders, exact ground truth)
until twin captures are given with --captures (dirs with gt.json; the demo with --demo).

``--conditions`` instead perceives, on every camera and table of ``synthetic.CONDITIONS``
(resolutions 640x480 to 1280x720, fov 45-90 deg, camera 0.6-1.5 m away, table at any
height, tilted up to 10 deg, dark or light), boxes 2-6 cm tall, an unknown-category box
and the pouring and plugpen objects, at random spots and yaws; it reports the position
error, the height error (extent along the table normal) and the resting z error (origin
height above the table) against ground truth, and height collapses (under half the true).
Each condition's ``+stacked`` row does the same for objects standing on other objects (a
bottle on a crate, a mug on a book, a peg on a socket), beside objects on the table.

    OPENBLAS_NUM_THREADS=1 MUJOCO_GL=egl PYTHONPATH=src python benchmarks/bench_perception.py
    OPENBLAS_NUM_THREADS=1 MUJOCO_GL=egl PYTHONPATH=src python benchmarks/bench_perception.py --conditions --scenes 8
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402

from bidemosyn.geometry import T_inv, make_T, rot_x, rot_y  # noqa: E402
from perception_metrics import CONDITIONS, grasp_error, noisy, occluded, print_condition_row, print_condition_row_header  # noqa: E402
from bidemosyn.perception import ObjectSpec, align, perceive  # noqa: E402
from bidemosyn.perception.synthetic import CONDITIONS as SETUPS  # noqa: E402
from bidemosyn.perception.synthetic import SceneObject, SceneRenderer, object_size  # noqa: E402

# grasp TCP pose in the object frame (demo), per kind: a lever arm from the origin
GRASPS = {
    "bottle": make_T(rot_y(np.pi / 2), [0.0, -0.03, 0.04]),
    "capped_bottle": make_T(rot_y(np.pi / 2), [0.0, -0.03, 0.05]),
    "mug": make_T(rot_x(np.pi), [0.042, 0.0, 0.03]),
    "marker": make_T(rot_x(np.pi), [0.03, 0.0, 0.01]),
    "cap": make_T(rot_x(np.pi), [0.0, 0.0, 0.01]),
}

TASKS = {
    # name: [(object name, kind, arm, spec kwargs)], zones, yaws
    "pouring": dict(objects=[("bottle", "bottle", "left", dict(category="bottle", symmetry="axial")),
                             ("mug", "mug", "right", dict(category="mug"))], yaws=[0.0]),
    "plugpen": dict(objects=[("marker", "marker", "left", dict(category="marker", rests="lying")),
                             ("cap", "cap", "right", dict(category="cap", rests="lying"))],
                    yaws=[0.0, np.pi / 2, np.pi, -np.pi / 4]),
    "unscrew": dict(objects=[("bottle", "capped_bottle", "left", dict(category="capped bottle", symmetry="axial"))],
                    yaws=[0.0]),
}
INSTANCES = {  # kind -> [(label, rgb, dims)], first ones id, last one ood
    "bottle": [("id0", (0.1, 0.3, 0.85), (0.035, 0.15, 0.014, 0.04)), ("id1", (0.15, 0.6, 0.2), (0.03, 0.13, 0.012, 0.05)),
               ("ood", (0.85, 0.5, 0.1), (0.04, 0.17, 0.016, 0.035))],
    "capped_bottle": [("id0", (0.1, 0.3, 0.85), ()), ("id1", (0.7, 0.2, 0.6), (0.03, 0.12, 0.014, 0.03)),
                      ("ood", (0.2, 0.6, 0.6), (0.037, 0.16, 0.017, 0.035))],
    "mug": [("id0", (0.15, 0.65, 0.2), ()), ("id1", (0.8, 0.8, 0.2), (0.04, 0.09, 0.005)),
            ("ood", (0.6, 0.3, 0.7), (0.045, 0.1, 0.006))],
    "marker": [("id0", (0.8, 0.15, 0.15), ()), ("id1", (0.1, 0.3, 0.8), (0.0085, 0.13, 0.02)),
               ("ood", (0.1, 0.6, 0.2), (0.0075, 0.11, 0.016))],
    "cap": [("id0", (0.85, 0.7, 0.1), ()), ("id1", (0.1, 0.3, 0.8), (0.0095, 0.055)),
            ("ood", (0.1, 0.6, 0.2), (0.0085, 0.045))],
}


def _cells(arm: str | None, n: int, single: bool) -> list[tuple[float, float]]:
    xs = np.linspace(-0.28, 0.28, 2 * n) if single else (np.linspace(-0.28, -0.06, n) if arm == "left"
                                                            else np.linspace(0.06, 0.28, n))
    ys = np.linspace(-0.24, 0.24, n)
    return [(float(x), float(y)) for x in xs for y in ys]


def run(cells_per_side: int, noise_k: float, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    renderer = SceneRenderer()
    conds = ("clean", "noise", "occluded")
    rec = {c: {"pos": [], "rot": [], "flip": 0, "n": 0, "fail": 0} for c in conds}
    per_kind: dict[tuple[str, str], list[tuple[float, float]]] = {}
    times, cpu = [], []
    total = sum(len(INSTANCES[TASKS[t]["objects"][0][1]]) * len(TASKS[t]["yaws"]) *
                len(_cells("left", cells_per_side, len(TASKS[t]["objects"]) == 1)) for t in TASKS)
    done = 0
    for task, tdef in TASKS.items():
        objs = tdef["objects"]
        single = len(objs) == 1
        specs = [ObjectSpec(n, kw["category"], arm=arm, **kw) for n, kind, arm, kw in objs]
        for inst in range(len(INSTANCES[objs[0][1]])):
            def scene(xys, yaw):
                out = []
                for (n, kind, arm, kw), xy in zip(objs, xys):
                    label, rgb, dims = INSTANCES[kind][inst]
                    out.append(SceneObject(n, kind, xy, yaw if kind in ("marker", "cap") else
                                           (0.6 if kind == "mug" else 0.0), rgb, dims))
                return out
            demo_xy = [(-0.15, 0.02), (0.15, -0.02)] if not single else [(0.05, 0.0)]
            demo_cap = renderer.render(scene(demo_xy, 0.3))
            demo_est = perceive(demo_cap, specs, seed=seed)
            cells = {o[0]: _cells(o[2], cells_per_side, single) for o in objs}
            for yaw in tdef["yaws"]:
                for ci in range(len(cells[objs[0][0]])):
                    xys = [cells[o[0]][(ci + 3 * k) % len(cells[o[0]])] for k, o in enumerate(objs)]
                    cap = renderer.render(scene(xys, yaw + 0.3))
                    names = [o[0] for o in objs]
                    variants = {"clean": cap, "noise": noisy(cap, noise_k, rng),
                                "occluded": occluded(cap, [cap.meta["gt"][n]["mask"] for n in names], 0.2, rng)}
                    for cond, c in variants.items():
                        t0, c0 = time.perf_counter(), time.process_time()
                        try:
                            est = perceive(c, specs, reference=demo_est, seed=seed)
                        except Exception as exc:  # a failure is a result
                            rec[cond]["fail"] += 1
                            print(f"  {task} {cond}: {exc}", file=sys.stderr)
                            continue
                        if cond == "clean":
                            times.append((time.perf_counter() - t0) * 1000 / len(objs))
                            cpu.append((time.process_time() - c0) * 1000 / len(objs))
                        for n, kind, arm, kw in objs:
                            T_true = c.meta["gt"][n]["T_world_obj"] @ T_inv(demo_cap.meta["gt"][n]["T_world_obj"])
                            G = demo_cap.meta["gt"][n]["T_world_obj"] @ GRASPS[kind]
                            pe, re = grasp_error(align(demo_est[n], est[n]), T_true, G)
                            r = rec[cond]
                            r["pos"].append(pe)
                            r["rot"].append(re)
                            r["flip"] += re > 90
                            r["n"] += 1
                            per_kind.setdefault((cond, kind), []).append((pe, re))
                    done += 1
                    if done % 10 == 0 or done == total:
                        print(f"\r{done}/{total} captures", end="", file=sys.stderr)
    print(file=sys.stderr)
    out = {}
    for cond, r in rec.items():
        p, q = np.array(r["pos"]), np.array(r["rot"])
        ok = q <= 90
        out[cond] = {"objects": r["n"], "failures": r["fail"],
                     "pos_mm_median": float(np.median(p)), "pos_mm_p95": float(np.percentile(p, 95)),
                     "rot_deg_median": float(np.median(q[ok])), "rot_deg_p95": float(np.percentile(q[ok], 95)),
                     "flip_pct": 100.0 * r["flip"] / max(r["n"], 1)}
    out["per_kind"] = {f"{c}/{k}": {"n": len(v), "pos_mm_median": float(np.median([a for a, _ in v])),
                                    "pos_mm_p95": float(np.percentile([a for a, _ in v], 95)),
                                    "rot_deg_median": float(np.median([b for _, b in v])),
                                    "flip_pct": 100.0 * float(np.mean([b > 90 for _, b in v]))}
                       for (c, k), v in sorted(per_kind.items())}
    out["speed_ms_per_object"] = {"median": float(np.median(times)), "p95": float(np.percentile(times, 95)),
                                  "cpu_median": float(np.median(cpu)), "cpu_p95": float(np.percentile(cpu, 95))}
    return out


# per scene kind: (object name, kind, rgb, dims, spec)
COND_SCENES = {
    "boxes": [("peg", "box", (0.8, 0.15, 0.15), (0.05, 0.03, 0.02), ObjectSpec("peg", "red peg", "box", arm="left")),
              ("socket", "box", (0.1, 0.3, 0.85), (0.09, 0.07, 0.045),
               ObjectSpec("socket", "blue socket", "box", arm="right")),
              ("gadget", "box", (0.15, 0.65, 0.2), (0.06, 0.045, 0.06), ObjectSpec("gadget", "green gadget", "gadget"))],
    "pouring": [("bottle", "bottle", (0.1, 0.3, 0.85), (), ObjectSpec("bottle", "bottle", "bottle", arm="left",
                                                                      symmetry="axial")),
                ("mug", "mug", (0.15, 0.65, 0.2), (), ObjectSpec("mug", "mug", "mug", arm="right"))],
    "plugpen": [("marker", "marker", (0.8, 0.15, 0.15), (), ObjectSpec("marker", "marker", "marker", arm="left",
                                                                       rests="lying")),
                ("cap", "cap", (0.85, 0.7, 0.1), (), ObjectSpec("cap", "cap", "cap", arm="right", rests="lying"))],
}


# objects standing on other objects: (object name, kind, rgb, dims, spec, the object it
# stands on or None); an object on another stands within the middle 60 % of that one's top
STACKED_SCENES = {
    "bottle_on_crate": [
        ("crate", "box", (0.55, 0.35, 0.2), (0.14, 0.11, 0.04), ObjectSpec("crate", "brown crate", "box"), None),
        ("bottle", "bottle", (0.1, 0.3, 0.85), (), ObjectSpec("bottle", "bottle", "bottle", symmetry="axial"), "crate"),
        ("mug", "mug", (0.15, 0.65, 0.2), (), ObjectSpec("mug", "mug", "mug", arm="right"), None)],
    "mug_on_book": [
        ("marker", "marker", (0.1, 0.3, 0.8), (), ObjectSpec("marker", "marker", "marker", arm="left", rests="lying"),
         None),
        ("book", "box", (0.7, 0.1, 0.15), (0.16, 0.12, 0.025), ObjectSpec("book", "red book", "box", arm="right"), None),
        ("mug", "mug", (0.15, 0.65, 0.2), (), ObjectSpec("mug", "mug", "mug"), "book")],
    "peg_on_socket": [
        ("cup", "cup", (0.85, 0.7, 0.1), (), ObjectSpec("cup", "cup", "cup", arm="left", symmetry="axial"), None),
        ("socket", "box", (0.1, 0.3, 0.85), (0.09, 0.07, 0.045), ObjectSpec("socket", "blue socket", "box", arm="right"),
         None),
        ("peg", "box", (0.8, 0.15, 0.15), (0.05, 0.03, 0.02), ObjectSpec("peg", "red peg", "box"), "socket")],
}


def _stacked_scene(objs: list, rng, below_centre: tuple[float, float] | None) -> list[SceneObject]:
    """Objects of a :data:`STACKED_SCENES` entry: the first in the left half (or at
    ``below_centre``), the second in the right half; an object on another stands at a random
    spot of that one's top (its middle 60 %) and yaw."""
    xys = [(rng.uniform(-0.2, -0.1), rng.uniform(-0.12, 0.12)), (rng.uniform(0.1, 0.2), rng.uniform(-0.12, 0.12))]
    if below_centre is not None:
        xys[0] = below_centre
    # the two on the table never touch: their footprints' circles stay 1 cm apart
    radii = [float(np.hypot(*object_size(SceneObject(o[0], o[1], (0.0, 0.0), 0.0, o[2], o[3]))[:2])) / 2
             for o in objs if o[5] is None]
    xys[1] = (max(xys[1][0], xys[0][0] + radii[0] + radii[1] + 0.01), xys[1][1])
    placed: dict[str, SceneObject] = {}
    k = 0
    for n, kind, rgb, dims, _, on in objs:
        yaw = float(rng.uniform(-np.pi, np.pi))
        if on is None:
            obj = SceneObject(n, kind, xys[k], yaw, rgb, dims)
            k += 1
        else:
            base = placed[on]
            half = 0.3 * object_size(base)[:2]
            off = np.array([rng.uniform(-half[0], half[0]), rng.uniform(-half[1], half[1])])
            c, sn = np.cos(base.yaw), np.sin(base.yaw)
            xy = (base.xy[0] + c * off[0] - sn * off[1], base.xy[1] + sn * off[0] + c * off[1])
            obj = SceneObject(n, kind, xy, yaw, rgb, dims, base_z=base.base_z + float(object_size(base)[2]))
        placed[n] = obj
    return list(placed.values())


def _below_centre(setup) -> tuple[float, float]:
    """Table-frame (x, y) of the point on the optical axis, moved into the left half."""
    T = setup.T_world_table()
    c, t = np.asarray(setup.camera_pos, float), np.asarray(setup.camera_target, float)
    ray = (t - c) / np.linalg.norm(t - c)
    s = (T[:3, 2] @ (T[:3, 3] - c)) / (T[:3, 2] @ ray)
    x, y = (T_inv(T) @ np.append(c + s * ray, 1.0))[:2]
    return float(min(x, -0.01)), float(np.clip(y, -0.15, 0.15))


def _figures(rec: dict, collapses: int, fails: int, times: list) -> dict:
    pos, h, z = (np.array(rec[k]) for k in ("pos", "h", "z"))
    kinds = np.array(rec["kind"])
    if len(pos) == 0:
        return {"objects": 0, "failures": fails, "collapses": 0, **{k: float("nan") for k in (
            "pos_mm_median", "pos_mm_p95", "h_mm_median_abs", "h_mm_p95_abs", "z_mm_median_abs", "z_mm_p95_abs",
            "cpu_ms_per_object")}, "per_object": {}}
    return {"objects": len(pos), "failures": fails, "collapses": int(collapses),
            "pos_mm_median": float(np.median(pos)), "pos_mm_p95": float(np.percentile(pos, 95)),
            "h_mm_median_abs": float(np.median(np.abs(h))), "h_mm_p95_abs": float(np.percentile(np.abs(h), 95)),
            "z_mm_median_abs": float(np.median(np.abs(z))), "z_mm_p95_abs": float(np.percentile(np.abs(z), 95)),
            "cpu_ms_per_object": float(np.median(times)) if times else float("nan"),
            "per_object": {k: {"pos_mm_median": float(np.median(pos[kinds == k])),
                               "h_mm_median_abs": float(np.median(np.abs(h[kinds == k]))),
                               "z_mm_median_abs": float(np.median(np.abs(z[kinds == k])))}
                           for k in sorted(set(rec["kind"]))}}


def _score(cap, est, names: list[str], sk: str, setup, rec: dict) -> int:
    """Adds each object's position, height and resting-z errors (mm) to ``rec``; returns
    the number of height collapses (under half the true height)."""
    T_tw = T_inv(setup.T_world_table())
    normal = setup.T_world_table()[:3, 2]
    collapses = 0
    for n in names:
        gt, e = cap.meta["gt"][n], est[n]
        up = int(np.argmax(np.abs(normal @ e.T_world_obj[:3, :3])))
        h_true = float(gt["size"][2])
        rec["pos"].append(1000 * float(np.linalg.norm(e.T_world_obj[:3, 3] - gt["T_world_obj"][:3, 3])))
        rec["h"].append(1000 * (float(e.size[up]) - h_true))
        rec["z"].append(1000 * float((T_tw @ e.T_world_obj)[2, 3] - (T_tw @ gt["T_world_obj"])[2, 3]))
        rec["kind"].append(f"{sk}/{n}")
        collapses += float(e.size[up]) < 0.5 * h_true
    return collapses


def run_conditions(scenes: int, seed: int, names: list[str] | None = None, noise_k: float = 0.0,
                   stacked: bool = True) -> dict:
    """Position, height and resting-z errors (mm) per condition of ``synthetic.CONDITIONS``;
    ``noise_k`` > 0 adds stereo-like depth noise (sigma = k z^2) to every capture. With
    ``stacked``, each condition also gets ``<condition>+stacked``: the scenes of
    :data:`STACKED_SCENES` (objects standing on other objects), with their own random draws."""
    rng = np.random.default_rng(seed)
    stack_rng = np.random.default_rng([seed, 1])
    out = {}
    for cond in names or list(SETUPS):
        setup = SETUPS[cond]
        renderer = SceneRenderer(setup=setup)
        for label, scene_set in ((cond, COND_SCENES), (f"{cond}+stacked", STACKED_SCENES if stacked else {})):
            if not scene_set:
                continue
            rec: dict[str, list] = {"pos": [], "h": [], "z": [], "kind": []}
            collapses = fails = 0
            times = []
            for sk, objs in scene_set.items():
                for i in range(scenes):
                    below = _below_centre(setup) if i % 2 == 0 else None
                    if scene_set is STACKED_SCENES:
                        scene = _stacked_scene(objs, stack_rng, below)
                    else:
                        # left object in the left half, right one in the right half, a third in the middle band
                        xs = [rng.uniform(-0.22, -0.08), rng.uniform(0.08, 0.22), rng.uniform(-0.04, 0.04)]
                        ys = [rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15),
                              rng.choice([-1, 1]) * rng.uniform(0.12, 0.17)]
                        if below is not None:  # the left object right below the image centre (an overhead camera sees only its top)
                            xs[0], ys[0] = below
                        scene = [SceneObject(n, kind, (xs[k], ys[k]), float(rng.uniform(-np.pi, np.pi)), rgb, dims)
                                 for k, (n, kind, rgb, dims, *_) in enumerate(objs)]
                    cap = renderer.render(scene)
                    if noise_k > 0:
                        cap = noisy(cap, noise_k, stack_rng if scene_set is STACKED_SCENES else rng)
                    t0 = time.process_time()
                    try:
                        est = perceive(cap, [o[4] for o in objs], seed=seed)
                    except Exception as exc:  # a failure is a result
                        fails += len(objs)
                        print(f"  {label} {sk}: {exc}", file=sys.stderr)
                        continue
                    times.append((time.process_time() - t0) * 1000 / len(objs))
                    collapses += _score(cap, est, [o[0] for o in objs], sk, setup, rec)
            out[label] = _figures(rec, collapses, fails, times)
        print(f"{cond} done", file=sys.stderr)
    return out


def print_conditions(res: dict) -> None:
    print(f"{'condition':36s} {'objects':>7s} {'fail':>4s} {'collapse':>8s} {'pos med':>7s} {'pos p95':>7s} "
          f"{'|dh| med':>8s} {'|dh| p95':>8s} {'|dz| med':>8s} {'|dz| p95':>8s} {'cpu ms':>6s}")
    for cond, r in res.items():
        print(f"{cond:36s} {r['objects']:7d} {r['failures']:4d} {r['collapses']:8d} {r['pos_mm_median']:7.2f} "
              f"{r['pos_mm_p95']:7.2f} {r['h_mm_median_abs']:8.2f} {r['h_mm_p95_abs']:8.2f} "
              f"{r['z_mm_median_abs']:8.2f} {r['z_mm_p95_abs']:8.2f} {r['cpu_ms_per_object']:6.1f}")
    for cond, r in res.items():
        for k, v in r["per_object"].items():
            print(f"  {cond:36s} {k:22s} pos med {v['pos_mm_median']:6.2f} mm, |dh| med {v['h_mm_median_abs']:5.2f} mm, "
                  f"|dz| med {v['z_mm_median_abs']:5.2f} mm")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=4, help="grid cells per axis per half")
    ap.add_argument("--noise-k", type=float, default=0.002, help="depth noise sigma = k * z^2 (k in m^-1)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true", help="print the figures as one JSON document")
    ap.add_argument("--conditions", nargs="*", default=None, metavar="NAME",
                    help="perceive on the cameras and tables of synthetic.CONDITIONS (all, or those named)")
    ap.add_argument("--scenes", type=int, default=6, help="with --conditions: random scenes per scene kind")
    ap.add_argument("--no-stacked", action="store_true",
                    help="with --conditions: skip the scenes of objects standing on other objects")
    ap.add_argument("--condition-noise", type=float, default=0.0,
                    help="with --conditions: depth noise sigma = k * z^2 on every capture (k in m^-1; 0: none)")
    args = ap.parse_args()
    if args.conditions is not None:
        res = run_conditions(args.scenes, args.seed, args.conditions or None, args.condition_noise,
                             stacked=not args.no_stacked)
        print(json.dumps(res, indent=1)) if args.json else print_conditions(res)
        return
    res = run(args.cells, args.noise_k, args.seed)
    if args.json:
        print(json.dumps(res, indent=1))
        return
    print_condition_row_header()
    for cond in CONDITIONS:
        r = res[cond]
        print_condition_row(cond, r)
    for key, r in res["per_kind"].items():
        print(f"  {key:24s} n={r['n']:4d} pos med {r['pos_mm_median']:6.2f} p95 {r['pos_mm_p95']:6.2f} mm, "
              f"rot med {r['rot_deg_median']:6.2f} deg, flips {r['flip_pct']:5.1f}%")
    s = res["speed_ms_per_object"]
    print(f"speed per object, one BLAS thread: wall {s['median']:.1f} ms median, {s['p95']:.1f} ms p95; "
          f"CPU time {s['cpu_median']:.1f} ms median, {s['cpu_p95']:.1f} ms p95")


if __name__ == "__main__":
    main()
