"""Lazy imports of the peer's packages: a missing one raises MissingExtraError naming ``aloha``."""

from __future__ import annotations

import importlib
from types import ModuleType

from ...errors import MissingExtraError

EXTRA = "aloha"


def peer_module(name: str, feature: str = "the gym-aloha peer") -> ModuleType:
    """``gym_aloha.<name>`` (``utils``, ``constants``, ``tasks.sim``); ``tasks.sim`` needs dm_control."""
    try:
        return importlib.import_module(f"gym_aloha.{name}")
    except ModuleNotFoundError as exc:
        missing = (exc.name or "gym_aloha").split(".")[0]
        package = {"gym_aloha": "gym-aloha", "dm_control": "dm-control"}.get(missing, missing)
        raise MissingExtraError(package, EXTRA, feature) from None


def have_peer() -> bool:
    """Whether gym-aloha and dm_control import (tests skip without them)."""
    try:
        peer_module("tasks.sim")
    except MissingExtraError:
        return False
    return True
