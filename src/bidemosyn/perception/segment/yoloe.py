"""The ``yoloe`` segmenter (optional): YOLOE open-vocabulary instance segmentation through
``ultralytics``, from a local weights file (as the paper's collection UI does).

Install with ``pip install 'bidemosyn[yoloe]'`` (it pulls torchvision; not part of ``all``).
Text prompts need YOLOE's text encoder weights available locally as ultralytics expects
them; nothing is downloaded on purpose here.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ...capture import Capture
from ...errors import InputError, MissingExtraError
from ..cloud import SceneCloud
from ..spec import ObjectSpec


def _import():
    try:
        import ultralytics
    except ImportError:
        raise MissingExtraError("ultralytics", "yoloe", "the yoloe segmenter") from None
    return ultralytics


class YoloeSegmenter:
    """One mask per object: the most confident YOLOE instance of its prompt.

    Args:
        weights: a local YOLOE segmentation weights file (``*.pt``).
        conf: detection confidence threshold.
        device: torch device string.
    """

    name = "yoloe"

    def __init__(self, weights: str | Path | None = None, conf: float = 0.1, device: str = "cpu"):
        if weights is None or not Path(weights).is_file():
            raise InputError("the yoloe segmenter needs a local YOLOE weights file (--weights FILE.pt)",
                             None if weights is None else Path(weights))
        ul = _import()
        self.model = ul.YOLOE(str(weights))
        self.conf, self.device = conf, device

    def segment(self, capture: Capture, specs: Sequence[ObjectSpec], scene: SceneCloud) -> dict[str, np.ndarray]:
        prompts = [s.prompt for s in specs]
        self.model.set_classes(prompts, self.model.get_text_pe(prompts))
        res = self.model.predict(capture.rgb[..., ::-1], conf=self.conf, device=self.device, retina_masks=True,
                                 verbose=False)[0]
        H, W = capture.rgb.shape[:2]
        out = {}
        cls = res.boxes.cls.cpu().numpy().astype(int) if res.boxes is not None else np.zeros(0, int)
        conf = res.boxes.conf.cpu().numpy() if res.boxes is not None else np.zeros(0)
        masks = res.masks.data.cpu().numpy() > 0.5 if res.masks is not None else np.zeros((0, H, W), bool)
        for k, spec in enumerate(specs):
            idx = np.flatnonzero(cls == k)
            if len(idx) == 0:
                raise InputError(f"object '{spec.name}': YOLOE found no instance of '{spec.prompt}'", capture.path)
            m = masks[idx[np.argmax(conf[idx])]]
            if m.shape != (H, W):
                import cv2

                m = cv2.resize(m.astype(np.uint8), (W, H), interpolation=cv2.INTER_NEAREST) > 0
            out[spec.name] = m
        return out
