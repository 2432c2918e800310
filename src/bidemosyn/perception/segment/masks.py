"""The ``masks`` segmenter: one PNG per object, supplied by the user.

Masks are read from ``<masks_dir>/<object name>.png`` (default ``<capture dir>/masks``);
any non-zero pixel belongs to the object.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from PIL import Image, UnidentifiedImageError

from ...capture import Capture
from ...errors import InputError
from ..cloud import SceneCloud
from ..spec import ObjectSpec


class MaskFileSegmenter:
    """Reads user masks. ``masks_dir``: a folder of ``<name>.png``; relative paths and
    the default (``masks``) resolve against the capture dir."""

    name = "masks"

    def __init__(self, masks_dir: str | Path = "masks"):
        self.masks_dir = Path(masks_dir)

    def _dir(self, capture: Capture) -> Path:
        if self.masks_dir.is_absolute() or capture.path is None:
            return self.masks_dir
        return capture.path / self.masks_dir

    def segment(self, capture: Capture, specs: Sequence[ObjectSpec], scene: SceneCloud) -> dict[str, np.ndarray]:
        d = self._dir(capture)
        shape = (capture.camera.height, capture.camera.width)
        out = {}
        for spec in specs:
            path = d / f"{spec.name}.png"
            if not path.is_file():
                raise InputError(f"object '{spec.name}': mask file not found (the masks segmenter needs "
                                 f"one PNG per object, named <object name>.png)", path)
            try:
                with Image.open(path) as im:
                    m = np.asarray(im.convert("L")) > 0
            except (UnidentifiedImageError, OSError) as exc:
                raise InputError(f"object '{spec.name}': not a readable PNG ({exc})", path) from None
            if m.shape != shape:
                raise InputError(f"object '{spec.name}': mask is {m.shape[1]}x{m.shape[0]}, the capture is "
                                 f"{shape[1]}x{shape[0]}", path)
            if not m.any():
                raise InputError(f"object '{spec.name}': the mask is empty", path)
            out[spec.name] = m
        return out
