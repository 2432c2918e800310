"""The ``florence2-sam2`` segmenter: Florence-2 finds a box from the text prompt, SAM2
turns the box into a mask (the paper's perception front end), through ``transformers``.

Weights come from a local folder only (nothing downloads)::

    <weights>/florence2/   a Florence-2 checkpoint saved with save_pretrained (model + processor)
    <weights>/sam2/        a SAM2 checkpoint (Sam2Model.save_pretrained)

SAM2's input is prepared here (resize to the model's square input, ImageNet
normalisation), so torchvision is not needed. Install with ``pip install 'bidemosyn[vfm]'``.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from ...capture import Capture
from ...errors import InputError, MissingExtraError
from ..cloud import SceneCloud
from ..spec import ObjectSpec

TASK = "<OPEN_VOCABULARY_DETECTION>"
_MEAN = np.array([0.485, 0.456, 0.406], np.float32)
_STD = np.array([0.229, 0.224, 0.225], np.float32)


def _import():
    try:
        import torch
        import transformers
    except ImportError as exc:
        raise MissingExtraError(getattr(exc, "name", None) or "transformers", "vfm",
                                "the florence2-sam2 segmenter") from None
    return torch, transformers


class Florence2Detector:
    """Text prompt -> boxes ``(x0, y0, x1, y1)`` in pixels, with a local Florence-2."""

    def __init__(self, folder: str | Path, device: str = "cpu", max_new_tokens: int = 128):
        torch, tf = _import()
        folder = Path(folder)
        if not (folder / "config.json").is_file():
            raise InputError("not a Florence-2 checkpoint folder (config.json missing)", folder)
        self.torch, self.device, self.max_new_tokens = torch, device, max_new_tokens
        self.processor = tf.AutoProcessor.from_pretrained(folder, local_files_only=True)
        self.model = tf.Florence2ForConditionalGeneration.from_pretrained(folder, local_files_only=True)
        self.model.to(device).eval()

    def detect(self, image: Any, prompt: str) -> list[np.ndarray]:
        """Boxes (4,) for ``prompt`` in ``image`` (PIL), in the model's order."""
        inputs = self.processor(text=TASK + prompt, images=image, return_tensors="pt")
        with self.torch.no_grad():
            ids = self.model.generate(input_ids=inputs["input_ids"].to(self.device),
                                      pixel_values=inputs["pixel_values"].to(self.device, self.model.dtype),
                                      max_new_tokens=self.max_new_tokens, num_beams=1, do_sample=False)
        text = self.processor.batch_decode(ids, skip_special_tokens=False)[0]
        return self.parse(text, image.size)

    def parse(self, text: str, image_size: tuple[int, int]) -> list[np.ndarray]:
        """Boxes from a generated text (``image_size`` is ``(width, height)``); spaces a
        tokenizer put around special tokens are dropped first."""
        text = re.sub(r"\s*(<[^>]+>)\s*", r"\1", text)
        out = self.processor.post_process_generation(text, task=TASK, image_size=image_size)[TASK]
        return [np.asarray(b, float) for b in out.get("bboxes", [])]


class Sam2BoxMasker:
    """Box -> mask with a local SAM2 (``Sam2Model``)."""

    def __init__(self, folder: str | Path, device: str = "cpu"):
        torch, tf = _import()
        folder = Path(folder)
        if not (folder / "config.json").is_file():
            raise InputError("not a SAM2 checkpoint folder (config.json missing)", folder)
        self.torch, self.device = torch, device
        self.model = tf.Sam2Model.from_pretrained(folder, local_files_only=True).to(device).eval()
        self.size = int(self.model.config.prompt_encoder_config.image_size)
        self._cache: tuple[int, Any] | None = None

    def _embeddings(self, rgb: np.ndarray):
        key = id(rgb)
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        img = np.asarray(Image.fromarray(rgb).resize((self.size, self.size), Image.BILINEAR), np.float32) / 255.0
        x = self.torch.from_numpy(((img - _MEAN) / _STD).transpose(2, 0, 1)[None].copy()).to(self.device)
        with self.torch.no_grad():
            emb = self.model.get_image_embeddings(pixel_values=x)
        self._cache = (key, emb)
        return emb

    def mask(self, rgb: np.ndarray, box: np.ndarray) -> np.ndarray:
        """(H, W) bool mask of the object in ``box`` (x0, y0, x1, y1) pixels of ``rgb``."""
        F = self.torch.nn.functional
        H, W = rgb.shape[:2]
        emb = self._embeddings(rgb)
        scale = np.array([self.size / W, self.size / H, self.size / W, self.size / H], np.float32)
        boxes = self.torch.tensor((np.asarray(box, np.float32) * scale)[None, None], device=self.device)
        with self.torch.no_grad():
            out = self.model(image_embeddings=emb, input_boxes=boxes, multimask_output=True)
        best = int(self.torch.argmax(out.iou_scores[0, 0]))
        logits = out.pred_masks[0, 0, best][None, None].float()
        up = F.interpolate(logits, size=(H, W), mode="bilinear", align_corners=False)[0, 0]
        return (up > 0).cpu().numpy()


class Florence2Sam2Segmenter:
    """Florence-2 boxes + SAM2 masks. ``weights``: the folder described in the module
    docstring; a box whose centre lies in the wrong arm's half is passed over."""

    name = "florence2-sam2"

    def __init__(self, weights: str | Path | None = None, device: str = "cpu", max_new_tokens: int = 128,
                 workspace_center_x: float = 0.0):
        if weights is None:
            raise InputError("the florence2-sam2 segmenter needs a local weights folder (--weights DIR) holding "
                             "florence2/ and sam2/ checkpoints")
        w = Path(weights)
        for sub in ("florence2", "sam2"):
            if not (w / sub).is_dir():
                raise InputError(f"weights folder lacks '{sub}/' (expected {w}/florence2 and {w}/sam2, each "
                                 "written by save_pretrained)", w)
        self.detector = Florence2Detector(w / "florence2", device, max_new_tokens)
        self.masker = Sam2BoxMasker(w / "sam2", device)
        self.workspace_center_x = workspace_center_x

    def _pick(self, boxes: list[np.ndarray], spec: ObjectSpec, scene: SceneCloud) -> np.ndarray | None:
        if not boxes:
            return None
        if spec.arm is None:
            return boxes[0]
        s = scene.stride
        for b in boxes:
            u, v = int((b[0] + b[2]) / 2) // s, int((b[1] + b[3]) / 2) // s
            v, u = min(v, scene.points.shape[0] - 1), min(u, scene.points.shape[1] - 1)
            x = scene.points[v, u, 0]
            if not np.isfinite(x) or (x < self.workspace_center_x) == (spec.arm == "left"):
                return b
        return boxes[0]

    def segment(self, capture: Capture, specs: Sequence[ObjectSpec], scene: SceneCloud) -> dict[str, np.ndarray]:
        image = Image.fromarray(capture.rgb)
        out = {}
        for spec in specs:
            box = self._pick(self.detector.detect(image, spec.prompt), spec, scene)
            if box is None:
                raise InputError(f"object '{spec.name}': Florence-2 found no box for prompt '{spec.prompt}'",
                                 capture.path)
            mask = self.masker.mask(capture.rgb, box)
            if not mask.any():
                raise InputError(f"object '{spec.name}': SAM2 returned an empty mask for box "
                                 f"{np.round(box).astype(int).tolist()}", capture.path)
            out[spec.name] = mask
        return out
