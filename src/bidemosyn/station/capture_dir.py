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

from ..capture import Capture, save_capture
from ..errors import InputError
from ..readers import write_json_atomic

PNG_LEVEL = 1
"""zlib level of the capture PNGs (lossless at every level; 1 is the fastest that compresses)."""


def write_capture_dir(capture: Capture, final: Path, files: dict[str, Any] | None = None) -> Path:
    """Write ``capture`` (and ``files``: extra JSON documents by name) as the capture dir ``final``."""
    return publish_capture_dir(stage_capture_dir(capture, final, files), final)


def stage_capture_dir(capture: Capture, final: Path, files: dict[str, Any] | None = None) -> Path:
    """Write ``capture`` and ``files`` under the hidden name of ``final`` (in its folder) and
    return that dir; :func:`publish_capture_dir` renames it into place."""
    final = Path(final)
    if final.exists():
        raise InputError("a capture dir of this name exists already; it is never overwritten", final)
    tmp = final.parent / f".tmp-{os.getpid()}-{final.name}"
    tmp.mkdir(parents=True)
    save_capture(capture, tmp, png_level=PNG_LEVEL)
    for name, doc in (files or {}).items():
        write_json_atomic(tmp / name, doc)
    return tmp


def publish_capture_dir(tmp: Path, final: Path, meta: dict[str, Any] | None = None) -> Path:
    """Rename the staged dir ``tmp`` to ``final``, with ``meta`` (when given) as its
    ``meta.json``; an existing ``final`` is never replaced."""
    final = Path(final)
    if meta is not None:
        write_json_atomic(Path(tmp) / "meta.json", meta)
    if final.exists():
        raise InputError("a capture dir of this name exists already; it is never overwritten", final)
    os.rename(tmp, final)
    return final
