"""The D435 model: z^2 noise, quantisation, holes, flying pixels, RGB noise (synthetic frames)."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.errors import ConfigError
from bidemosyn.twin.sensors.d435 import D435Config, apply_d435
from bidemosyn.twin.sensors.depth_noise import depth_sigma
from bidemosyn.twin.sensors.flying_pixels import add_flying_pixels, depth_edges

from .conftest import grey, pinhole_K


def _plane(z: float, height: int = 240, width: int = 320) -> np.ndarray:
    return np.full((height, width), z, np.float32)


@pytest.mark.parametrize("z", [0.6, 1.0, 1.5])
def test_depth_noise_sigma_matches_the_stereo_formula(z):
    cfg = D435Config()
    K = pinhole_K()
    res = apply_d435(grey(), _plane(z), K, cfg, np.random.default_rng(1))
    f = K[0, 0] * 848 / 320  # the capture's focal length scaled to the 848-column depth stream
    sigma = z * z * 0.08 / (f * 0.050)
    assert depth_sigma(z, cfg.subpixel_px, cfg.focal_px(K[0, 0], 320), cfg.baseline_m) == pytest.approx(sigma)
    err = res.depth[np.isfinite(res.depth)] - z
    expected = np.sqrt(sigma ** 2 + cfg.depth_unit_m ** 2 / 12)  # plus the 1 mm quantisation
    assert err.size > 70000
    assert np.std(err) == pytest.approx(expected, rel=0.03)
    assert abs(np.mean(err)) < 4 * expected / np.sqrt(err.size) + 1e-4


def test_sigma_at_one_metre_on_the_twin_camera_is_about_3_6_mm():
    # 960x540 at 86.8 deg: f = 507.8 px, scaled to 848 columns 448.6 px
    cfg = D435Config()
    assert depth_sigma(1.0, cfg.subpixel_px, cfg.focal_px(507.796, 960), cfg.baseline_m) == pytest.approx(0.00357, abs=5e-5)


def test_depth_is_quantised_to_the_depth_unit():
    res = apply_d435(grey(), _plane(1.2345678), pinhole_K(), D435Config(), np.random.default_rng(2))
    mm = res.depth[np.isfinite(res.depth)].astype(np.float64) * 1000
    assert np.abs(mm - np.round(mm)).max() < 1e-3
    assert len(np.unique(np.round(mm))) > 5  # noise spreads over several units


def test_dark_patch_is_half_holes_and_bright_surface_none():
    rgb = grey(level=160)
    rgb[60:180, 80:240] = 10  # relative luminance 0.003
    res = apply_d435(rgb, _plane(1.0), pinhole_K(), D435Config(), np.random.default_rng(3))
    holes = ~np.isfinite(res.depth)
    inside = holes[60:180, 80:240].mean()
    assert inside == pytest.approx(0.5, abs=0.02)
    holes[60:180, 80:240] = False
    assert not holes[1:-1, 1:-1].any()


def test_specular_highlight_is_a_hole():
    rgb = grey(level=160)
    rgb[100:110, 100:110] = 255
    res = apply_d435(rgb, _plane(1.0), pinhole_K(), D435Config(), np.random.default_rng(4))
    holes = ~np.isfinite(res.depth)
    assert holes[100:110, 100:110].all() and holes[1:-1, 1:-1].sum() == 100


@pytest.mark.parametrize("tilt_deg,steep", [(60.0, False), (85.0, True)])
def test_steep_surface_is_a_hole(tilt_deg, steep):
    # a plane through (0, 0, 1) whose normal is tilted by tilt_deg from the optical axis about y
    K = pinhole_K()
    H, W = 240, 320
    v, u = np.mgrid[0:H, 0:W]
    x, y = (u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1]
    n = np.array([np.sin(np.deg2rad(tilt_deg)), 0.0, np.cos(np.deg2rad(tilt_deg))])
    depth = (n[2] / (n[0] * x + n[1] * y + n[2])).astype(np.float32)
    ray_cos = np.abs(n[0] * x + n[2]) / np.sqrt(x * x + y * y + 1)  # incidence per pixel
    ok = (depth > 0.3) & (depth < 3.0) & (np.abs(ray_cos - np.cos(np.deg2rad(tilt_deg))) < 0.02)
    ok[:2], ok[-2:], ok[:, :2], ok[:, -2:] = False, False, False, False
    depth[depth <= 0] = np.nan
    cfg = D435Config(edge_jump_m=1.0)  # no depth edge on a smooth plane, however steep
    res = apply_d435(grey(), depth, K, cfg, np.random.default_rng(5))
    assert ok.sum() > 100
    frac = np.mean(~np.isfinite(res.depth[ok]))
    assert frac > 0.99 if steep else frac < 0.01


@pytest.mark.parametrize("band", [1, 2])
def test_flying_pixels_lie_exactly_along_depth_edges(band):
    depth = _plane(1.0, 60, 80)
    depth[20:40, 30:50] = 0.7  # a box 30 cm in front of a wall
    out, mask = add_flying_pixels(depth, 0.02, band, np.random.default_rng(6))
    changed = out != depth
    # the band: pixels within `band` px (Chebyshev) of a pixel of a jumping 4-neighbour pair
    expect = np.zeros_like(mask)
    edge = depth_edges(depth, 0.02)
    for r, c in zip(*np.nonzero(edge)):
        expect[max(r - band + 1, 0):r + band, max(c - band + 1, 0):c + band] = True
    assert np.array_equal(mask, expect)
    assert not changed[~mask].any()
    assert changed[mask].mean() > 0.99
    assert np.all((out[mask] >= 0.7) & (out[mask] <= 1.0))
    assert 0.8 < np.mean(out[mask]) < 0.9  # mixed between the two sides, not snapped to one
    assert not edge[:18].any() and not edge[:, :28].any()  # nothing far from the box


def test_flying_pixels_in_the_full_model_only_at_edges():
    depth = _plane(1.0)
    depth[80:160, 100:220] = 0.8
    cfg = D435Config()
    res = apply_d435(grey(), depth, pinhole_K(), cfg, np.random.default_rng(7))
    far = np.abs(res.depth - depth) > 6 * depth_sigma(1.0, cfg.subpixel_px, cfg.focal_px(300.0, 320), cfg.baseline_m)
    assert far.any() and np.array_equal(far & ~res.flying, np.zeros_like(far))


def test_rgb_noise_grows_with_signal():
    rgb = grey(level=20)
    rgb[:, 160:] = 200
    res = apply_d435(rgb, _plane(1.0), pinhole_K(), D435Config(), np.random.default_rng(8))
    d = res.rgb.astype(float) - rgb
    dark, bright = d[:, :160].std(), d[:, 160:].std()
    # shot noise: sigma_DN = sqrt(DN * 255 / full_well + (read * 255 / full_well)^2)
    g = 255 / 4500
    assert dark == pytest.approx(np.sqrt(20 * g + (3 * g) ** 2 + 1 / 12), rel=0.1)
    assert bright == pytest.approx(np.sqrt(200 * g + (3 * g) ** 2 + 1 / 12), rel=0.1)


def test_same_seed_same_frame_other_seed_other_frame():
    depth = _plane(1.0)
    depth[80:160, 100:220] = 0.8
    a, b, c = (apply_d435(grey(), depth, pinhole_K(), D435Config(), np.random.default_rng(s)) for s in (9, 9, 10))
    assert np.array_equal(a.depth, b.depth, equal_nan=True) and np.array_equal(a.rgb, b.rgb)
    assert not np.array_equal(a.depth, c.depth, equal_nan=True)


def test_config_rejects_nonsense():
    with pytest.raises(ConfigError, match="baseline_m"):
        D435Config(baseline_m=0)
    with pytest.raises(ConfigError, match="max_incidence_deg"):
        D435Config(max_incidence_deg=120)
