"""The band-eliminated least squares of ``concentric_circles`` equals the full design
matrix solve, and an empty band keeps offset 0 and radius NaN."""

import numpy as np

from bidemosyn.perception.fit import RIDGE, _circles_solve, concentric_circles


def _dense(p, band, K, b, w):
    A = np.zeros((len(p), 2 + K))
    A[:, :2] = 2 * p
    A[np.arange(len(p)), 2 + band] = 1.0
    Aw = A * w[:, None]
    sol = np.linalg.solve(Aw.T @ A + RIDGE * np.eye(2 + K), Aw.T @ b)
    return sol[:2], sol[2:]


def test_schur_solve_matches_the_dense_normal_equations():
    rng = np.random.default_rng(2)
    K, n = 6, 500
    band = rng.integers(0, K, n)
    band[band == 4] = 5  # band 4 empty
    p = rng.normal(0, 0.03, (n, 2))
    b = np.sum(p * p, axis=1) + rng.normal(0, 1e-4, n)
    w = rng.uniform(0, 1, n)
    onehot = (band == np.arange(K)[:, None]).astype(float)
    per_band = np.stack([np.ones(n), p[:, 0], p[:, 1], b], axis=1) * w[:, None]
    px, py = p[:, 0], p[:, 1]
    overall = w @ np.stack([px * px, px * py, py * py, px * b, py * b], axis=1)
    c, ck = _circles_solve(onehot @ per_band, overall)
    c_ref, ck_ref = _dense(p, band, K, b, w)
    assert np.allclose(c, c_ref, rtol=1e-9, atol=1e-13) and np.allclose(ck, ck_ref, rtol=1e-9, atol=1e-13)
    assert ck[4] == 0.0


def test_empty_band_radius_is_nan():
    a = np.linspace(-1.2, 1.2, 200)
    xy = np.stack([0.1 + 0.03 * np.cos(a), 0.03 * np.sin(a)], axis=1)
    band = np.where(np.arange(200) < 100, 0, 2)
    c, radii, _ = concentric_circles(xy, band)
    assert np.allclose(c, [0.1, 0.0], atol=1e-9) and np.isnan(radii[1]) and np.allclose(radii[[0, 2]], 0.03)
