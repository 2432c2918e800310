"""The ``bidemosyn robot check`` protocol: IK, validation and planning figures.

* IK: targets are FK of random collision-free, non-singular configurations within the
  limits (arms alternating); each IK is seeded from home; success = within 1 mm and 0.5 deg.
* Validation: 8-keypose dual-arm trajectories of task-like TCP poses (a random walk of at
  most 12 cm and 30 deg yaw per keypose, IK chained from home), kept when every straight
  segment is free; the figure is the time of one full validation at the fixed resolution.
* Planning: instances of the named blocked scenes (``scenes.BLOCKED_SCENES``) for both arms;
  the figure is the time of one RRT-Connect plan with shortcutting.
* Workspace reach: the share of its own half of the workspace each arm reaches top-down,
  and of the whole workspace some arm reaches (:mod:`.workspace_reach`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..demo import ARMS
from ..workcell import Workcell
from .collision import CollisionWorld
from .ik import IKSolver
from .model import RobotModel
from .plan import plan
from .scenes import BLOCKED_SCENES, blocked_scene, tcp_walk
from .validate import TrajectoryValidator
from .workspace_reach import ReachConfig, WorkspaceReach, workspace_reach

POS_TOL, ROT_TOL = 1e-3, np.deg2rad(0.5)


class CheckReport(NamedTuple):
    """Medians in milliseconds; ``n_*`` count the measured cases."""

    ik_success: float
    ik_ms_median: float
    validate_ms_median: float
    plan_ms_median: float
    n_ik: int
    n_validate: int
    n_plan: int
    plan_success: float
    reach: WorkspaceReach | None = None  # None when not probed

    def summary(self) -> dict[str, float | dict[str, float] | None]:
        """The figures of the CLI's JSON output (``plan_success``: share of blocked scenes
        planned; ``workspace_reach``: :meth:`~.workspace_reach.WorkspaceReach.summary`); a median of
        no measured case is None (JSON null), never NaN."""
        figures = {"ik_success": self.ik_success, "ik_ms_median": self.ik_ms_median,
                   "validate_ms_median": self.validate_ms_median, "plan_ms_median": self.plan_ms_median,
                   "plan_success": self.plan_success}
        out: dict = {k: (round(v, 4) if np.isfinite(v) else None) for k, v in figures.items()}
        if self.reach is not None:
            out["workspace_reach"] = self.reach.summary()
        return out


Progress = Callable[[str, int, int], None]


def run_check(
    workcell: Workcell | str | Path | RobotModel, samples: int = 200, seed: int = 0, progress: Progress | None = None,
    reach: ReachConfig | None = ReachConfig(),
) -> CheckReport:
    """Run the protocol with ``samples`` IK targets (and samples // 10, at least 5,
    trajectories and blocked scenes), and the workspace-reach probe unless ``reach`` is None."""
    robot = workcell if isinstance(workcell, RobotModel) else RobotModel.from_workcell(workcell)
    rng = np.random.default_rng(seed)
    tick = progress or (lambda stage, i, n: None)
    ik = IKSolver(robot)
    world = CollisionWorld(robot)
    ok, ik_ms = _ik_figures(robot, ik, world, rng, samples, tick)
    n_more = max(5, samples // 10)
    val_ms = _validation_figures(robot, ik, world, rng, n_more, tick)
    plan_ms, plan_ok = _planning_figures(robot, ik, rng, n_more, tick)
    tick("workspace reach", 0, 1)
    reached = workspace_reach(robot, world, reach) if reach is not None else None
    tick("workspace reach", 1, 1)
    return CheckReport(
        ik_success=float(np.mean(ok)) if ok else 0.0,
        ik_ms_median=_median(ik_ms),
        validate_ms_median=_median(val_ms),
        plan_ms_median=_median(plan_ms),
        n_ik=len(ok),
        n_validate=len(val_ms),
        n_plan=len(plan_ms),
        plan_success=float(np.mean(plan_ok)) if plan_ok else 0.0,
        reach=reached,
    )


def _median(x: list[float]) -> float:
    return float(np.median(x)) if x else float("nan")


def _ik_figures(robot, ik: IKSolver, world: CollisionWorld, rng, samples: int, tick: Progress):
    ok, ms = [], []
    for i in range(samples):
        arm = ARMS[i % 2]
        a = robot.arms[arm]
        for _ in range(1000):
            q = a.random_q(rng)
            if ik.singular_value(a, q) > 2 * ik.min_singular_value and world.is_free({arm: q}):
                break
        T = robot.fk(arm, q)
        t0 = time.perf_counter()
        res = ik.solve(arm, T)
        ms.append(1000 * (time.perf_counter() - t0))
        ok.append(bool(res.success) and _close(robot.fk(arm, res.q), T) and a.within_limits(res.q))
        tick("ik", i + 1, samples)
    return ok, ms


def _close(T: np.ndarray, T_ref: np.ndarray) -> bool:
    dp = np.linalg.norm(T[:3, 3] - T_ref[:3, 3])
    c = (np.trace(T[:3, :3].T @ T_ref[:3, :3]) - 1) / 2
    return bool(dp <= POS_TOL and np.arccos(np.clip(c, -1, 1)) <= ROT_TOL)


def _keyposes(robot, ik: IKSolver, world: CollisionWorld, rng, k: int = 8) -> np.ndarray | None:
    """(k, dim) chained IK of task-like poses for both arms, each keypose collision-free."""
    poses = {arm: tcp_walk(rng, robot.workcell, arm, k) for arm in ARMS}
    rows, prev = [], {a: robot.arms[a].home for a in ARMS}
    for i in range(k):
        q = {}
        for arm in ARMS:
            res = ik.solve(arm, poses[arm][i], q_ref=prev[arm], is_free=lambda x, arm=arm: world.is_free({arm: x}))
            if not res.success:
                return None
            q[arm] = res.q
        if not world.is_free(q):
            return None
        rows.append(np.concatenate([q[a] for a in ARMS]))
        prev = q
    return np.stack(rows)


def _validation_figures(robot, ik, world, rng, n: int, tick: Progress) -> list[float]:
    validator = TrajectoryValidator(world, replan=False)
    ms: list[float] = []
    for _ in range(50 * n):
        if len(ms) >= n:
            break
        wp = _keyposes(robot, ik, world, rng)
        if wp is None:
            continue
        t0 = time.perf_counter()
        res = validator.validate(wp)
        dt = 1000 * (time.perf_counter() - t0)
        if res.success:  # the figure is for trajectories whose straight paths are free
            ms.append(dt)
            tick("validate", len(ms), n)
    return ms


def _planning_figures(robot, ik: IKSolver, rng, n: int, tick: Progress) -> tuple[list[float], list[bool]]:
    ms: list[float] = []
    ok: list[bool] = []
    for i in range(50 * n):
        if len(ms) >= n:
            break
        name, arm = BLOCKED_SCENES[i % len(BLOCKED_SCENES)], ARMS[(i // len(BLOCKED_SCENES)) % 2]
        scene = blocked_scene(name, rng, robot.workcell, arm)
        world = CollisionWorld(robot, [scene.obstacle])
        s = ik.solve(arm, scene.T_start, is_free=lambda q: world.is_free({arm: q}))
        g = ik.solve(arm, scene.T_goal, q_ref=s.q, is_free=lambda q: world.is_free({arm: q}))
        if not (s.success and g.success):
            continue
        validator = TrajectoryValidator(world, replan=False)
        x0, x1 = validator.space.join({arm: s.q}), validator.space.join({arm: g.q})
        if validator.segment(x0, x1).reason != "collision":
            continue  # the straight path happened to be free: not a blocked case
        t0 = time.perf_counter()
        res = plan(x0, x1, validator.space.lower, validator.space.upper, validator.valid, validator.planner,
                   list(validator.space.slices.values()))
        ms.append(1000 * (time.perf_counter() - t0))
        ok.append(res.success)
        tick("plan", len(ms), n)
    return ms, ok
