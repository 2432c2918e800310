"""``ideal``: the clean render, as a perfect camera would see the scene (debugging, ground truth)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .base import SensedFrame

if TYPE_CHECKING:
    from ..scene_model import Scene


class IdealSensor:
    """The rendered RGB and exact metric depth, unchanged (no parameter, no randomness)."""

    name = "ideal"

    def sense(self, scene: "Scene", seed: int) -> SensedFrame:
        from ..render import render_rgbd

        return SensedFrame(*render_rgbd(scene))

    def describe(self) -> dict[str, Any]:
        return {"name": self.name, "params": {}}
