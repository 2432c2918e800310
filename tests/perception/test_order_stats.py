"""``order_stats.median`` and ``percentile`` return exactly numpy's values and dtypes."""

import numpy as np
import pytest

from bidemosyn.perception.order_stats import median, percentile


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


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("q", [[0.5, 99.5], [1, 99], [5, 95], [0, 100], (25, 50, 75)])
def test_percentile_equals_numpy_bit_for_bit(dtype, q):
    rng = np.random.default_rng(4)
    for n in list(range(1, 10)) + [27, 100, 1501]:
        x = np.round(rng.normal(size=n), 1 + n % 3).astype(dtype)  # ties too
        X = np.stack([x, -x], axis=1)
        for got, want in ((percentile(x, q), np.percentile(x, q)), (percentile(X, q, axis=0), np.percentile(X, q, axis=0))):
            assert got.dtype == want.dtype and got.shape == want.shape
            assert np.array_equal(got, want) and np.array_equal(np.signbit(got), np.signbit(want))


def test_percentile_nan_and_fallbacks():
    x = np.array([1.0, np.nan, 3.0, 2.0])
    assert np.isnan(percentile(x, [10, 90])).all()
    X = np.array([[1.0, 2.0], [np.nan, 3.0], [5.0, 4.0]])
    got = percentile(X, [50], axis=0)
    assert np.isnan(got[0, 0]) and got[0, 1] == 3.0
    assert percentile(np.arange(5), [50])[0] == 2.0  # integers: numpy's own
    assert percentile(np.arange(5.0), 50) == 2.0


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("q", [0, 0.5, 5, 50, 90, 99.5, 100, 33.3])
def test_percentile_of_a_scalar_q_equals_numpy_bit_for_bit(dtype, q):
    rng = np.random.default_rng(5)
    for n in list(range(1, 10)) + [27, 100, 1501]:
        x = np.round(rng.normal(size=n), 1 + n % 3).astype(dtype)
        if n == 7:
            x[3] = np.nan
        X = np.stack([x, -x], axis=1)
        for got, want in ((percentile(x, q), np.percentile(x, q)), (percentile(X, q, axis=0), np.percentile(X, q, axis=0))):
            assert np.asarray(got).dtype == np.asarray(want).dtype and np.shape(got) == np.shape(want)
            assert np.array_equal(got, want, equal_nan=True) and np.array_equal(np.signbit(got), np.signbit(want))
