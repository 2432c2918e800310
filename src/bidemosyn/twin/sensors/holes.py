"""Where a stereo depth camera reports no depth: dark, specular and steep surfaces, too close.

- dark: too little of the projected pattern comes back from a low-reflectance surface; the
  rendered RGB's relative luminance stands in for the infrared reflectance.
- specular: a highlight saturates the imagers and washes the pattern out (all three RGB
  channels at or above a level).
- steep: at grazing incidence the surface's texture is foreshortened beyond matching.
"""

from __future__ import annotations

import numpy as np

from .surface import incidence_cos, relative_luminance


def dark_holes(rgb: np.ndarray, luminance_below: float, probability: float, rng: np.random.Generator) -> np.ndarray:
    """(H, W) bool: pixels darker than ``luminance_below`` (relative luminance, 0-1), each a
    hole with ``probability``."""
    dark = relative_luminance(rgb) < luminance_below
    return dark & (rng.random(dark.shape) < probability)


def specular_holes(rgb: np.ndarray, saturation_dn: int) -> np.ndarray:
    """(H, W) bool: pixels whose three channels are all at or above ``saturation_dn`` (0-255)."""
    return np.all(rgb >= saturation_dn, axis=-1)


def steep_holes(depth: np.ndarray, K: np.ndarray, max_incidence_deg: float, edge_jump_m: float) -> np.ndarray:
    """(H, W) bool: pixels whose surface normal is more than ``max_incidence_deg`` (degrees)
    from the viewing ray (depth-gradient normals; depth edges are not steep surfaces)."""
    cos = incidence_cos(depth, K, edge_jump_m)
    with np.errstate(invalid="ignore"):
        return cos < np.cos(np.deg2rad(max_incidence_deg))
