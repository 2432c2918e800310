"""The folder source: capture dirs that any other driver writes into a watched folder.

A capture dir counts once it loads (``camera.json``, ``rgb.png`` and its depth file all
readable); a driver that writes it under a name starting with ``.`` and renames it into
place never shows a half-written one. The newest complete dir (by name) is the feed and
what a cycle captures; each new one is a new scene (a new feed ``version``).
"""

from __future__ import annotations

import threading
import time
from pathlib import Path

import numpy as np

from ...capture import Capture, load_capture
from ...errors import BiDemoSynError
from .base import Frame, Grab


EXTRA_FILES = ("gt.json",)
"""Files of a watched capture dir copied beside the station's copy (the twin's ground truth,
for ``twin replay``); the station never reads them."""


def _extra_files(capture: Capture) -> dict:
    from ...readers import read_json

    out = {}
    for name in EXTRA_FILES:
        path = capture.path / name if capture.path is not None else None
        if path is not None and path.is_file():
            try:
                out[name] = read_json(path)
            except BiDemoSynError:
                pass
    return out


class FolderSource:
    """Watches ``folder`` (an existing folder) every ``poll_s`` seconds."""

    kind = "folder"

    def __init__(self, folder: str | Path, poll_s: float = 0.2, size: tuple[int, int] = (640, 480)):
        self.folder = Path(folder)
        if not self.folder.is_dir():
            from ...errors import InputError

            raise InputError("the folder to watch for capture dirs does not exist", self.folder, "--watch")
        self.poll_s = poll_s
        self._lock = threading.Lock()
        self._seen: set[str] = set()
        self._latest: Capture | None = None
        self._version = 0
        self._last_poll = 0.0
        w, h = size
        self._blank = np.zeros((h, w, 3), np.uint8)

    def _poll(self) -> None:
        now = time.monotonic()
        if now - self._last_poll < self.poll_s:
            return
        self._last_poll = now
        names = sorted(p.name for p in self.folder.iterdir() if p.is_dir() and not p.name.startswith("."))
        for name in names:
            if name in self._seen:
                continue
            try:
                cap = load_capture(self.folder / name)
            except (BiDemoSynError, OSError):
                continue  # not complete yet: looked at again on the next poll
            self._seen.add(name)
            if self._latest is None or name > self._latest.name:
                self._latest, self._version = cap, self._version + 1

    def frame(self) -> Frame:
        with self._lock:
            self._poll()
            rgb = self._latest.rgb if self._latest is not None else self._blank
            return Frame(rgb, self._version)

    def grab(self) -> Grab | None:
        with self._lock:
            self._poll()
            if self._latest is None:
                return None
            return Grab(self._latest, self._version, self._latest.name, _extra_files(self._latest))

    def close(self) -> None:
        pass

    def describe(self) -> dict:
        return {"kind": self.kind, "folder": str(self.folder)}
