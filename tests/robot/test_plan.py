"""A plan depends on its own inputs only: not on what the process planned before."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

from bidemosyn.robot.plan import PlannerConfig, plan, plan_seed

LOWER, UPPER = -2.0 * np.ones(4), 2.0 * np.ones(4)
CONFIG = PlannerConfig(timeout=10.0, max_checks=6000, range_=0.5)
# joints 0-1 and 2-3 are two "arms"; a wall at |x0| < 0.2 blocks x1 < 0.8
A = (np.array([-1.0, 0.0, 0.3, 0.0]), np.array([1.0, 0.0, 0.3, 0.0]))
B = (np.array([-1.0, -1.0, 0.0, 0.5]), np.array([1.0, -0.5, 0.2, 0.0]))


def valid(x: np.ndarray) -> bool:
    return not (abs(x[0]) < 0.2 and x[1] < 0.8)


def _plan(problem, config: PlannerConfig = CONFIG) -> np.ndarray:
    res = plan(*problem, LOWER, UPPER, valid, config, groups=[slice(0, 2), slice(2, 4)])
    assert res.success, res.reason
    return res.path


def test_same_problem_same_path_whatever_came_before() -> None:
    first = _plan(A)
    assert len(first) > 2, "the wall must force a detour"
    _plan(B)
    _plan(B)
    assert np.array_equal(_plan(A), first)
    # the seed matters: some base seeds give another detour
    others = [_plan(A, PlannerConfig(CONFIG.timeout, CONFIG.max_checks, range_=CONFIG.range_, seed=s)) for s in (1, 2, 3)]
    assert any(not np.array_equal(p, first) for p in others)


def test_a_fresh_process_plans_the_same_path(tmp_path: Path) -> None:
    _plan(B)
    after_b = _plan(A)
    out = tmp_path / "fresh.npy"
    code = (
        "import sys, numpy as np; sys.path[:0] = sys.argv[2:];"
        "import test_plan as t; np.save(sys.argv[1], t._plan(t.A))"
    )
    src = Path(__file__).resolve().parents[2] / "src"
    subprocess.run([sys.executable, "-c", code, str(out), str(Path(__file__).parent), str(src)], check=True, timeout=60)
    assert np.array_equal(np.load(out), after_b)


def test_plan_seed_is_nonzero_and_depends_on_every_input() -> None:
    s0 = plan_seed(0, *A)
    assert 1 <= s0 < 2**31 and s0 == plan_seed(0, A[0].copy(), A[1].copy())
    assert len({s0, plan_seed(1, *A), plan_seed(0, *B), plan_seed(0, A[1], A[0])}) == 4
