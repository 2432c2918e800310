"""An upright object's axis and footprint from its colour outline (perception.silhouette)."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.perception.pose import UprightFit, with_outline
from bidemosyn.perception.silhouette import (CLOSE_PX, OutlineRays, colour_silhouette, edge_offset, fit_upright,
                                             object_outline, outline_rays)

W, H, F = 480, 360, 700.0
K = np.array([[F, 0.0, W / 2], [0.0, F, H / 2], [0.0, 0.0, 1.0]])


def _look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """T_world_camera (4, 4), OpenCV axes (z forward, y down), camera at ``eye``."""
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.stack([x, y, z], axis=1)
    T[:3, 3] = eye
    return T


T_WC = _look_at(np.array([0.0, -0.75, 0.85]), np.array([0.0, 0.0, 0.05]))


def _rays_world(T: np.ndarray = T_WC) -> tuple[np.ndarray, np.ndarray]:
    """Per pixel (H, W, 3) unit world directions of the rays through the pixel centres."""
    v, u = np.mgrid[0:H, 0:W].astype(float)
    d = np.stack([(u - K[0, 2]) / F, (v - K[1, 2]) / F, np.ones_like(u)], axis=-1)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    return T[:3, 3], d @ T[:3, :3].T


def _prism_hits(c: np.ndarray, r: float, top: float, yaw: float | None = None,
                T: np.ndarray = T_WC) -> tuple[np.ndarray, np.ndarray]:
    """Ray-cast silhouette (H, W) bool and depth (H, W, m, camera z; the table z = 0
    elsewhere) of an upright cylinder (``yaw`` None) or square prism (half width ``r``)
    standing on z = 0 at ``c`` (2,), seen by the camera ``T`` (T_world_camera)."""
    o, d = _rays_world(T)
    if yaw is None:  # cylinder: quadratic in the horizontal plane, then the top disc
        p = o[:2] - c
        a = d[..., 0] ** 2 + d[..., 1] ** 2
        b = 2 * (d[..., 0] * p[0] + d[..., 1] * p[1])
        disc = b * b - 4 * a * (p @ p - r * r)
        with np.errstate(invalid="ignore"):
            t_side = (-b - np.sqrt(disc)) / (2 * a)
        z_side = o[2] + t_side * d[..., 2]
        side = (disc > 0) & (z_side >= 0) & (z_side <= top)
        t_top = (top - o[2]) / d[..., 2]
        q = o[:2] + t_top[..., None] * d[..., :2] - c
        cap = np.sum(q * q, axis=-1) <= r * r
        t = np.where(side, t_side, np.where(cap, t_top, np.inf))
    else:  # square prism: slabs in its own frame
        R = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1.0]])
        ol = R.T @ (o - np.array([c[0], c[1], 0.0]))
        dl = d @ R
        lo, hi = np.array([-r, -r, 0.0]), np.array([r, r, top])
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (lo - ol) / dl, (hi - ol) / dl
        tn = np.nanmax(np.minimum(t1, t2), axis=-1)
        tf = np.nanmin(np.maximum(t1, t2), axis=-1)
        t = np.where((tn <= tf) & (tf > 0), tn, np.inf)
    hit = np.isfinite(t)
    t_table = -o[2] / d[..., 2]
    z_cam = d @ T[:3, 2]  # the camera z of a unit ray
    depth = np.where(hit, t, t_table) * z_cam
    return hit, depth.astype(np.float32)


def _outline(hit: np.ndarray, depth: np.ndarray, others: np.ndarray | None = None, T: np.ndarray = T_WC) -> OutlineRays:
    others = np.zeros(hit.shape, bool) if others is None else others
    return outline_rays(hit, depth, K, T, others, pixel_m=float(np.median(depth[hit])) / F)


def test_round_axis_and_radius_from_the_outline():
    c, r = np.array([0.03, 0.05]), 0.033
    hit, depth = _prism_hits(c, r, 0.16)
    # a depth fit 8 mm toward the camera and 4 mm too small, as SGBM's bent walls give
    fit = fit_upright(_outline(hit, depth), np.eye(4), c + [0.0, -0.008], r - 0.004, 0.16, 0.01)
    assert fit is not None and np.isnan(fit.yaw)
    assert np.linalg.norm(fit.c - c) < 1.5e-3 and abs(fit.r - r) < 1.5e-3
    assert min(fit.n_side) >= 5 and fit.n_foot >= 5


def test_square_footprint_from_the_outline():
    c, a = np.array([-0.04, 0.02]), 0.024
    hit, depth = _prism_hits(c, a, 0.17, yaw=0.3)
    fit = fit_upright(_outline(hit, depth), np.eye(4), c + [0.0, -0.006], 0.03, 0.17, 0.01)
    assert fit is not None and np.isfinite(fit.yaw)
    assert np.linalg.norm(fit.c - c) < 1.5e-3 and abs(fit.r - a) < 1.5e-3
    assert abs(((fit.yaw - 0.3) + np.pi / 4) % (np.pi / 2) - np.pi / 4) < np.radians(3)
    circle = fit_upright(_outline(hit, depth), np.eye(4), c, 0.03, 0.17, 0.01, squares=False)
    assert circle is not None and circle.residual > 2 * fit.residual  # no circle is the square's outline


def test_a_cut_flank_is_no_outline():
    c, r = np.array([0.03, 0.05]), 0.033
    hit, depth = _prism_hits(c, r, 0.16)
    cols = np.flatnonzero(hit.any(axis=0))
    others = np.zeros(hit.shape, bool)
    others[:, : (cols[0] + cols[-1]) // 2] = True  # another object's mask over the left half
    assert fit_upright(_outline(hit, depth, others), np.eye(4), c, r, 0.16, 0.01) is None
    # an occluder in front of the left flank (its depth 10 cm nearer than the object)
    near = np.where(others & ~hit, depth - 0.1, depth).astype(np.float32)
    cut = fit_upright(_outline(hit, near), np.eye(4), c, r, 0.16, 0.01)
    whole = fit_upright(_outline(hit, depth), np.eye(4), c, r, 0.16, 0.01)
    assert cut is None or min(cut.n_side) < min(whole.n_side) / 2


def test_colour_silhouette_finds_the_foot_the_mask_misses():
    c, r = np.array([0.03, 0.05]), 0.033
    hit, _ = _prism_hits(c, r, 0.16)
    rng = np.random.default_rng(0)
    rgb = np.where(hit[..., None], np.array([20, 130, 130]), np.array([235, 215, 180])).astype(float)
    rgb = np.clip(rgb + rng.normal(0, 2, rgb.shape), 0, 255).astype(np.uint8)
    rows = np.flatnonzero(hit.any(axis=1))
    mask = hit.copy()
    mask[rows[-1] - 8:] = False  # the depth mask misses the foot
    mask[rows[0]: rows[0] + 20, np.flatnonzero(hit.any(axis=0))[-1] + 1: np.flatnonzero(hit.any(axis=0))[-1] + 4] = True
    sil = colour_silhouette(rgb, mask, np.zeros(hit.shape, bool), 12)
    assert np.count_nonzero(sil != hit) <= 3


def test_edge_offset_places_a_mixed_pixel_edge():
    rgb = np.zeros((1, 8, 3), np.uint8)
    rgb[0, :4] = 200  # object, pixels 0-3
    rgb[0, 4] = 60  # 30 % object: the edge lies 0.3 px into pixel 4
    off = edge_offset(rgb, np.array([0, 0]), np.array([3, 2]), 0, 1)
    assert off[0] == pytest.approx(0.8, abs=1e-6)  # from pixel 3's centre
    flat = np.full((1, 8, 3), 100, np.uint8)
    assert edge_offset(flat, np.array([0]), np.array([3]), 0, 1)[0] == 0.5  # no contrast: halfway


def test_object_outline_crops_and_keeps_image_coordinates():
    c, r = np.array([0.03, 0.05]), 0.033
    hit, depth = _prism_hits(c, r, 0.16)
    rgb = np.where(hit[..., None], np.array([20, 130, 130]), np.array([235, 215, 180])).astype(np.uint8)
    rays = object_outline(rgb, depth, K, T_WC, hit, np.zeros(hit.shape, bool), float(np.median(depth[hit])), F, 0.01)
    full = _outline(hit, depth)
    assert rays is not None and len(rays.dirs) == len(full.dirs)
    assert np.allclose(np.sort(rays.dirs, axis=0), np.sort(full.dirs, axis=0), atol=1e-9)


def test_with_outline_weights_by_the_depth_noise():
    c, r = np.array([0.03, 0.05]), 0.033
    hit, depth = _prism_hits(c, r, 0.16)
    rays = _outline(hit, depth)
    fit = UprightFit(c + [0.0, -0.006], r - 0.003, 0.0, 0.16, np.array([2 * (r - 0.003)] * 2))
    clean = with_outline(fit, rays, np.eye(4), 0.0, 0.01)
    assert clean.weight == 0 and np.allclose(clean.c, fit.c)  # noise-free depth: the depth fit
    noisy = with_outline(fit, rays, np.eye(4), 0.006, 0.01)  # 6 mm: a stereo camera's at 1 m
    assert noisy.weight > 0.8
    assert np.linalg.norm(noisy.c - c) < np.linalg.norm(fit.c - c) / 3
    assert abs(noisy.r - r) < 1.5e-3


T_ABOVE = _look_at(np.array([0.02, -0.04, 0.95]), np.array([0.03, 0.02, 0.0]))  # nearly straight down


def test_a_cup_seen_from_above_is_fitted_over_its_rim():
    c, a, top, yaw = np.array([0.03, 0.01]), 0.042, 0.095, 0.2
    hit, depth = _prism_hits(c, a, top, yaw=yaw, T=T_ABOVE)
    rays = _outline(hit, depth, T=T_ABOVE)
    guess = c + [0.004, -0.006]
    fit = fit_upright(rays, np.eye(4), guess, 0.05, top, 0.01, over_top=True)
    assert fit is not None and np.isfinite(fit.yaw)
    assert np.linalg.norm(fit.c - c) < 1.5e-3 and abs(fit.r - a) < 1.5e-3
    assert abs(((fit.yaw - yaw) + np.pi / 4) % (np.pi / 2) - np.pi / 4) < np.radians(2)
    # a top read 12 mm high (a stereo camera's) moves the rim's rays by about 12 mm x tan(6 deg)
    high = fit_upright(rays, np.eye(4), guess, 0.05, top + 0.012, 0.01, over_top=True)
    assert high is not None and np.linalg.norm(high.c - c) < 2.5e-3 and abs(high.r - a) < 2.5e-3


def _cup_points(c: np.ndarray, a: float, top: float) -> np.ndarray:
    """(N, 3) points on a square cup's walls (half width ``a``) from 3 cm up to ``top``."""
    g = np.linspace(-a, a, 25)
    xy = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2) + c
    rim = xy[np.max(np.abs(xy - c), axis=1) > a - 0.005]
    return np.concatenate([np.c_[rim, np.full(len(rim), z)] for z in np.linspace(0.03, top, 8)])


