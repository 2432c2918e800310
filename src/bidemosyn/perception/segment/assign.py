"""Minimum-cost assignment of a small cost matrix (objects to clusters), without SciPy.

Importing ``scipy.optimize`` costs about 0.3-0.5 s of CPU per process, more than all the
assignments of a synthesis run; the matrices here are a few objects by a few clusters, for
which an exact dynamic programme over subsets of the smaller side is instant.
"""

from __future__ import annotations

import numpy as np

MAX_SMALL_SIDE = 12  # 2^12 subsets; larger matrices go to scipy


def min_cost_assignment(cost: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(rows, cols)`` of a minimum-cost assignment of ``cost`` (n, m), like
    ``scipy.optimize.linear_sum_assignment``: min(n, m) pairs, ``rows`` ascending, every
    row and column used at most once."""
    cost = np.asarray(cost, dtype=float)
    if cost.ndim != 2:
        raise ValueError(f"cost must be a 2-D matrix, got shape {cost.shape}")
    n, m = cost.shape
    if min(n, m) == 0:
        return np.zeros(0, int), np.zeros(0, int)
    if min(n, m) > MAX_SMALL_SIDE:
        from scipy.optimize import linear_sum_assignment

        return linear_sum_assignment(cost)
    transposed = n > m
    c = cost.T if transposed else cost  # k <= columns; every one of the k rows gets a column
    k, cols = c.shape
    full = (1 << k) - 1
    inf = float("inf")
    best = [inf] * (1 << k)
    best[0] = 0.0
    choice: list[list[int]] = []  # per column: the row it took for each reached subset (-1: none)
    for j in range(cols):
        col = c[:, j].tolist()
        new, took = best[:], [-1] * (1 << k)
        for mask in range(full + 1):
            b = best[mask]
            if b == inf:
                continue
            for r in range(k):
                bit = 1 << r
                if not mask & bit and b + col[r] < new[mask | bit]:
                    new[mask | bit] = b + col[r]
                    took[mask | bit] = r
        best = new
        choice.append(took)
    pairs, mask = [], full
    for j in range(cols - 1, -1, -1):  # walk back: which column took which row
        r = choice[j][mask]
        if r >= 0:
            pairs.append((r, j))
            mask ^= 1 << r
    rows_, cols_ = (np.array([p[1] for p in pairs]), np.array([p[0] for p in pairs])) if transposed else \
        (np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs]))
    order = np.argsort(rows_, kind="stable")
    return rows_[order].astype(int), cols_[order].astype(int)
