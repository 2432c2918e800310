"""Per-check cost of the collision world with each obstacle shape (the same 4000 random dual-arm
configurations near home), and the cost of reshaping an obstacle in place (set_object).

    PYTHONPATH=src python benchmarks/bench_collision_shapes.py
"""
import time

import numpy as np

from bidemosyn.demo import ARMS
from bidemosyn.geometry import make_T
from bidemosyn.robot import CollisionWorld, Obstacle, RobotModel
robot = RobotModel.from_workcell("primary")
w = CollisionWorld(robot, [Obstacle.box(n, make_T(p=[0, 0, -1.0 - i]), [0.01] * 3) for i, n in enumerate(("a", "b"))],
                   allow=[("a", "b")])
rng = np.random.default_rng(0)
home = np.concatenate([robot.home(a) for a in ARMS])
X = home + rng.uniform(-0.4, 0.4, (4000, len(home)))
for shape in ("box", "cylinder", "mug", "cylinder_x"):
    w.set_object("a", make_T(p=[0.15, -0.05, 0.05]), shape, [0.065, 0.047, 0.043])
    w.set_object("b", make_T(p=[-0.2, -0.05, 0.09]), shape, [0.032, 0.032, 0.086])
    best = []
    for rep in range(3):
        t = time.perf_counter(); free = sum(w.is_free_stacked(x) for x in X); best.append(time.perf_counter() - t)
    print(f"{shape:10s} {min(best) / len(X) * 1e6:6.1f} us/check  free {free}/{len(X)}")
t = time.perf_counter()
for i in range(2000):
    w.set_object("a", make_T(p=[0.15, -0.05, 0.05]), ("box", "mug")[i % 2], [0.065, 0.047, 0.043])
print(f"set_object {(time.perf_counter() - t) / 2000 * 1e6:.1f} us")
