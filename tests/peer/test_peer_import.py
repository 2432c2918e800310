from __future__ import annotations

import sys

import pytest

from bidemosyn.errors import MissingExtraError
from bidemosyn.peer.aloha.peer_import import peer_module


def test_a_missing_peer_package_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "gym_aloha.nonexistent", None)
    with pytest.raises(MissingExtraError, match=r"bidemosyn\[aloha\]"):
        peer_module("nonexistent")
