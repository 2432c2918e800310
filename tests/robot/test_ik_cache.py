"""Memoised IK returns exactly what a fresh solve returns, as the caller's own copy."""

from __future__ import annotations

import numpy as np

from bidemosyn.demo import Arm
from bidemosyn.geometry import make_T, rot_x
from bidemosyn.robot import IKSolver, RobotModel
from bidemosyn.robot.ik import IKConfig
from bidemosyn.robot.ik_cache import CachedIK


def test_cached_ik_matches_a_fresh_solve(primary: RobotModel) -> None:
    cfg = IKConfig(n_seeds=8)
    cached, fresh = CachedIK(IKSolver(primary, cfg), size=2), IKSolver(primary, cfg)
    targets = [make_T(rot_x(np.pi), [-0.2 + 0.03 * i, 0.05, 0.3]) for i in range(3)]
    ref = primary.home(Arm.LEFT)
    first = [cached.solve(Arm.LEFT, T, q_ref=ref) for T in targets]  # the third clears the full memo
    again = cached.solve(Arm.LEFT, targets[2], q_ref=ref)
    assert cached.hits == 1
    for T, res in zip(targets, first):
        want = fresh.solve(Arm.LEFT, T, q_ref=ref)
        assert res.success and np.array_equal(res.q, want.q) and res.reason == want.reason
    assert np.array_equal(again.q, first[2].q)
    again.q[:] = 0.0  # the caller may change its copy
    assert np.array_equal(cached.solve(Arm.LEFT, targets[2], q_ref=ref).q, first[2].q)
    other_ref = cached.solve(Arm.LEFT, targets[2], q_ref=ref + 0.01)
    assert cached.hits == 2, "another reference is another query"
    assert other_ref.success
