"""A rectified stereo pair from the workcell camera: the left eye is the capture camera, the
right eye the same camera moved ``baseline_m`` along its own x axis (OpenCV: right).

The two eyes are parallel with the same intrinsics, so the pair is rectified as rendered
(rectification is the identity) and a left pixel ``(u, v)`` at depth ``z`` appears in the
right image at ``(u - f * B / z, v)``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

if TYPE_CHECKING:
    from ..scene_model import Scene


class StereoPair(NamedTuple):
    """Left and right renders: ``rgb_*`` (H, W, 3) uint8, ``depth_*`` (H, W) float32 m (NaN:
    no surface), each in its own eye's frame."""

    rgb_left: np.ndarray
    depth_left: np.ndarray
    rgb_right: np.ndarray
    depth_right: np.ndarray


def render_pair(scene: "Scene", baseline_m: float) -> StereoPair:
    """Render the pair of ``scene`` (forwarded): the capture camera, then the right eye."""
    from ..render import render_rgbd

    cam = scene.model.camera(scene.workcell.camera.name).id
    rgb_l, depth_l = render_rgbd(scene)
    pos = scene.data.cam_xpos[cam].copy()
    x_world = scene.data.cam_xmat[cam].reshape(3, 3)[:, 0]  # MuJoCo camera x = OpenCV x
    try:
        scene.data.cam_xpos[cam] = pos + baseline_m * x_world
        rgb_r, depth_r = render_rgbd(scene)
    finally:
        scene.data.cam_xpos[cam] = pos
    return StereoPair(rgb_l, depth_l, rgb_r, depth_r)
