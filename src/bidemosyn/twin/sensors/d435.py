"""``d435``: an Intel RealSense D435 as the capture camera (active infrared stereo, depth
registered to the colour image), applied to the clean render.

Per capture, in this order: flying pixels along depth edges, axial noise growing with z^2,
holes (too close, dark, specular, steep), quantisation to the depth unit, and shot + read
noise on the RGB image. Sources of every default: docs/sensors.md.

The depth imager's focal length: the D435 streams depth at ``depth_width_px`` (848)
columns; a depth imager with the capture camera's field of view at that width has the
focal length ``f = fx * depth_width_px / W`` (px), with ``fx`` and ``W`` the capture's own.
On the twin's 960x540 camera (86.8 deg horizontal field of view, the D435's 87 deg) this is
449 px, the datasheet field of view's ``424 / tan(43.5 deg)`` = 447 px.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from ...errors import ConfigError
from .base import SensedFrame
from .depth_noise import add_depth_noise, quantise
from .flying_pixels import add_flying_pixels
from .holes import dark_holes, specular_holes, steep_holes
from .rgb_noise import add_rgb_noise

if TYPE_CHECKING:
    from ..scene_model import Scene


@dataclass(frozen=True)
class D435Config:
    """The D435 model's parameters, with their units.

    Attributes:
        baseline_m: stereo baseline (m); datasheet: 50 mm.
        subpixel_px: RMS disparity error (px of the depth imager); Intel's typical 0.08.
        depth_width_px: columns of the depth stream the focal length is scaled to (px); 848,
            the D435's recommended depth resolution (848x480).
        depth_unit_m: depth unit (m) the depth is quantised to; datasheet default 1 mm.
        min_range_m: closest depth (m) with a valid value; datasheet min-Z at 848x480, 0.28 m.
        max_range_m: farthest depth (m) reported; the D435's stated range, 10 m.
        dark_luminance: relative luminance (0-1, linear) below which a surface is dark.
        dark_hole_probability: probability (0-1) that a dark pixel is a hole.
        specular_dn: level (0-255) at or above which all three RGB channels mark a highlight
            (a saturated imager) and the pixel a hole.
        max_incidence_deg: angle (degrees) between viewing ray and surface normal beyond
            which the surface is too steep to match: a hole.
        edge_jump_m: depth step (m) between 4-neighbours that makes a depth edge.
        flying_band_px: width (px) of the flying-pixel band on each side of a depth edge.
        rgb_full_well_e: electrons at the RGB imager's full scale (255 DN).
        rgb_read_noise_e: RMS read noise (electrons) of the RGB imager.
    """

    baseline_m: float = 0.050
    subpixel_px: float = 0.08
    depth_width_px: int = 848
    depth_unit_m: float = 0.001
    min_range_m: float = 0.28
    max_range_m: float = 10.0
    dark_luminance: float = 0.03
    dark_hole_probability: float = 0.5
    specular_dn: int = 255
    max_incidence_deg: float = 80.0
    edge_jump_m: float = 0.02
    flying_band_px: int = 1
    rgb_full_well_e: float = 4500.0
    rgb_read_noise_e: float = 3.0

    def __post_init__(self) -> None:
        positive = ("baseline_m", "subpixel_px", "depth_width_px", "depth_unit_m", "edge_jump_m",
                    "rgb_full_well_e")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ConfigError(f"D435Config.{name} must be positive, got {getattr(self, name)!r}")
        if not 0 <= self.min_range_m < self.max_range_m:
            raise ConfigError(f"D435Config needs 0 <= min_range_m < max_range_m, got {self.min_range_m}, {self.max_range_m}")
        if not 0 <= self.dark_hole_probability <= 1:
            raise ConfigError(f"D435Config.dark_hole_probability must lie in [0, 1], got {self.dark_hole_probability}")
        if not 0 < self.max_incidence_deg <= 90:
            raise ConfigError(f"D435Config.max_incidence_deg must lie in (0, 90], got {self.max_incidence_deg}")
        if self.flying_band_px < 0 or self.rgb_read_noise_e < 0:
            raise ConfigError("D435Config.flying_band_px and rgb_read_noise_e must not be negative")

    def focal_px(self, fx: float, width: int) -> float:
        """The depth imager's focal length (px at ``depth_width_px`` columns) for a capture
        camera of focal length ``fx`` (px) and ``width`` (px)."""
        return fx * self.depth_width_px / width


class D435Result(NamedTuple):
    """The D435 frame and where its artefacts are: ``rgb`` (H, W, 3) uint8, ``depth`` (H, W)
    float32 m (NaN: hole), ``flying`` and ``holes`` (H, W) bool masks."""

    rgb: np.ndarray
    depth: np.ndarray
    flying: np.ndarray
    holes: np.ndarray


def apply_d435(rgb: np.ndarray, depth: np.ndarray, K: np.ndarray, config: D435Config,
               rng: np.random.Generator) -> D435Result:
    """The D435's view of a clean frame: ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) m, ``K`` (3, 3)."""
    z, flying = add_flying_pixels(depth, config.edge_jump_m, config.flying_band_px, rng)
    f = config.focal_px(float(K[0, 0]), depth.shape[1])
    z = add_depth_noise(z, config.subpixel_px, f, config.baseline_m, rng)
    with np.errstate(invalid="ignore"):
        holes = (z < config.min_range_m) | (z > config.max_range_m)
    holes |= dark_holes(rgb, config.dark_luminance, config.dark_hole_probability, rng)
    holes |= specular_holes(rgb, config.specular_dn)
    holes |= steep_holes(depth, K, config.max_incidence_deg, config.edge_jump_m)
    z[holes] = np.nan
    z = quantise(z, config.depth_unit_m)
    noisy_rgb = add_rgb_noise(rgb, config.rgb_full_well_e, config.rgb_read_noise_e, rng)
    return D435Result(noisy_rgb, z.astype(np.float32), flying & ~holes, holes & np.isfinite(depth))


class D435Sensor:
    """The D435 model on the twin's clean render (:func:`apply_d435`)."""

    name = "d435"

    def __init__(self, config: D435Config | None = None):
        self.config = config or D435Config()

    def sense(self, scene: "Scene", seed: int) -> SensedFrame:
        from ..render import camera_model, render_rgbd

        rgb, depth = render_rgbd(scene)
        res = apply_d435(rgb, depth, camera_model(scene).K, self.config, np.random.default_rng(seed))
        return SensedFrame(res.rgb, res.depth)

    def describe(self) -> dict[str, Any]:
        return {"name": self.name, "params": asdict(self.config)}
