import numpy as np
import pytest
from scipy.spatial import cKDTree

from bidemosyn.dataset import fps_sample
from bidemosyn.dataset.fps import fps_sample_numpy


def _cloud(n, seed=0):
    rng = np.random.default_rng(seed)
    return np.concatenate([rng.normal(size=(n, 3)), rng.uniform(0, 1, (n, 3))], axis=1).astype(np.float32)


def _rows_of(sample, cloud):
    """Index in ``cloud`` of every row of ``sample`` (they must be actual rows)."""
    lookup = {r.tobytes(): i for i, r in enumerate(cloud)}
    return np.array([lookup[r.tobytes()] for r in sample])


@pytest.mark.parametrize("n_points", [3000, 30000])  # both kd-tree heights
def test_fps_returns_distinct_input_rows_deterministically(n_points):
    cloud = _cloud(n_points)
    a, b = fps_sample(cloud, 256, seed=3), fps_sample(cloud, 256, seed=3)
    np.testing.assert_array_equal(a, b)
    idx = _rows_of(a, cloud)  # rgb travels with its xyz
    assert a.shape == (256, 6) and len(set(idx)) == 256
    assert not np.array_equal(fps_sample(cloud, 256, seed=4), a)


def test_fps_spreads_points_better_than_random():
    cloud = _cloud(5000)
    fps = fps_sample(cloud, 128, seed=0)
    rand = cloud[np.random.default_rng(0).choice(5000, 128, replace=False)]
    cover_fps = cKDTree(fps[:, :3]).query(cloud[:, :3])[0].max()
    cover_rand = cKDTree(rand[:, :3]).query(cloud[:, :3])[0].max()
    assert cover_fps < 0.7 * cover_rand


def _cover_and_separation(sample, cloud):
    cover = cKDTree(sample[:, :3]).query(cloud[:, :3])[0].max()
    sep = cKDTree(sample[:, :3]).query(sample[:, :3], k=2)[0][:, 1].min()
    return cover, sep


@pytest.mark.parametrize("n_points", [2000, 25000])
def test_fps_has_the_farthest_point_property_like_the_numpy_reference(n_points):
    cloud = _cloud(n_points, seed=1)
    cover, sep = _cover_and_separation(fps_sample(cloud, 128, seed=5), cloud)
    ref_cover, ref_sep = _cover_and_separation(fps_sample_numpy(cloud, 128, seed=5), cloud)
    assert ref_cover <= ref_sep * (1 + 1e-5)  # exact FPS: nothing farther than the closest pair
    assert cover <= sep * 1.02 and cover <= ref_cover * 1.1


def test_fps_pads_small_clouds_by_repetition():
    cloud = _cloud(10)
    out = fps_sample(cloud, 32, seed=0)
    assert out.shape == (32, 6)
    np.testing.assert_array_equal(out[:10], cloud)
    assert set(_rows_of(out, cloud)) == set(range(10))


@pytest.mark.parametrize("points, n", [(np.zeros((0, 6)), 8), (np.zeros((5, 2)), 8), (np.zeros((5, 6)), 0)])
def test_fps_rejects_bad_input(points, n):
    with pytest.raises(ValueError, match="fps_sample"):
        fps_sample(points, n)
