"""What the rendered frame says about each pixel's surface: viewing ray, normal, incidence, luminance.

The normal comes from the depth image itself: the cross product of the back-projected
points' central differences along u and v (camera frame, OpenCV axes). Where the two
neighbours on either side differ by more than ``edge_jump_m`` the pixel sits on a depth
edge and has no normal (NaN): its neighbours belong to different surfaces.
"""

from __future__ import annotations

import numpy as np

_SRGB = np.arange(256) / 255.0
SRGB_TO_LINEAR = np.where(_SRGB <= 0.04045, _SRGB / 12.92, ((_SRGB + 0.055) / 1.055) ** 2.4).astype(np.float32)
"""(256,) linear intensity of each sRGB 8-bit level (IEC 61966-2-1)."""


def pixel_rays(K: np.ndarray, height: int, width: int) -> tuple[np.ndarray, np.ndarray]:
    """(x (1, W), y (H, 1)) float32 of the viewing rays ``K^-1 [u, v, 1] = (x, y, 1)``."""
    x = ((np.arange(width) - K[0, 2]) / K[0, 0]).astype(np.float32)[None, :]
    y = ((np.arange(height) - K[1, 2]) / K[1, 1]).astype(np.float32)[:, None]
    return x, y


def depth_points(depth: np.ndarray, K: np.ndarray) -> np.ndarray:
    """(H, W, 3) float32 camera-frame points (m) of a (H, W) depth image (NaN where depth is)."""
    x, y = pixel_rays(K, *depth.shape)
    z = depth.astype(np.float32)
    return np.stack([x * z, y * z, z], axis=-1)


def incidence_cos(depth: np.ndarray, K: np.ndarray, edge_jump_m: float) -> np.ndarray:
    """(H, W) float32 |cos| of the angle between each pixel's viewing ray and its surface
    normal from the depth gradient; NaN on the image border, at holes and on depth edges."""
    H, W = depth.shape
    x, y = pixel_rays(K, H, W)
    z = depth.astype(np.float32)
    X, Y = x * z, y * z
    nan = np.float32(np.nan)
    # central differences: a along u (columns), b along v (rows), on the interior
    ax, ay, az = (np.full((H, W), nan) for _ in range(3))
    bx, by, bz = (np.full((H, W), nan) for _ in range(3))
    ax[:, 1:-1], ay[:, 1:-1], az[:, 1:-1] = X[:, 2:] - X[:, :-2], Y[:, 2:] - Y[:, :-2], z[:, 2:] - z[:, :-2]
    bx[1:-1], by[1:-1], bz[1:-1] = X[2:] - X[:-2], Y[2:] - Y[:-2], z[2:] - z[:-2]
    nx, ny, nz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.abs(nx * x + ny * y + nz) / (np.sqrt(nx * nx + ny * ny + nz * nz) * np.sqrt(x * x + y * y + 1))
        cos[(np.abs(az) > edge_jump_m) | (np.abs(bz) > edge_jump_m)] = nan
    return cos


def relative_luminance(rgb: np.ndarray) -> np.ndarray:
    """(H, W) float32 Rec. 709 relative luminance in [0, 1] of an sRGB uint8 image (linearised)."""
    lin = SRGB_TO_LINEAR[rgb]
    return 0.2126 * lin[..., 0] + 0.7152 * lin[..., 1] + 0.0722 * lin[..., 2]
