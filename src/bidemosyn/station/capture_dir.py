"""A capture dir written quickly and atomically: the format of
:func:`bidemosyn.capture.save_capture` (``rgb.png``, ``depth.png`` in uint16 millimetres,
``camera.json``, ``meta.json``, ``robot_state.json``), PNGs written by OpenCV at zlib level
:data:`PNG_LEVEL` (the same pixels, a few times faster than the default level), under a
hidden name and renamed into place. An existing dir is never replaced.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from ..capture import DEPTH_PNG_SCALE, Capture
from ..errors import InputError
from ..readers import write_json_atomic

PNG_LEVEL = 1
"""zlib level of the capture PNGs (lossless at every level; 1 is the fastest that compresses)."""


def write_capture_dir(capture: Capture, final: Path, files: dict[str, Any] | None = None) -> Path:
    """Write ``capture`` (and ``files``: extra JSON documents by name) as the capture dir ``final``."""
    import cv2

    final = Path(final)
    if final.exists():
        raise InputError("a capture dir of this name exists already; it is never overwritten", final)
    tmp = final.parent / f".tmp-{os.getpid()}-{final.name}"
    tmp.mkdir(parents=True)
    params = [cv2.IMWRITE_PNG_COMPRESSION, PNG_LEVEL]
    rgb = np.ascontiguousarray(capture.rgb, dtype=np.uint8)
    _write(tmp / "rgb.png", cv2.imencode(".png", rgb[:, :, ::-1], params)[1])
    depth = np.asarray(capture.depth, dtype=np.float32)
    mm = np.clip(np.where(np.isfinite(depth), np.round(depth * DEPTH_PNG_SCALE), 0), 0, 65535).astype(np.uint16)
    _write(tmp / "depth.png", cv2.imencode(".png", mm, params)[1])
    write_json_atomic(tmp / "camera.json", capture.camera.to_json())
    if capture.meta:
        write_json_atomic(tmp / "meta.json", capture.meta)
    if capture.robot_joints is not None:
        joints = {k: np.asarray(v).tolist() for k, v in capture.robot_joints.items()}
        write_json_atomic(tmp / "robot_state.json", {"joints": joints})
    for name, doc in (files or {}).items():
        write_json_atomic(tmp / name, doc)
    os.rename(tmp, final)
    return final


def _write(path: Path, data: np.ndarray) -> None:
    with open(path, "wb") as f:
        f.write(data.tobytes())
