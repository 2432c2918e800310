"""Collected.cloud_rows: each row gets its episode's cloud, for any row range."""

import numpy as np

from bidemosyn.dataset.collect import Collected


def test_cloud_rows_repeat_each_episode_cloud_on_its_rows():
    rng = np.random.default_rng(0)
    clouds = rng.random((3, 5, 6)).astype(np.float32)
    ks = np.array([2, 4, 1])
    ends = np.cumsum(ks)
    col = Collected(["a", "b", "c"], [{}] * 3, {}, ends, {}, ends, clouds)
    full = np.repeat(clouds, ks, axis=0)
    assert np.array_equal(col.cloud_rows(), full)
    for start in range(8):
        for stop in range(start, 8):
            assert np.array_equal(col.cloud_rows(start, stop), full[start:stop])
