"""Segmenters: image masks of the task's objects, selected by name.

``classic`` (default, no weights), ``masks`` (user-supplied PNGs), ``florence2-sam2``
(open-vocabulary boxes then SAM2 masks, through ``transformers``) and ``yoloe``
(through ``ultralytics``). The optional backends load lazily: naming one imports only its module.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np

from ...capture import Capture
from ...errors import UnknownNameError
from ..cloud import SceneCloud
from ..spec import ObjectSpec

_BACKENDS = {
    "classic": ("bidemosyn.perception.segment.classic", "ClassicSegmenter"),
    "masks": ("bidemosyn.perception.segment.masks", "MaskFileSegmenter"),
    "florence2-sam2": ("bidemosyn.perception.segment.florence_sam", "Florence2Sam2Segmenter"),
    "yoloe": ("bidemosyn.perception.segment.yoloe", "YoloeSegmenter"),
}


class Segmenter(Protocol):
    """Turns a capture into one (H, W) bool mask per object spec."""

    name: str

    def segment(self, capture: Capture, specs: Sequence[ObjectSpec], scene: SceneCloud) -> dict[str, np.ndarray]:
        """Masks (H, W) bool keyed by object name; raise InputError naming an object that
        cannot be found."""
        ...


def segmenter_names() -> list[str]:
    """Valid segmenter names."""
    return sorted(_BACKENDS)


def make_segmenter(name: str, **options: Any) -> Segmenter:
    """Build the segmenter registered as ``name`` with backend ``options``.

    Raises:
        UnknownNameError: ``name`` is not registered (the message lists valid names).
        MissingExtraError: the backend's optional package is not installed.
    """
    if name not in _BACKENDS:
        raise UnknownNameError("segmenter", name, _BACKENDS)
    module, cls = _BACKENDS[name]
    return getattr(importlib.import_module(module), cls)(**options)
