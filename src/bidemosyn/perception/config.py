"""Perception settings that are not derived from the capture itself, with their units.

Everything in pixels is derived: the grid stride from ``grid_spacing`` and the camera's
focal length over the workspace's depth, the occlusion ring from the stride, the classic
segmenter's cell and smallest cluster from the grid's metric spacing. Heights are measured
along the fitted table plane's normal, so no setting assumes a table at z = 0 or level.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import ConfigError


@dataclass(frozen=True)
class PerceptionConfig:
    """Camera- and table-independent perception settings.

    Attributes:
        depth_min, depth_max: depth (m) outside which a pixel is invalid.
        grid_spacing: spacing (m) of the segmentation grid on the workspace at its median
            depth; the stride is ``round(grid_spacing * f / depth)`` pixels, at least 1
            (2 px on the 960x540 twin camera 1 m above the table).
        plane_threshold: RANSAC inlier distance (m) of the table plane fit.
        plane_noise_sigmas: where this many sigmas of the depth noise measured on the table
            exceed ``plane_threshold``, the plane is fitted again with that band as its
            inlier distance (a narrower band holds one of a stereo matcher's depth bands,
            2-4 mm off the table).
        plane_up: (3,) world direction the table normal is expected near.
        plane_max_tilt_deg: largest table tilt (degrees) from ``plane_up``.
        noise_band: points within this distance (m) of the plane measure the depth noise.
        min_height: floor (m) of the height above the plane below which points are table;
            raised to ``noise_sigmas`` sigma of the measured depth noise.
        noise_sigmas: the table-noise threshold in sigmas of the depth noise.
        denoise_k: depth noise ``k`` (sigma at 1 m, m) above which depth is median-filtered.
        occlusion_margin: how much closer (m) than an object a neighbour must be to occlude it.
        occlusion_ring_cells: width of the ring inspected for occluders, in grid strides
            (2 strides: about 7 mm at ``grid_spacing``).
        flying_band_px: widest band (camera pixels) of flying pixels along a depth edge
            that :mod:`.flying_pixels` removes (stereo and ToF mixed pixels: 1-2 px).
        flying_incidence_deg: the steepest angle (degrees) between a surface's normal and
            the viewing ray whose depth is trusted; a depth step steeper than such a surface
            gives on both sides of a pixel marks it as flying.
        support_reach: how far beyond an object's footprint (m) the surface it stands on
            (the table, or the top of what lies beneath it) is looked for.
        sign_sigmas: the evidence for an axis sign read from a lying object's shape, in
            standard errors of its cue (bootstrapped over the object's points): a cue
            below it decides nothing, and one this strong against the sign chosen without
            it (from the demo or a rule) makes the orientation ambiguous.
        shallow_sigmas: an object whose expected height (the demo's, else its category's)
            is below this many sigmas of the depth noise at its depth is shallow: its relief
            cannot be told from the table's noise, so it is found by colour and posed from
            its silhouette (:mod:`.shallow`).
        colour_sigmas: a colour farther than this many robust standard deviations of the
            table's own chromaticity (CIE a*, b*, measured in each capture) is no table.
        min_colour: the smallest chromaticity distance (CIE a*, b* units) from the table's
            that counts as another colour (a noise-free render has no spread; 15 units
            tell two paints apart, as ``ClassicConfig.split_min_color``).
        silhouette_min_share: unitless, a share of a cup's points: under noisy depth a cup's
            points that its colour silhouette does not hold are left out
            (:mod:`.silhouette_held`) where it holds at least this share of them; a
            silhouette holding fewer missed the cup, and all its points are kept.
    """

    depth_min: float = 0.05
    depth_max: float = 5.0
    grid_spacing: float = 0.0035
    plane_threshold: float = 0.004
    plane_noise_sigmas: float = 2.0
    plane_up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    plane_max_tilt_deg: float = 30.0
    noise_band: float = 0.015
    min_height: float = 0.004
    noise_sigmas: float = 3.5
    denoise_k: float = 0.0006
    occlusion_margin: float = 0.01
    occlusion_ring_cells: int = 2
    support_reach: float = 0.03
    flying_band_px: int = 2
    flying_incidence_deg: float = 75.0
    sign_sigmas: float = 3.0
    shallow_sigmas: float = 6.0
    colour_sigmas: float = 6.0
    min_colour: float = 15.0
    silhouette_min_share: float = 0.5

    def __post_init__(self) -> None:
        for name in ("depth_min", "grid_spacing", "plane_threshold", "noise_band", "plane_noise_sigmas", "min_height",
                     "noise_sigmas",
                     "occlusion_margin", "support_reach", "sign_sigmas", "shallow_sigmas",
                     "colour_sigmas", "min_colour", "silhouette_min_share"):
            if getattr(self, name) <= 0:
                raise ConfigError(f"PerceptionConfig.{name} must be > 0, got {getattr(self, name)}", name)
        if self.depth_max <= self.depth_min:
            raise ConfigError(f"PerceptionConfig.depth_max must exceed depth_min, got {self.depth_max}", "depth_max")
        if self.flying_band_px < 1:
            raise ConfigError("PerceptionConfig.flying_band_px must be >= 1", "flying_band_px")
        if not 0 < self.flying_incidence_deg < 90:
            raise ConfigError(f"PerceptionConfig.flying_incidence_deg must be in (0, 90), got {self.flying_incidence_deg}",
                              "flying_incidence_deg")
        if self.occlusion_ring_cells < 1:
            raise ConfigError("PerceptionConfig.occlusion_ring_cells must be >= 1", "occlusion_ring_cells")

    @property
    def depth_range(self) -> tuple[float, float]:
        return (self.depth_min, self.depth_max)


DEFAULT_CONFIG = PerceptionConfig()
