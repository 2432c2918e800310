"""Dual-arm workcells built from robot descriptions that other installed packages ship.

Each entry of :data:`WORKCELLS` returns a workcell document (the fields of docs/formats.md,
without ``format``) whose model is a file of an installed wheel; nothing downloads at run
time. :func:`bidemosyn.workcell.load_workcell` accepts these names like the twin's own
(``load_workcell("panda-pair")``) and writes the document into the user's cache folder.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from .aloha import aloha
from .baxter import baxter
from .panda import panda_pair
from .ur5 import ur5_pair

WORKCELLS: dict[str, Callable[[], dict[str, Any]]] = {
    "aloha": aloha,
    "baxter": baxter,
    "panda-pair": panda_pair,
    "ur5-pair": ur5_pair,
}
"""Workcell name -> function returning its document (raises MissingExtraError naming the extra)."""

__all__ = ["WORKCELLS"]
