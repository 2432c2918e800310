"""Path validation between consecutive keyposes (section IV-C.1): straight joint-space
segments checked at a fixed resolution, RRT-Connect where a straight segment collides."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from .collision import CollisionWorld
from .path import DualArmSpace, first_invalid, interpolate
from .plan import PlannerConfig, plan


class SegmentResult(NamedTuple):
    """One keypose-to-keypose segment: ``path`` (M, dim) includes both ends; ``planned`` is
    True when the straight segment collided and RRT-Connect replaced it; ``reason`` is
    ``ok``, ``keypose-collision`` or the planner's reason; ``pairs`` names the colliding
    bodies and ``depth`` (m) how far the deepest of them penetrates; ``end`` is the end (0 or
    1) that collides for ``keypose-collision``, else -1."""

    free: bool
    path: np.ndarray
    planned: bool
    reason: str
    pairs: tuple[tuple[str, str], ...]
    depth: float = 0.0
    end: int = -1


class ValidationResult(NamedTuple):
    """A whole trajectory: ``path`` (M, dim) concatenates the segments; ``failed_segment``
    is the index of the first bad segment or -1; ``seconds`` of wall time."""

    success: bool
    path: np.ndarray
    reason: str
    segments: tuple[SegmentResult, ...]
    failed_segment: int
    seconds: float


class TrajectoryValidator:
    """Validates dual-arm joint-space waypoints (K, dim) in a :class:`CollisionWorld`.

    Args:
        world: the collision world (its attachments and gripper states apply to every
            segment; change them between calls for grasp/carry phases).
        planner: planner settings; ``planner.resolution`` is also the straight-segment
            checking resolution.
        replan: plan around collisions (False: a colliding segment fails).
    """

    def __init__(self, world: CollisionWorld, planner: PlannerConfig = PlannerConfig(), replan: bool = True):
        self.world, self.planner, self.replan = world, planner, replan
        self.space = DualArmSpace(world.robot)
        self._lo, self._hi = self.space.lower - 1e-9, self.space.upper + 1e-9  # per check: no temporaries

    def within_limits(self, x: np.ndarray) -> bool:
        """True when the stacked configuration (dim,) is within both arms' joint limits."""
        return not ((x < self._lo).any() or (x > self._hi).any())

    def valid(self, x: np.ndarray) -> bool:
        """True when the stacked configuration (dim,) is within limits and collision-free."""
        return self.within_limits(x) and self.world.is_free_stacked(x)

    def segment(self, qa: np.ndarray, qb: np.ndarray, before_plan: Callable[[np.ndarray], None] | None = None) -> SegmentResult:
        """Validate (and if needed plan) the motion from ``qa`` to ``qb`` ((dim,) each);
        ``before_plan`` gets the straight segment's states (M, dim) before a plan replaces it
        (to bound the detour by the straight motion, e.g. a carried object's tilt)."""
        for end, q in enumerate((qa, qb)):
            if not self.valid(q):
                rep = self.world.check(self.space.split(q))
                return SegmentResult(False, np.stack([qa, qb]), False, "keypose-collision", rep.pairs, rep.depth, end)
        states = interpolate(qa, qb, self.planner.resolution)
        # states between two in-limit ends are in limits (the box is convex): check collisions only
        bad = first_invalid(states[1:-1], self.world.is_free_stacked)
        bad = bad + 1 if bad >= 0 else -1
        if bad < 0:
            return SegmentResult(True, np.stack([qa, qb]), False, "ok", ())
        rep = self.world.check(self.space.split(states[bad]))
        pairs = rep.pairs
        if not self.replan:
            return SegmentResult(False, np.stack([qa, qb]), False, "collision", pairs, rep.depth)
        if before_plan is not None:
            before_plan(states)
        # both ends are in limits, so the planner's box is the limits' box: it samples and
        # interpolates inside it, and only collisions need checking
        res = plan(qa, qb, self.space.lower, self.space.upper, self.world.is_free_stacked, self.planner,
                   list(self.space.slices.values()))
        return SegmentResult(res.success, res.path if res.success else np.stack([qa, qb]), True, res.reason, pairs, rep.depth)

    def validate(self, waypoints: np.ndarray) -> ValidationResult:
        """Validate every consecutive pair of ``waypoints`` (K, dim); stops at the first failure."""
        t0 = time.perf_counter()
        wp = np.asarray(waypoints, float)
        if wp.ndim != 2 or wp.shape[1] != self.space.dim:
            raise ValueError(f"waypoints must be (K, {self.space.dim}), got {wp.shape}")
        segments, parts = [], [wp[:1]]
        for k in range(len(wp) - 1):
            seg = self.segment(wp[k], wp[k + 1])
            segments.append(seg)
            if not seg.free:
                return ValidationResult(False, np.concatenate(parts), seg.reason, tuple(segments), k, time.perf_counter() - t0)
            parts.append(seg.path[1:])
        if len(wp) == 1 and not self.valid(wp[0]):
            return ValidationResult(False, wp, "keypose-collision", (), 0, time.perf_counter() - t0)
        return ValidationResult(True, np.concatenate(parts), "ok", tuple(segments), -1, time.perf_counter() - t0)
