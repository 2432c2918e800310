"""What perception is asked for (:class:`ObjectSpec`) and what it returns (:class:`ObjectEstimate`).

An object's frame (the ``T_world_obj`` of an estimate) is fixed by its shape model
(see :mod:`bidemosyn.perception.categories` and docs/perception.md):

- ``cylinder`` upright (bottle, cup, capped bottle, cap): origin on the axis at half
  height, z up the axis, x a horizontal axis (yaw follows the reference when axial).
- ``cylinder`` lying (marker, pen): origin on the axis at half length, x along the axis
  (sign from the shape's mass asymmetry), z the up direction orthogonal to x.
- ``mug``: a cylinder whose x axis points from the body axis to the handle.
- ``box``: origin at the box centre, x along the longer horizontal side, z up.
- ``generic``: centroid + PCA (Eq. 8-9) with the extent-centre correction.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from ..errors import ConfigError

from .categories import SHAPES

SYMMETRIES = ("none", "axial")
RESTS = ("upright", "lying", "any")
ORIGINS = ("center", "contact")


@dataclass(frozen=True)
class ObjectSpec:
    """One object to perceive.

    Attributes:
        name: the object's key (demo.json, gt.json, perceive's output).
        prompt: category-level text prompt, e.g. "bottle" or "blue bottle".
        category: the category, e.g. "bottle", "mug", "marker", "cap", "box".
        arm: "left" or "right" (the arm that acts on it) or None; in two-object tasks the
            left-arm object lies in the x<0 half of the workspace.
        symmetry: "axial" for rotationally symmetric objects (their yaw follows the
            reference) or "none".
        rests: "upright" or "lying" on the table, or "any" (decided per capture from the
            points' shape: lying when the footprint is much longer than the height).
        shape: shape model name; None picks the category's default.
        origin: "center" (box centre on the axis) or "contact" (the point where the
            object touches the table, as the paper's collection tool does for cups and
            bottles; upright objects only).
        size: (3,) the oriented-box size ``l, w, h`` (m) of the same object in the demo, or
            None: a segmenter may rank candidates that fit the category alike by it (a
            screwdriver and a marker both lie like a marker).
        seen_size: (3,) ``l >= w, h`` (m), the extents of the demo's visible points of the
            object (:func:`~.seen_size.seen_size`), or None: what a cluster of the same
            object measures (an upright cylinder's cluster is about its radius deep, its
            fitted box its diameter), which ranks candidates in place of ``size``.
    """

    name: str
    prompt: str
    category: str
    arm: str | None = None
    symmetry: str = "none"
    rests: str = "upright"
    shape: str | None = None
    origin: str = "center"
    size: tuple[float, float, float] | None = None
    seen_size: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        if not self.name:
            raise ConfigError("ObjectSpec.name must be a non-empty string", "name")
        if not self.category:
            raise ConfigError(f"object '{self.name}': category must be a non-empty string, e.g. 'bottle'", "category")
        if self.arm not in (None, "left", "right"):
            raise ConfigError(f"object '{self.name}': arm must be 'left', 'right' or None, got {self.arm!r}", "arm")
        if self.symmetry not in SYMMETRIES:
            raise ConfigError(f"object '{self.name}': symmetry must be one of {SYMMETRIES}, got {self.symmetry!r}", "symmetry")
        if self.rests not in RESTS:
            raise ConfigError(f"object '{self.name}': rests must be one of {RESTS}, got {self.rests!r}", "rests")
        if self.origin not in ORIGINS:
            raise ConfigError(f"object '{self.name}': origin must be one of {ORIGINS}, got {self.origin!r}", "origin")
        if self.origin == "contact" and self.rests == "lying":
            raise ConfigError(f"object '{self.name}': origin 'contact' needs rests 'upright' (or 'any')", "origin")
        if self.shape is not None:
            if self.shape not in SHAPES:
                raise ConfigError(f"object '{self.name}': shape must be one of {SHAPES}, got {self.shape!r}", "shape")


class ObjectEstimate(NamedTuple):
    """The perceived state of one object.

    Attributes:
        T_world_obj: (4, 4) object pose in the world frame (frame per shape model).
        size: (3,) oriented box size ``l, w, h`` along the object's x, y, z, metres.
        points: (N, 3) world points of the object's visible surface.
        colors: (N, 3) uint8 RGB of those points.
        mask: (H, W) bool image mask.
        axis_confident: False when the x-axis sign came from the reference or a canonical
            rule rather than the object's own shape.
        depth_sigma: sigma (m) of the depth noise at the object's distance, measured on
            the table; 0 where the depth is noise-free (the table's noise at most
            ``PerceptionConfig.denoise_k``): how far its points scatter off its surface.
        axis_support: the object's own shape cue for its x-axis sign, in standard errors
            of the cue (positive: for it, negative: against it, 0: none measured or none
            comparable: the reference's own sign rests on no cue).
        axis_hidden: an end of the (lying) object is hidden and its visible end neither
            decided the sign nor lies level with its middle, where the reference's sign
            rests on a cue: the capture shows too little of the object to check a sign
            taken from the reference.
    """

    T_world_obj: np.ndarray
    size: np.ndarray
    points: np.ndarray
    colors: np.ndarray
    mask: np.ndarray
    axis_confident: bool = True
    depth_sigma: float = 0.0
    axis_support: float = 0.0
    axis_hidden: bool = False
