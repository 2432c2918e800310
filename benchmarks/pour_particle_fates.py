"""Where unscrew+pouring's liquid goes: the oracle's pour in one ood cell, particle by particle.

Evaluation-only diagnosis (it reads the twin's ground truth). Prints, for the scene's flask
and mug (or the instances given), the particles counted in the mug by the task's checker
after each pour keypose, and each particle's fate at the end: counted in the mug, in the
bore's corners (inside the square bore, outside the inscribed circle the checker counted before the fix),
fallen through the mug's bottom (seen inside the bore, then below it), spilled, or still in
the flask. ``--square-bottom`` was a what-if (the mug's closing plate as the bore's square
instead of the cylinder ``shapes.add_tube`` then gave every tube); the twin now closes such
tubes with the bore's polygon and counts the corners itself (``particles_in_mug``), so the
flag changes nothing, and the particles of the "corners" fate now count towards success.

    MUJOCO_GL=egl PYTHONPATH=src python benchmarks/pour_particle_fates.py [--cell 0] [--flask flask_tall]
        [--mug mug_square] [--square-bottom]
"""

from __future__ import annotations

import argparse
from collections import Counter

import numpy as np


def square_bottom() -> None:
    """Close square tubes of the mug's builder (``objects.mug``) with a square plate."""
    from bidemosyn.twin import shapes
    from bidemosyn.twin.objects import mug

    def add_tube(body, T, sides, inradius, wall, z0, z1, bottom=None, **kw):
        if sides != 4 or bottom is None:
            return shapes.add_tube(body, T, sides, inradius, wall, z0, z1, bottom, **kw)
        geoms = shapes.add_tube(body, T, sides, inradius, wall, z0, z1, None, **kw)
        return geoms + shapes.add_prism(body, T, 4, inradius + wall * 0.5, z0, z0 + bottom, **kw)

    mug.add_tube = add_tube


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cell", type=int, default=0, help="index of the ood split's every-cell scenes")
    ap.add_argument("--flask", default=None)
    ap.add_argument("--mug", default=None)
    ap.add_argument("--square-bottom", action="store_true")
    args = ap.parse_args()
    if args.square_bottom:
        square_bottom()
    from bidemosyn.geometry import T_inv, transform_points
    from bidemosyn.twin.executor import execute
    from bidemosyn.twin.objects import get_instance
    from bidemosyn.twin.oracle import demo_reference, retarget
    from bidemosyn.twin.sampler import sample_scenes
    from bidemosyn.twin.scene import build_scene
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.twin.tasks.pouring import particles_in_mug
    from bidemosyn.workcell import load_workcell

    task = get_task("unscrew+pouring")
    spec = sample_scenes(task, load_workcell("primary"), "ood", all_cells=True, seed=0)[args.cell]
    inst = {"bottle": args.flask or spec.instances["bottle"], "mug": args.mug or spec.instances["mug"]}
    scene = build_scene(task, inst, spec.placement)
    f, m = get_instance(inst["bottle"]), get_instance(inst["mug"])
    counted, entered, fell = [], set(), set()

    def mug_coords(s) -> np.ndarray:  # particles (N, 3) relative to the mug's axis at its rim's centre
        p = transform_points(T_inv(s.object_pose("mug")), s.data.xpos[s.particles])
        return p - [m.axis_x, 0.0, m.height / 2]

    def on_chunk(s) -> None:
        p = mug_coords(s)
        in_bore = (np.abs(p[:, :2]) < m.inner_r).all(axis=1) & (p[:, 2] < 0) & (p[:, 2] > -m.height)
        entered.update(np.flatnonzero(in_bore).tolist())
        fell.update(i for i in entered if p[i, 2] < -m.height - 0.004)

    def on_keypose(k, s) -> None:
        if k >= 29:
            counted.append((k, particles_in_mug(s)))

    res = execute(scene, retarget(task, demo_reference(task.name), scene), on_chunk=on_chunk, on_keypose=on_keypose)
    p = mug_coords(scene)
    pf = transform_points(T_inv(scene.object_pose("bottle")), scene.data.xpos[scene.particles])
    fates = Counter()
    for i, (q, b) in enumerate(zip(p, pf)):
        if np.hypot(b[0], b[1]) < f.radius and abs(b[2]) < f.total_h / 2:
            fates["in the flask"] += 1
        elif np.hypot(q[0], q[1]) < m.inner_r and -m.height < q[2] < 0.005:
            fates["counted in the mug"] += 1
        elif (np.abs(q[:2]) < m.inner_r).all() and -m.height < q[2] < 0:
            fates["in the bore's corners (counted since the twin fix)"] += 1
        elif i in fell:
            fates["fell through the mug's bottom"] += 1
        else:
            fates["spilled"] += 1
    print(f"{inst} square bottom: {args.square_bottom}; executed: {res.ok} {res.reason or ''}; "
          f"success: {bool(res.ok and task.check_success(scene))}")
    print("counted in the mug after keyposes 29-34:", counted)
    for fate, n in fates.most_common():
        print(f"  {n:2d} {fate}")


if __name__ == "__main__":
    main()
