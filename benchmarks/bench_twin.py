"""Twin speed benchmark: one capture (settle + render) and one episode replay per task.

Run: MUJOCO_GL=egl PYTHONPATH=src python benchmarks/bench_twin.py [--repeats 3]
Targets (docs/tasks.md): capture <= 0.3 s; replay <= 2 s (rigid tasks), <= 6 s (particles).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

os.environ.setdefault("MUJOCO_GL", "egl")

from bidemosyn.twin.executor import execute  # noqa: E402
from bidemosyn.twin.oracle import demo_reference, retarget  # noqa: E402
from bidemosyn.twin.render import render_capture  # noqa: E402
from bidemosyn.twin.sampler import sample_scenes  # noqa: E402
from bidemosyn.twin.scene import build_scene  # noqa: E402
from bidemosyn.twin.tasks import get_task  # noqa: E402
from bidemosyn.workcell import load_workcell  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    wc = load_workcell("primary")
    print(f"{'task':10s} {'build ms':>9s} {'settle ms':>9s} {'render ms':>9s} {'capture ms':>10s} "
          f"{'replay s':>9s} {'sim s':>6s} {'ok':>4s}")
    for name in ("plugpen", "unscrew", "pouring"):
        task = get_task(name)
        ref = demo_reference(name)
        build, settle, render, replay, sim, ok = [], [], [], [], [], 0
        specs = sample_scenes(task, wc, count=args.repeats, seed=7)
        render_capture(build_scene(task))  # warm the GL context once per process
        for spec in specs:
            t0 = time.perf_counter()
            scene = build_scene(task, spec.instances, spec.placement, settle=False)
            t1 = time.perf_counter()
            scene.settle()
            t2 = time.perf_counter()
            render_capture(scene)
            t3 = time.perf_counter()
            res = execute(scene, retarget(task, ref, scene))
            ok += bool(res.ok and task.check_success(scene))
            build.append(t1 - t0), settle.append(t2 - t1), render.append(t3 - t2)
            replay.append(res.wall_time), sim.append(res.sim_time)
        med = statistics.median
        print(f"{name:10s} {med(build) * 1e3:9.0f} {med(settle) * 1e3:9.0f} {med(render) * 1e3:9.0f} "
              f"{(med(settle) + med(render)) * 1e3:10.0f} {med(replay):9.2f} {med(sim):6.1f} {ok:>2d}/{len(specs)}")


if __name__ == "__main__":
    main()
