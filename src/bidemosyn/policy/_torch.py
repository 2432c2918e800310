"""Lazy import of the optional ``torch`` dependency (the ``policy`` extra)."""

from __future__ import annotations

from types import ModuleType

from ..errors import MissingExtraError


def require_torch(feature: str = "the policy") -> ModuleType:
    """Import torch or raise :class:`MissingExtraError` naming the ``policy`` extra."""
    try:
        import torch
    except ImportError:
        raise MissingExtraError("torch", "policy", feature) from None
    return torch
