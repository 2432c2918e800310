"""A capture of the scene as a sensor model records it, with the model in its meta.

``meta["sensor"]`` records the model's name, every parameter and the seed it drew from, so
a reader knows how the capture was made and can make it again.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ...capture import Capture
from .base import SensorModel, seed_from_meta

if TYPE_CHECKING:
    from ..scene_model import Scene


def sense_capture(scene: "Scene", sensor: SensorModel | None, meta: dict[str, Any] | None = None) -> Capture:
    """A :class:`Capture` of the scene as it is now through ``sensor``, seeded by
    :func:`~.base.seed_from_meta` (the meta's scene ``seed`` and ``index``); with no sensor,
    the clean render (:func:`~..render.render_capture`, no ``meta["sensor"]``)."""
    import mujoco

    from ..render import camera_model, render_capture

    if sensor is None:
        return render_capture(scene, meta)
    meta = dict(meta or {})
    seed = seed_from_meta(meta)
    mujoco.mj_forward(scene.model, scene.data)
    frame = sensor.sense(scene, seed)
    joints = {arm: scene.joints(arm) for arm in scene.arms}
    meta["sensor"] = {**sensor.describe(), "seed": seed}
    return Capture(rgb=frame.rgb, depth=frame.depth, camera=camera_model(scene), meta=meta, robot_joints=joints)
