"""What the station asks of a capture source.

A source gives the live feed (:meth:`Source.frame`) and, on a cycle, one capture of the scene
as it stands (:meth:`Source.grab`). A source that can move objects itself (the twin) also
implements :meth:`Source.place`. The RealSense source takes ``frame`` from the colour stream
and ``grab`` from one aligned colour + depth frame.
"""

from __future__ import annotations

from typing import Any, NamedTuple, Protocol, runtime_checkable

import numpy as np

from ...capture import Capture


class Frame(NamedTuple):
    """One feed image: ``rgb`` (H, W, 3) uint8 at the capture camera's size; ``version``
    changes whenever the scene the source shows may have changed."""

    rgb: np.ndarray
    version: int


class Grab(NamedTuple):
    """One capture of the scene: the ``capture`` (its ``meta`` is written to ``meta.json``),
    ``name`` (a suggested capture dir name, or None), ``files`` (extra JSON documents to write
    beside it, by file name: the twin's ``gt.json``) and the feed ``version`` it shows."""

    capture: Capture
    version: int
    name: str | None = None
    files: dict[str, Any] = {}


@runtime_checkable
class Source(Protocol):
    """A capture source of the station."""

    kind: str

    def frame(self) -> Frame:
        """The latest feed image."""

    def grab(self) -> Grab | None:
        """A capture of the scene as it stands (None: nothing to capture yet)."""

    def close(self) -> None:
        """Release the device or threads."""


class Placing(Protocol):
    """A source that moves objects itself (the twin)."""

    def place(self, name: str, x: float, y: float, yaw_deg: float | None = None) -> None:
        """Put object ``name`` at world ``x, y`` (m) on the table, at ``yaw_deg`` (degrees)
        from the demo's yaw (None: its yaw now), and let it settle."""


def can_place(source: object) -> bool:
    """True when the source moves objects itself."""
    return callable(getattr(source, "place", None))
