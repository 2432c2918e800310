"""Flying pixels: a depth between two surfaces, on neither, is flagged; a steep surface is kept."""

import math

import numpy as np

from bidemosyn.perception.config import DEFAULT_CONFIG
from bidemosyn.perception.flying_pixels import flying_pixels

FOCAL = 500.0  # px


def _step(width=40, near=1.0, far=1.1):
    """A depth row image: a near plane on the left, a far plane on the right (20 rows)."""
    d = np.full((20, width), far, np.float32)
    d[:, : width // 2] = near
    return d


def test_a_mixed_pixel_between_two_planes_is_flying():
    d = _step()
    d[:, 20] = 1.05  # half-way between the planes: on neither
    fly = flying_pixels(d, 1, FOCAL, 0.0, DEFAULT_CONFIG)
    assert fly[5:15, 20].all()
    assert not fly[:, :19].any() and not fly[:, 22:].any()


def test_a_hole_beside_the_band_is_looked_past():
    d = _step()
    d[:, 20] = 1.05
    d[:, 21:23] = np.nan  # the sensor returned nothing next to the mixed pixel
    assert flying_pixels(d, 1, FOCAL, 0.0, DEFAULT_CONFIG)[5:15, 20].all()


def test_a_steep_wall_is_kept():
    # a plane tilted 80 degrees from the viewing ray, whose depth changes steeply but evenly
    slope = math.tan(math.radians(80.0)) / FOCAL
    u = np.arange(40, dtype=np.float32)
    d = np.tile(1.0 + slope * u, (20, 1)).astype(np.float32)
    assert not flying_pixels(d, 1, FOCAL, 0.0, DEFAULT_CONFIG).any()


def test_noise_widens_what_a_surface_may_do():
    rng = np.random.default_rng(0)
    noise_k = 0.002  # sigma = k z^2: 2 mm at 1 m
    d = (np.full((30, 40), 1.0) + rng.normal(0, noise_k, (30, 40))).astype(np.float32)
    assert flying_pixels(d, 1, FOCAL, noise_k, DEFAULT_CONFIG).mean() < 0.005
