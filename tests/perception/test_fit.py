import numpy as np

from bidemosyn.perception.fit import concentric_circles, end_contrast, min_area_rect, profile_skew, tangent_circle
from bidemosyn.perception.fit import RIDGE
from bidemosyn.perception.fit import _circles_solve


def test_concentric_circles_from_near_side_arcs_with_outliers():
    rng = np.random.default_rng(0)
    centre = np.array([0.12, -0.07])
    xy, band = [], []
    for k, r in enumerate([0.035, 0.035, 0.014]):
        a = rng.uniform(-np.pi / 2, np.pi / 2, 300)  # half circle, as a camera sees it
        xy.append(centre + r * np.column_stack([np.cos(a), np.sin(a)]) + rng.normal(0, 0.0005, (300, 2)))
        band += [k] * 300
    xy.append(centre + np.array([0.06, 0.0]) + rng.normal(0, 0.003, (40, 2)))  # a handle
    band += [0] * 40
    c, radii, w = concentric_circles(np.vstack(xy), np.array(band))
    assert np.linalg.norm(c - centre) < 0.0005
    assert np.allclose(radii, [0.035, 0.035, 0.014], atol=0.0006)
    assert w[-40:].mean() < 0.2  # the handle points are down-weighted
    assert np.linalg.norm(np.vstack(xy)[:-40].mean(axis=0) - centre) > 0.015  # the raw centroid is biased


def test_tangent_circle_recovers_lying_cylinder():
    rng = np.random.default_rng(1)
    a = rng.uniform(0.2, np.pi - 0.2, 400)
    r, u0 = 0.008, 0.03
    u = u0 + r * np.cos(a) + rng.normal(0, 0.0002, 400)
    h = r + r * np.sin(a) + rng.normal(0, 0.0002, 400)
    fu, fr = tangent_circle(u, h)
    assert abs(fu - u0) < 3e-4 and abs(fr - r) < 3e-4


def test_profile_skew_points_to_the_thin_end():
    t = np.linspace(-0.06, 0.06, 600)
    h = np.where(t > 0.04, 0.007, 0.016)
    assert profile_skew(t, h) > 0.05 and profile_skew(-t, h) < -0.05
    assert end_contrast(t, h) > 0.4 and end_contrast(-t, h) < -0.4
    flat = np.full_like(t, 0.016)
    assert abs(profile_skew(t, flat)) < 0.02 and abs(end_contrast(t, flat)) < 0.02


def test_min_area_rect_long_side_first():
    rng = np.random.default_rng(2)
    local = rng.uniform([-0.06, -0.02], [0.06, 0.02], (2000, 2))
    th = 0.5
    R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
    c, size, ang = min_area_rect(local @ R.T + [0.1, 0.2])
    assert np.allclose(c, [0.1, 0.2], atol=0.002)
    assert np.allclose(size, [0.12, 0.04], atol=0.003)
    assert abs(np.sin(ang - th)) < 0.02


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


def test_lying_axis_finds_the_cylinder_and_keeps_a_direction_as_good():
    from bidemosyn.perception.fit import lying_axis

    rng = np.random.default_rng(2)
    t, phi, r = rng.uniform(-0.025, 0.025, 200), rng.uniform(-1.3, 1.3, 200), 0.011
    yaw = 0.6
    local = np.stack([t, r * np.sin(phi)], axis=1)
    c, s = np.cos(yaw), np.sin(yaw)
    xy = local @ np.array([[c, s], [-s, c]]) + [0.1, -0.2]
    h = r + r * np.cos(phi) + rng.normal(0, 0.0003, 200)
    a = lying_axis(xy, h, r, 0.001)
    assert abs(abs(a @ [c, s]) - 1.0) < 1e-4  # within 1 degree
    off = np.array([np.cos(yaw + 0.35), np.sin(yaw + 0.35)])
    assert abs(abs(lying_axis(xy, h, r, 0.001, initial=off) @ [c, s]) - 1.0) < 1e-4  # 20 degrees off: replaced
    near = np.array([np.cos(yaw + 0.002), np.sin(yaw + 0.002)])
    assert np.allclose(lying_axis(xy, h, r, 0.001, initial=2 * near), near)  # as good: kept (unit length)
