"""An infrared dot projector at the left eye: the texture that lets stereo match plain surfaces.

The pattern is a random image in the projector's (the left eye's) pixels, blurred to the
dots' size. The left eye sees it at its own pixels. A right-eye pixel sees the pattern
where its surface point projects into the projector, if the projector lights that point
(its left depth agrees with the point's depth; else it is in the projector's shadow). The
light returned scales with the surface's luminance, so dark surfaces return little pattern.
"""

from __future__ import annotations

import numpy as np

from .surface import pixel_rays, relative_luminance


def dot_pattern(height: int, width: int, blur_px: float, rng: np.random.Generator) -> np.ndarray:
    """(H, W) float32 pattern in [0, 1]: uniform noise blurred by a Gaussian of ``blur_px``, rescaled."""
    import cv2

    p = cv2.GaussianBlur(rng.random((height, width)).astype(np.float32), (0, 0), blur_px)
    lo, hi = float(p.min()), float(p.max())
    return (p - lo) / max(hi - lo, 1e-9)


def lit_images(rgb_left: np.ndarray, rgb_right: np.ndarray, depth_right: np.ndarray, depth_left: np.ndarray,
               K: np.ndarray, baseline_m: float, pattern: np.ndarray, ambient_dn: float, contrast_dn: float,
               shadow_tol: float) -> tuple[np.ndarray, np.ndarray]:
    """The two infrared images (H, W) float32 DN: ``luminance * (ambient_dn + contrast_dn *
    pattern)`` per eye, the pattern 0 where the projector does not light the point.
    ``shadow_tol`` is the relative depth difference beyond which a right-eye point is in
    the projector's shadow."""
    import cv2

    lum_l, lum_r = relative_luminance(rgb_left), relative_luminance(rgb_right)
    ir_l = lum_l * (ambient_dn + contrast_dn * pattern)
    x, _ = pixel_rays(K, *depth_right.shape)
    z = depth_right.astype(np.float32)
    # the right-eye point (x z, y z, z) lies at x z + B in the left (projector) frame
    u = (K[0, 0] * (x + np.float32(baseline_m) / z) + K[0, 2]).astype(np.float32)
    v = np.broadcast_to(np.arange(depth_right.shape[0], dtype=np.float32)[:, None], u.shape)
    u = np.nan_to_num(u, nan=-1.0)
    seen = cv2.remap(pattern, u, np.ascontiguousarray(v), cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    z_proj = cv2.remap(np.nan_to_num(depth_left, nan=np.inf).astype(np.float32), u, np.ascontiguousarray(v),
                       cv2.INTER_NEAREST, borderMode=cv2.BORDER_CONSTANT, borderValue=np.inf)
    with np.errstate(invalid="ignore"):
        lit = np.abs(z_proj - z) <= shadow_tol * z
    ir_r = lum_r * (ambient_dn + contrast_dn * np.where(lit, seen, 0.0))
    return ir_l.astype(np.float32), ir_r.astype(np.float32)
