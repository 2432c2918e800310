"""Memoised IK queries: the same target from the same reference is solved once.

Synthesis validates several alignments of one capture (symmetry turns, a smaller λ); they
share most keyposes, and each keypose is solved from the previous keypose's solution, so
the same (arm, target, reference) queries repeat. :class:`IKSolver` is a pure function of
them (its random seeds are fixed when it is made), so a memo keyed on their exact bytes
returns exactly what a new solve would.
"""

from __future__ import annotations

import numpy as np

from ..demo import Arm
from .ik import IKResult, IKSolver

MEMO_SIZE = 4096  # queries kept; the memo starts afresh when full (a capture needs a few hundred)


class CachedIK:
    """:meth:`IKSolver.solve` without a collision filter, memoised on its exact inputs."""

    def __init__(self, solver: IKSolver, size: int = MEMO_SIZE):
        self.solver, self.size = solver, size
        self._memo: dict[tuple, IKResult] = {}
        self.hits = 0

    def solve(self, arm: Arm, T_world_tcp: np.ndarray, q_ref: np.ndarray | None = None) -> IKResult:
        """As :meth:`IKSolver.solve` (``T_world_tcp`` (4, 4), ``q_ref`` (n,)); the returned
        ``q`` is the caller's own copy."""
        key = (Arm(arm), np.asarray(T_world_tcp, float).tobytes(), None if q_ref is None else np.asarray(q_ref, float).tobytes())
        res = self._memo.get(key)
        if res is None:
            if len(self._memo) >= self.size:
                self._memo.clear()
            res = self._memo[key] = self.solver.solve(arm, T_world_tcp, q_ref=q_ref)
        else:
            self.hits += 1
        return res._replace(q=res.q.copy())
