"""The page's commands, validated: every field checked, a bad one named in the error.

A command is a JSON object with a ``type``:

- ``{"type": "save"}``: run a cycle (queued behind a running one);
- ``{"type": "auto", "on": bool}``: auto mode on or off;
- ``{"type": "place_next"}``: the twin source puts the objects at the suggestion;
- ``{"type": "move", "object": name, "u": px, "v": px}``: the twin source moves the object
  to where the pixel's viewing ray meets the table (``yaw_deg`` optional, from the demo's).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple

from ..errors import InputError

TYPES = ("save", "auto", "place_next", "move")
MAX_BYTES = 4096
"""Largest command accepted, bytes of JSON."""


class Command(NamedTuple):
    """A validated command: ``type`` and its fields (``object``, ``u``, ``v``, ``yaw_deg``, ``on``)."""

    type: str
    object: str | None = None
    u: float | None = None
    v: float | None = None
    yaw_deg: float | None = None
    on: bool | None = None


class RequestError(InputError):
    """A command the station refuses; ``field`` names the offending field."""

    def __init__(self, message: str, field: str):
        super().__init__(message, field=field)
        self.field, self.reason = field, message

    def to_json(self) -> dict[str, Any]:
        return {"type": "error", "field": self.field, "message": f"field '{self.field}': {self.reason}"}


def parse_command(raw: Any, objects: Sequence[str], size: tuple[int, int]) -> Command:
    """``raw`` (JSON text, bytes or an already decoded object) as a :class:`Command`;
    ``objects`` are the task's object names and ``size`` the image's (width, height) in pixels."""
    import json

    if isinstance(raw, (bytes, str)):
        if len(raw) > MAX_BYTES:
            raise RequestError(f"a command is at most {MAX_BYTES} bytes, got {len(raw)}", "body")
        try:
            raw = json.loads(raw)
        except ValueError as exc:
            raise RequestError(f"not JSON ({exc})", "body") from None
    if not isinstance(raw, dict):
        raise RequestError(f"expected a JSON object, got {type(raw).__name__}", "body")
    kind = raw.get("type")
    if kind not in TYPES:
        raise RequestError(f"expected one of {', '.join(TYPES)}, got {kind!r}", "type")
    allowed = {"save": {"type"}, "place_next": {"type"}, "auto": {"type", "on"},
               "move": {"type", "object", "u", "v", "yaw_deg"}}[kind]
    extra = sorted(set(raw) - allowed)
    if extra:
        raise RequestError(f"unknown key for a {kind!r} command; valid keys: {', '.join(sorted(allowed))}", extra[0])
    if kind == "auto":
        if not isinstance(raw.get("on"), bool):
            raise RequestError(f"expected true or false, got {raw.get('on')!r}", "on")
        return Command(kind, on=raw["on"])
    if kind != "move":
        return Command(kind)
    name = raw.get("object")
    if name not in objects:
        raise RequestError(f"expected one of the task's objects ({', '.join(objects)}), got {name!r}", "object")
    w, h = size
    u = _number(raw.get("u"), "u", 0, w)
    v = _number(raw.get("v"), "v", 0, h)
    yaw = raw.get("yaw_deg")
    yaw = None if yaw is None else _number(yaw, "yaw_deg", -360, 360)
    return Command(kind, object=name, u=u, v=v, yaw_deg=yaw)


def _number(value: Any, name: str, low: float, high: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise RequestError(f"expected a finite number, got {value!r}", name)
    if not low <= value <= high:
        raise RequestError(f"expected a number from {low:g} to {high:g}, got {value!r}", name)
    return float(value)
