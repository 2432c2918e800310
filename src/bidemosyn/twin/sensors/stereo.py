"""``stereo``: depth from semi-global block matching (OpenCV ``StereoSGBM``) on a rendered
stereo pair, the kind of sensor the paper records with.

The twin renders the left eye (the capture camera) and a right eye ``baseline_m`` to its
right (:mod:`.stereo_pair`); an infrared projector at the left eye textures the scene for
matching (:mod:`.projector`; off: passive stereo). Both matching images get imager noise,
SGBM gives the left disparity ``d`` (px), and the depth is ``z = f * B / d`` in the left eye,
which is the capture camera: the depth is registered to the capture's RGB as it comes out
(the reprojection into the capture frame is the identity). Holes (occlusions, no texture,
failed uniqueness or left-right checks) and noise arise from the matching itself. Besides
SGBM's own check, the right view is matched on its own (:func:`right_disparity`) and a left
disparity it does not confirm is a hole (:func:`right_consistent`): foreground fattened over
the background beside it, and wrong matches.
The disparity search range follows from the depth range: ``minDisparity = floor(f B /
max_depth_m)`` and ``numDisparities`` the multiple of 16 that reaches ``f B / min_depth_m``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from ...errors import ConfigError
from .base import SensedFrame
from .projector import dot_pattern, lit_images
from .rgb_noise import add_rgb_noise
from .stereo_pair import StereoPair, render_pair

if TYPE_CHECKING:
    from ..scene_model import Scene

BASELINE_RANGE_M = (0.050, 0.120)


@dataclass(frozen=True)
class StereoConfig:
    """The stereo model's parameters, with their units.

    Attributes:
        baseline_m: distance (m) between the eyes, 0.05-0.12; 63 mm, the ZED Mini's.
        min_depth_m, max_depth_m: depth range (m) the disparity search covers.
        block_size_px: SGBM matching block side (px, odd).
        p1_per_px, p2_per_px: SGBM smoothness penalties per block pixel (OpenCV's P1 =
            8 and P2 = 32 times the block area, for one channel).
        uniqueness_pct: margin (%) by which the best match must beat the second best.
        disp12_max_diff_px: largest left-right disparity disagreement (px) kept.
        speckle_window_px: largest connected disparity blob (px) removed as a speckle.
        speckle_range_px: disparity variation (px) within one blob.
        prefilter_cap: SGBM's clip (DN) of the prefiltered image's x derivative (OpenCV's
            stereo sample: 63).
        right_check_px: largest disagreement (px) between a left disparity and the right
            view's own disparity at the pixel it matched (a second SGBM pass, on the mirrored
            pair); a pixel beyond it is a hole. Negative: no right-view check.
        mode: OpenCV SGBM mode, ``sgbm`` (5 directions), ``3way`` (faster) or ``hh`` (8 directions).
        projector: an infrared dot projector at the left eye (active stereo); off: passive.
        pattern_blur_px: Gaussian sigma (px) of the projected dots.
        ambient_dn: infrared image level (0-255) of a white surface from ambient light.
        contrast_dn: pattern level (0-255) added on a white surface at full dot brightness.
        shadow_tol: relative depth mismatch beyond which a point is in the projector's shadow.
        full_well_e, read_noise_e: the imagers' electrons at full scale and RMS read noise.
    """

    baseline_m: float = 0.063
    min_depth_m: float = 0.6
    max_depth_m: float = 2.6
    block_size_px: int = 5
    p1_per_px: int = 8
    p2_per_px: int = 32
    uniqueness_pct: int = 10
    disp12_max_diff_px: int = 1
    speckle_window_px: int = 100
    speckle_range_px: int = 2
    prefilter_cap: int = 63
    right_check_px: float = 1.0
    mode: str = "3way"
    projector: bool = True
    pattern_blur_px: float = 0.8
    ambient_dn: float = 110.0
    contrast_dn: float = 140.0
    shadow_tol: float = 0.01
    full_well_e: float = 4500.0
    read_noise_e: float = 3.0

    def __post_init__(self) -> None:
        lo, hi = BASELINE_RANGE_M
        if not lo <= self.baseline_m <= hi:
            raise ConfigError(f"StereoConfig.baseline_m must lie in [{lo}, {hi}] m, got {self.baseline_m}")
        if not 0 < self.min_depth_m < self.max_depth_m:
            raise ConfigError(f"StereoConfig needs 0 < min_depth_m < max_depth_m, got {self.min_depth_m}, {self.max_depth_m}")
        if self.block_size_px < 1 or self.block_size_px % 2 == 0:
            raise ConfigError(f"StereoConfig.block_size_px must be odd and positive, got {self.block_size_px}")
        if self.mode not in _MODES:
            raise ConfigError(f"StereoConfig.mode must be one of {', '.join(_MODES)}, got {self.mode!r}")

    def disparity_range(self, focal_px: float) -> tuple[int, int]:
        """(minDisparity, numDisparities) in px covering ``[min_depth_m, max_depth_m]``."""
        fb = focal_px * self.baseline_m
        d_min = int(np.floor(fb / self.max_depth_m))
        span = int(np.ceil(fb / self.min_depth_m)) - d_min + 1
        return d_min, 16 * int(np.ceil(span / 16))


_MODES = {"sgbm": "STEREO_SGBM_MODE_SGBM", "3way": "STEREO_SGBM_MODE_SGBM_3WAY", "hh": "STEREO_SGBM_MODE_HH"}


class StereoResult(NamedTuple):
    """``rgb`` (H, W, 3) uint8 (the left eye with imager noise), ``depth`` (H, W) float32 m
    (NaN: no match), ``disparity`` (H, W) float32 px (NaN: no match)."""

    rgb: np.ndarray
    depth: np.ndarray
    disparity: np.ndarray


def match_pair(pair: StereoPair, K: np.ndarray, config: StereoConfig, rng: np.random.Generator) -> StereoResult:
    """SGBM depth of a rendered pair in the left eye (``K`` (3, 3), both eyes')."""
    import cv2

    H, W = pair.depth_left.shape
    if config.projector:
        pattern = dot_pattern(H, W, config.pattern_blur_px, rng)
        ir_l, ir_r = lit_images(pair.rgb_left, pair.rgb_right, pair.depth_right, pair.depth_left, K,
                                config.baseline_m, pattern, config.ambient_dn, config.contrast_dn, config.shadow_tol)
    else:
        from .surface import relative_luminance

        ir_l, ir_r = (relative_luminance(c) * (config.ambient_dn + config.contrast_dn) for c in (pair.rgb_left, pair.rgb_right))
    left, right = (add_rgb_noise(np.clip(np.round(ir), 0, 255).astype(np.uint8), config.full_well_e,
                                 config.read_noise_e, rng) for ir in (ir_l, ir_r))
    f = float(K[0, 0])
    d_min, n_disp = config.disparity_range(f)
    area = config.block_size_px ** 2
    sgbm = cv2.StereoSGBM_create(
        minDisparity=d_min, numDisparities=n_disp, blockSize=config.block_size_px,
        P1=config.p1_per_px * area, P2=config.p2_per_px * area, disp12MaxDiff=config.disp12_max_diff_px,
        uniquenessRatio=config.uniqueness_pct, speckleWindowSize=config.speckle_window_px,
        speckleRange=config.speckle_range_px, preFilterCap=config.prefilter_cap, mode=getattr(cv2, _MODES[config.mode]))
    disp = sgbm.compute(left, right).astype(np.float32) / 16.0  # fixed point, 4 fractional bits
    disp[disp < max(d_min, 1)] = np.nan
    if config.right_check_px >= 0:
        disp[~right_consistent(disp, right_disparity(sgbm, left, right), config.right_check_px,
                                          d_min + n_disp)] = np.nan
    depth = (f * config.baseline_m / disp).astype(np.float32)
    rgb = add_rgb_noise(pair.rgb_left, config.full_well_e, config.read_noise_e, rng)
    return StereoResult(rgb, depth, disp)


def right_disparity(sgbm: Any, left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """(H, W) float32 disparity (px) of the right view: right pixel ``u`` matches left pixel
    ``u + d``. The same matcher on the mirrored pair (the mirrored right image as the
    reference) gives it; below ``minDisparity``: no match (NaN). Its rightmost
    ``minDisparity + numDisparities`` columns are never searched (the mirror of the left
    view's leftmost columns)."""
    d = sgbm.compute(np.ascontiguousarray(right[:, ::-1]), np.ascontiguousarray(left[:, ::-1]))
    d = d[:, ::-1].astype(np.float32) / 16.0
    d[d < max(sgbm.getMinDisparity(), 1)] = np.nan
    return d


def right_consistent(disp_left: np.ndarray, disp_right: np.ndarray, tol_px: float, unsearched: int = 0) -> np.ndarray:
    """(H, W) bool: left pixels whose disparity ``disp_left`` (H, W) px (NaN: none) agrees
    within ``tol_px`` with ``disp_right`` (H, W) (:func:`right_disparity`) at the right pixel
    it matched, ``round(u - d)``. Foreground fattened over the background beside it (the
    block straddling the edge) fails: its right pixel sees the background. A left pixel
    that matched one of the right view's last ``unsearched`` columns (which the right
    view's matcher never searches) keeps its disparity unchecked."""
    H, W = disp_left.shape
    u = np.arange(W, dtype=np.float32)[None, :]
    with np.errstate(invalid="ignore"):
        ur = np.rint(u - disp_left)
        inside = (ur >= 0) & (ur < W)  # False where NaN
        col = np.where(inside, ur, 0).astype(np.intp)
        dr = np.take_along_axis(disp_right, col, axis=1)
        return inside & ((np.abs(dr - disp_left) <= tol_px) | (col >= W - unsearched))


class StereoSensor:
    """Stereo depth by SGBM on the twin's rendered pair (:func:`match_pair`)."""

    name = "stereo"

    def __init__(self, config: StereoConfig | None = None):
        self.config = config or StereoConfig()

    def sense(self, scene: "Scene", seed: int) -> SensedFrame:
        from ..render import camera_model

        pair = render_pair(scene, self.config.baseline_m)
        res = match_pair(pair, camera_model(scene).K, self.config, np.random.default_rng(seed))
        return SensedFrame(res.rgb, res.depth)

    def describe(self) -> dict[str, Any]:
        return {"name": self.name, "params": asdict(self.config)}
