"""What the page draws of each task object: perception on the current capture (the same
``perceive_scene`` as the pipeline's), the mask outline, the centroid and the x axis in
pixels, and the object's deviation from the demo and its cell.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np

from ..capture import Capture
from ..errors import BiDemoSynError
from ..geometry import wrap_deg
from .zones import Zone, project

OUTLINE_POINTS = 64
"""Most vertices of a mask outline sent to the page (the polygon is simplified down to it)."""


class Detection(NamedTuple):
    """One perceived object. Pixels are (u right, v down) of the capture image.

    Attributes:
        outline_px: (N, 2) mask outline.
        centre_px: (2,) the object's origin projected.
        arrow_px: (2,) the tip of its x axis (``arrow_m`` metres long) projected.
        p_world: (3,) position, world frame, metres.
        dp_world: (3,) position minus the demo's, metres.
        yaw_dev_deg: yaw about world z minus the demo's, degrees in (-180, 180].
        cell: row-major cell of its zone, or None outside the zone.
    """

    name: str
    outline_px: np.ndarray
    centre_px: np.ndarray
    arrow_px: np.ndarray
    p_world: np.ndarray
    dp_world: np.ndarray
    yaw_dev_deg: float
    cell: int | None
    symmetric: bool

    def to_json(self) -> dict[str, Any]:
        return {
            "outline": np.round(self.outline_px, 1).tolist(), "centre": np.round(self.centre_px, 1).tolist(),
            "arrow": np.round(self.arrow_px, 1).tolist(), "p_world": np.round(self.p_world, 4).tolist(),
            "dp_mm": np.round(self.dp_world * 1000, 1).tolist(),
            "dist_mm": round(float(np.linalg.norm(self.dp_world[:2])) * 1000, 1),
            "yaw_dev_deg": round(self.yaw_dev_deg, 1), "cell": self.cell, "inside": self.cell is not None,
            "symmetric": self.symmetric,
        }


class SceneView(NamedTuple):
    """Every task object's :class:`Detection`, or the perception's ``error``."""

    objects: dict[str, Detection]
    error: str | None = None

    def cells(self) -> dict[str, int | None]:
        return {n: d.cell for n, d in self.objects.items()}

    def yaw_devs(self) -> dict[str, float]:
        """Per object its yaw about world z minus the demo's, degrees."""
        return {n: d.yaw_dev_deg for n, d in self.objects.items()}

    def to_json(self) -> dict[str, Any]:
        return {"objects": {n: d.to_json() for n, d in self.objects.items()}, "error": self.error}


def yaw(T_world_obj: np.ndarray) -> float:
    """Radians about world z of the object's x axis."""
    return math.atan2(float(T_world_obj[1, 0]), float(T_world_obj[0, 0]))


def mask_outline(mask: np.ndarray) -> np.ndarray:
    """(N, 2) pixels of the largest outer contour of a boolean mask, at most
    :data:`OUTLINE_POINTS` vertices; empty for an empty mask."""
    import cv2

    m = np.ascontiguousarray(mask, np.uint8)
    contours, _ = cv2.findContours(m, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    if not contours:
        return np.zeros((0, 2))
    c = max(contours, key=cv2.contourArea)
    eps = 0.5
    while len(c) > OUTLINE_POINTS:
        c = cv2.approxPolyDP(c, eps, True)
        eps *= 2
    return c.reshape(-1, 2).astype(float)


def view_scene(capture: Capture, synth: Any, zones: Mapping[str, Zone]) -> SceneView:
    """Perceive ``capture`` as the pipeline does (``synth``: the
    :class:`~bidemosyn.synthesize.Synthesizer`, its :meth:`perceive`) and measure every
    object against its first seed demo."""
    seed = synth.seeds[0]
    try:
        seen = synth.perceive(capture)
    except BiDemoSynError as exc:
        return SceneView({}, str(exc))
    return view_of_perception(seen, capture, seed, zones)


def view_of_perception(seen: Any, capture: Capture, seed: Any, zones: Mapping[str, Zone]) -> SceneView:
    """The :class:`SceneView` of a perception already made (``seen``: the
    :class:`~bidemosyn.perception.perceive.PerceivedScene` of ``capture``)."""
    out = {}
    axial = {s.name for s in seed.object_specs if s.symmetry == "axial"}
    for name, est in seen.objects.items():
        T = est.T_world_obj
        T_demo = seed.poses[name].T_world_obj
        arrow_m = max(float(np.max(est.size[:2])), 0.02)
        pts = np.array([T[:3, 3], T[:3, 3] + T[:3, 0] * arrow_m])
        uv = project(capture.camera, pts)
        zone = zones.get(name)
        out[name] = Detection(
            name, mask_outline(est.mask), uv[0], uv[1], T[:3, 3].copy(), T[:3, 3] - T_demo[:3, 3],
            wrap_deg(math.degrees(yaw(T) - yaw(T_demo))), zone.cell_of(T[:3, 3]) if zone else None, name in axial)
    return SceneView(out)
