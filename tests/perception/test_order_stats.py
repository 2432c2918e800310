"""``order_stats.median`` returns exactly ``np.median``'s value and dtype."""

import numpy as np
import pytest

from bidemosyn.perception.order_stats import median


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_median_equals_numpy_bit_for_bit(dtype):
    rng = np.random.default_rng(3)
    for n in list(range(1, 12)) + [99, 100, 1500, 1501]:
        for case in range(4):
            x = (rng.normal(size=n) * 10.0 ** rng.integers(-4, 2)).astype(dtype)
            if case == 1:
                x = np.round(x, 1)  # ties
            if case == 2:
                x[rng.random(n) < 0.5] = -0.0  # a -0.0 median is +0.0 in numpy
            X = x.reshape(-1, 1) if case != 3 else np.stack([x, -x, x * 2], axis=1)
            for got, want in ((median(x), np.median(x)), (median(X, axis=0), np.median(X, axis=0))):
                assert np.asarray(got).dtype == np.asarray(want).dtype
                assert np.array_equal(got, want) and np.array_equal(np.signbit(got), np.signbit(want))


def test_median_nan_and_fallbacks():
    x = np.array([1.0, np.nan, 3.0])
    assert np.isnan(median(x))
    X = np.array([[1.0, 2.0], [np.nan, 3.0], [5.0, 4.0]])
    got = median(X, axis=0)
    assert np.isnan(got[0]) and got[1] == 3.0
    assert median(np.array([3, 1, 2])) == 2.0  # integers: numpy's own
    assert median(np.arange(6.0).reshape(2, 3), axis=1).tolist() == [1.0, 4.0]
