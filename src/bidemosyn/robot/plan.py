"""Collision-free joint-space planning with OMPL RRT-Connect plus shortcutting.

Only the joints that differ between start and goal are planned (a segment where one arm
moves is a 6-D problem, not 12-D); the other joints stay fixed. The validity checker is a
plain Python callable around :class:`~bidemosyn.robot.collision.CollisionWorld`.

Determinism: every OMPL object that draws random numbers (the RRT-Connect sampler, the
path simplifier) takes its seed from OMPL's process-wide seed generator when it is made.
Each :func:`plan` resets that generator to :func:`plan_seed` (the config's seed and this
problem's start and goal) before it makes them, so a plan depends on its own inputs only,
not on what the process planned before (which worker took which capture, in what order).
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .path import RESOLUTION, first_invalid, interpolate
from ..errors import ConfigError


class PlanResult(NamedTuple):
    """``path`` (M, dim) from start to goal when ``success``; ``reason`` is ``ok``,
    ``start-invalid``, ``goal-invalid`` or ``no-path`` (nothing found within the time limit)."""

    success: bool
    path: np.ndarray
    reason: str
    seconds: float


@dataclass(frozen=True)
class PlannerConfig:
    """Attributes:
    timeout: seconds for RRT-Connect.
    max_checks: if > 0, a budget of state validity checks: planning stops there whatever
        the machine's load, so success and failure repeat run to run (the timeout then
        only guards against a pathological case).
    resolution: largest joint step (rad) between checked states along motions.
    range_: RRT-Connect extension length (rad, L2); 0 lets OMPL choose (20 % of the
        space diagonal, several radians for arms: longer edges and paths, slower here).
        0.5 rad: shorter edges let more plans succeed within a ``max_checks`` budget, and
        every failed plan sends its capture through more alignments.
    simplify: shortcut and smooth the raw path.
    seed: base seed of the planner's random numbers; each plan draws from
        :func:`plan_seed` of it and the problem, so the same problem gives the same path
        whatever was planned before (given ``max_checks``: a plan ended by ``timeout``
        depends on the machine's speed).
    """

    timeout: float = 1.0
    max_checks: int = 0
    resolution: float = RESOLUTION
    range_: float = 0.5
    simplify: bool = True
    seed: int = 0

    def __post_init__(self) -> None:
        if self.timeout <= 0 or self.resolution <= 0 or self.range_ < 0 or self.max_checks < 0:
            raise ConfigError("PlannerConfig: timeout and resolution must be positive, range_ and max_checks non-negative, "
                              f"got {self.timeout}, {self.resolution}, {self.range_}, {self.max_checks}", "timeout")


def plan_seed(seed: int, start: np.ndarray, goal: np.ndarray) -> int:
    """The OMPL seed (1 .. 2**31 - 1; OMPL ignores 0) of one problem: a hash of the base
    ``seed`` and the exact ``start`` and ``goal`` ((dim,) float64 each)."""
    h = hashlib.blake2b(digest_size=8)
    h.update(np.int64(seed).tobytes())
    for x in (start, goal):
        h.update(np.ascontiguousarray(x, dtype=np.float64).tobytes())
    return int.from_bytes(h.digest(), "little") % (2**31 - 1) + 1


def _reseed(ou, seed: int) -> None:
    """Reset OMPL's seed generator: the random objects made next get seeds from ``seed``.
    (OMPL logs an error when this happens after its first random number: that warning is
    about objects already made, which :func:`plan` never reuses, so it is silenced.)"""
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    try:
        ou.RNG.setSeed(seed)
    finally:
        ou.setLogLevel(ou.LogLevel.LOG_WARN)


def plan(
    start: np.ndarray,
    goal: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    valid: Callable[[np.ndarray], bool],
    config: PlannerConfig = PlannerConfig(),
    groups: Sequence[slice] | None = None,
) -> PlanResult:
    """Plan from ``start`` to ``goal`` ((dim,) each) inside ``[lower, upper]``.

    ``groups`` (e.g. one slice per arm): a group whose start and goal agree stays still and
    is left out of the search; a group that moves is searched in all its dimensions, so a
    detour may use every joint of a moving arm. Without groups every dimension is searched.
    """
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    t0 = time.perf_counter()
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    if not valid(start):
        return PlanResult(False, start[None], "start-invalid", time.perf_counter() - t0)
    if not valid(goal):
        return PlanResult(False, start[None], "goal-invalid", time.perf_counter() - t0)
    if groups is None:
        groups = [slice(0, len(start))]
    moving = np.concatenate(
        [np.arange(len(start))[g] for g in groups if np.any(np.abs(goal[g] - start[g]) > 1e-9)] or [np.zeros(0, int)]
    ).astype(int)
    if len(moving) == 0:
        return PlanResult(True, start[None], "ok", time.perf_counter() - t0)
    _reseed(ou, plan_seed(config.seed, start, goal))  # before any OMPL object that draws numbers
    k = len(moving)
    space = ob.RealVectorStateSpace(k)
    bounds = ob.RealVectorBounds(k)
    lo = np.minimum(lower[moving], np.minimum(start[moving], goal[moving]))
    hi = np.maximum(upper[moving], np.maximum(start[moving], goal[moving]))
    for i in range(k):
        bounds.setLow(i, float(lo[i]))
        bounds.setHigh(i, float(hi[i]))
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    x = start.copy()
    slots = list(enumerate(moving.tolist()))  # (state index, joint index) as Python ints: cheaper per check

    def full(state) -> np.ndarray:
        for i, j in slots:
            x[j] = state[i]
        return x

    checks = [0]

    def checked(state) -> bool:
        checks[0] += 1
        return bool(valid(full(state)))

    ss.setStateValidityChecker(checked)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(config.resolution / space.getMaximumExtent())
    planner = og.RRTConnect(si)
    if config.range_ > 0:
        planner.setRange(config.range_)
    ss.setPlanner(planner)
    s, g = space.allocState(), space.allocState()
    for i in range(k):
        s[i], g[i] = float(start[moving[i]]), float(goal[moving[i]])
    ss.setStartAndGoalStates(s, g)
    simplifier = og.PathSimplifier(si)
    deadline = t0 + config.timeout
    budget = config.max_checks if config.max_checks > 0 else None
    while time.perf_counter() < deadline and (budget is None or checks[0] < budget):
        ss.clear()  # a retry starts a fresh search
        stop = ob.PlannerTerminationCondition(
            lambda: time.perf_counter() > deadline or (budget is not None and checks[0] >= budget)
        )
        solved = ss.solve(stop)
        del stop
        if not solved or not ss.haveExactSolutionPath():
            break
        path = ss.getSolutionPath()
        if config.simplify:
            simplifier.reduceVertices(path)
            simplifier.partialShortcutPath(path)
            simplifier.reduceVertices(path)
        out = np.repeat(start[None], path.getStateCount(), axis=0)
        for j in range(path.getStateCount()):
            st = path.getState(j)
            for i in range(k):
                out[j, moving[i]] = st[i]
        out[0], out[-1] = start, goal
        # OMPL checks motions at an L2 resolution; confirm every segment at ours (L-inf)
        if all(first_invalid(interpolate(a, b, config.resolution), valid) < 0 for a, b in zip(out[:-1], out[1:])):
            return PlanResult(True, out, "ok", time.perf_counter() - t0)
    return PlanResult(False, start[None], "no-path", time.perf_counter() - t0)
