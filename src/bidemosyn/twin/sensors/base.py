"""The sensor-model interface: what a camera makes of the scene the twin renders.

A :class:`SensorModel` turns the scene as it is now into the RGB image and metric depth
that its camera would record. ``ideal`` is the clean render; the others add the artefacts
of a real RGB-D camera. Every random choice draws from a generator seeded per capture
(:func:`capture_seed`), so the same scene seed and index give the same capture.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple, Protocol

import numpy as np

if TYPE_CHECKING:
    from ..scene_model import Scene


class SensedFrame(NamedTuple):
    """What a sensor records: ``rgb`` (H, W, 3) uint8 and ``depth`` (H, W) float32 metres,
    NaN where the sensor reports no depth, both in the capture camera's pixels."""

    rgb: np.ndarray
    depth: np.ndarray


class SensorModel(Protocol):
    """A camera model applied where the twin renders a capture."""

    name: str

    def sense(self, scene: "Scene", seed: int) -> SensedFrame:
        """The frame recorded of ``scene`` (already forwarded) with randomness from ``seed``."""
        ...

    def describe(self) -> dict[str, Any]:
        """``{"name": ..., "params": {...}}``: the model and every parameter, for ``meta.json``."""
        ...


def capture_seed(scene_seed: int, index: int) -> int:
    """The sensor seed of capture ``index`` of a scene sampling seeded with ``scene_seed``:
    a 32-bit integer from :class:`numpy.random.SeedSequence` over both, so neighbouring
    captures draw independent noise and a capture rebuilt from its meta draws the same."""
    return int(np.random.SeedSequence([abs(int(scene_seed)), abs(int(index))]).generate_state(1)[0])


def seed_from_meta(meta: dict[str, Any]) -> int:
    """:func:`capture_seed` of a capture's ``meta.json`` (``seed`` and ``index``, 0 when absent)."""
    return capture_seed(int(meta.get("seed") or 0), int(meta.get("index") or 0))