def test_with_outline_takes_a_cup_over_its_rim_where_its_walls_give_none():
    c, a, top, yaw = np.array([0.03, 0.01]), 0.042, 0.095, 0.2
    hit, depth = _prism_hits(c, a, top, yaw=yaw, T=T_ABOVE)
    rays = _outline(hit, depth, T=T_ABOVE)
    fit = UprightFit(c + [0.004, -0.006], 0.05, 0.0, top, np.array([0.1, 0.1]))
    assert fit_upright(rays, np.eye(4), fit.c, fit.r, top, 0.01) is None  # no flank's wall in view
    body = with_outline(fit, rays, np.eye(4), 0.006, 0.01, points=_cup_points(c, a, top))
    cup = with_outline(fit, rays, np.eye(4), 0.006, 0.01, over_top=True, points=_cup_points(c, a, top))
    assert body.weight == 0
    assert cup.weight > 0.8 and np.isfinite(cup.yaw)
    assert abs(((cup.yaw - yaw) + np.pi / 4) % (np.pi / 2) - np.pi / 4) < np.radians(2)
    assert np.linalg.norm(cup.c - c) < 2e-3


def test_colour_silhouette_closes_a_gap_in_its_ring():
    """A cup from above: a red rim and floor, its inner wall in shade along two sides (the
    colour of the dark floor beyond the table, a background cluster), and that shade cutting
    through the rim's corner in a two-pixel gap. The silhouette is the whole cup, not a rim
    whose inside the gap opens to the background (an inner outline)."""
    rng = np.random.default_rng(0)
    rgb = np.full((120, 120, 3), (235, 215, 180), float)
    rgb[:, 100:] = (60, 60, 60)  # the floor beyond the table's edge, in the ring
    cup = np.zeros((120, 120), bool)
    cup[30:90, 30:90] = True
    rgb[cup] = (230, 60, 50)
    rgb[34:40, 34:86] = (62, 58, 58)  # the inner wall in shade, along the far side
    rgb[34:86, 80:86] = (62, 58, 58)  # and the right
    rgb[30:34, 82:84] = (62, 58, 58)  # the gap through the rim's corner
    rgb = np.clip(rgb + rng.normal(0, 2, rgb.shape), 0, 255).astype(np.uint8)
    assert np.count_nonzero(colour_silhouette(rgb, cup, np.zeros(cup.shape, bool), 10) != cup) > 100  # open
    sil = colour_silhouette(rgb, cup, np.zeros(cup.shape, bool), 10, CLOSE_PX)
    assert np.count_nonzero(sil != cup) <= 10


