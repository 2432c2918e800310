"""The segmenter's assignment solver gives scipy's minimum cost (without importing scipy)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from bidemosyn.perception.segment.assign import min_cost_assignment


@pytest.mark.parametrize("shape", [(1, 1), (2, 5), (3, 3), (5, 2), (4, 8), (6, 6)])
def test_minimum_cost_and_scipy_conventions(shape):
    rng = np.random.default_rng(sum(shape))
    for _ in range(50):
        cost = rng.random(shape)
        cost[rng.random(shape) < 0.3] = 1e6  # infeasible pairs, as the segmenter marks them
        rows, cols = min_cost_assignment(cost)
        ref = linear_sum_assignment(cost)
        assert len(rows) == min(shape) and np.all(np.diff(rows) > 0)
        assert len(set(cols.tolist())) == len(cols)
        assert cost[rows, cols].sum() == pytest.approx(cost[ref].sum(), rel=1e-12)


def test_known_answer_and_empty():
    cost = np.array([[4.0, 1.0, 3.0], [2.0, 0.0, 5.0], [3.0, 2.0, 2.0]])
    rows, cols = min_cost_assignment(cost)
    assert rows.tolist() == [0, 1, 2] and cols.tolist() == [1, 0, 2]
    for empty in (np.zeros((0, 3)), np.zeros((2, 0))):
        r, c = min_cost_assignment(empty)
        assert r.size == 0 and c.size == 0
    with pytest.raises(ValueError, match="2-D"):
        min_cost_assignment(np.zeros(3))