def test_with_outline_leaves_out_the_outline_of_a_part():
    """A cup's floor seen through its opening has a clean square outline of its own; most of
    the cup's points lie outside it."""
    c, a, top = np.array([0.03, 0.01]), 0.042, 0.095
    hit, depth = _prism_hits(c, a - 0.012, 0.02, yaw=0.0)  # the floor's square, 12 mm in
    rays = _outline(hit, depth)
    points = _cup_points(c, a, top)
    fit = UprightFit(c, a, 0.0, top, np.array([2 * a, 2 * a]), 0.0)
    # sigma 1.5 mm, a d435's: the points' tolerance is a pixel and 3 sigma
    assert with_outline(fit, rays, np.eye(4), 0.0015, 0.01).weight > 0.3  # without the points: taken
    assert with_outline(fit, rays, np.eye(4), 0.0015, 0.01, points=points).weight == 0


def _polygon_hits(c: np.ndarray, a: float, top: float, sides: int, yaw: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Ray-cast silhouette and depth (as :func:`_prism_hits`) of an upright regular prism of
    ``sides`` faces, inradius ``a``, a face normal at ``yaw``."""
    o, d = _rays_world()
    normals = [np.array([np.cos(yaw + 2 * np.pi * k / sides), np.sin(yaw + 2 * np.pi * k / sides), 0.0])
               for k in range(sides)] + [np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, -1.0])]
    offsets = [a + n[:2] @ c for n in normals[:sides]] + [top, 0.0]
    t_in, t_out = np.full(d.shape[:2], -np.inf), np.full(d.shape[:2], np.inf)
    for n, off in zip(normals, offsets):
        dn, on = d @ n, o @ n
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (off - on) / dn
        t_in = np.where(dn < 0, np.maximum(t_in, t), t_in)
        t_out = np.where(dn > 0, np.minimum(t_out, t), t_out)
    hit = (t_in <= t_out) & (t_out > 0)
    t_table = -o[2] / d[..., 2]
    depth = np.where(hit, t_in, t_table) * (d @ T_WC[:3, 2])
    return hit, depth.astype(np.float32)


def test_an_octagons_outline_is_no_square():
    """A square can pass close to a part of an octagonal cup's outline (two of its faces)
    with most of the rays far off; it must hold more of them than the circle does."""
    c, a = np.array([0.03, 0.05]), 0.047
    hit, depth = _polygon_hits(c, a, 0.085, 8, yaw=np.radians(10))
    fit = fit_upright(_outline(hit, depth), np.eye(4), c + [0.0, -0.006], 0.05, 0.085, 0.01)
    assert fit is not None and np.isnan(fit.yaw)
    assert np.linalg.norm(fit.c - c) < 2.5e-3 and a < fit.r < a / np.cos(np.pi / 8)


def _box_hits(lo: np.ndarray, hi: np.ndarray, T: np.ndarray = T_WC) -> np.ndarray:
    """(H, W) range (m, along the unit ray; inf: a miss) of an axis-aligned box ``lo``-``hi`` (3,)."""
    o, d = _rays_world(T)
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (lo - o) / d, (hi - o) / d
    tn = np.nanmax(np.minimum(t1, t2), axis=-1)
    tf = np.nanmin(np.maximum(t1, t2), axis=-1)
    return np.where((tn <= tf) & (tf > 0), tn, np.inf)


def test_a_square_cups_handle_flank_does_not_widen_it():
    """A square cup's handle hides part of one flank; below it that flank's body rays show.
    The square grown out to the handle's outline leaves those rays passing through it and is
    refused: the square of the body's own flanks is the outline's."""
    c, a, top = np.array([0.12, 0.06]), 0.042, 0.095
    hit, depth = _prism_hits(c, a, top, yaw=0.0)
    o, d = _rays_world()
    z_cam = d @ T_WC[:3, 2]
    t_cup = np.where(hit, depth / z_cam, np.inf)
    reach, bar, half_w = 0.03, 0.005, 0.006  # a handle of three bars, a hole between them
    x0, x1 = c[0] + a, c[0] + a + reach
    t = t_cup
    for lo, hi in (([x1 - 2 * bar, -half_w, 0.012], [x1, half_w, top - 0.012]),
                   ([x0, -half_w, 0.012], [x1, half_w, 0.022]), ([x0, -half_w, top - 0.022], [x1, half_w, top - 0.012])):
        t = np.minimum(t, _box_hits(np.array([lo[0], c[1] + lo[1], lo[2]]), np.array([hi[0], c[1] + hi[1], hi[2]])))
    both = np.isfinite(t)
    depth = np.where(both, t * z_cam, depth).astype(np.float32)
    # the depth fit's circle reaches into the handle, as a stereo camera's bent walls give
    fit = fit_upright(_outline(both, depth), np.eye(4), c + [0.004, 0.0], 0.049, top, 0.01)
    assert fit is not None and np.isfinite(fit.yaw)
    assert abs(fit.r - a) < 1.5e-3 and np.linalg.norm(fit.c - c) < 2e-3
