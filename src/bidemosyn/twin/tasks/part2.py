"""The tasks of part 2 (issue #4) by CLI name; each module is optional while it is written."""

from __future__ import annotations

from importlib import import_module

from .base import Task

_MODULES = {"inserting": "inserting.Inserting", "pressing": "pressing.Pressing", "reorient": "reorient.Reorient",
            "reorient+unscrew": "reorient_unscrew.ReorientUnscrew", "unscrew+pouring": "unscrew_pouring.UnscrewPouring"}


def part2_tasks() -> dict[str, type[Task]]:
    out = {}
    for name, target in _MODULES.items():
        module, cls = target.split(".")
        try:
            out[name] = getattr(import_module(f"{__package__}.{module}"), cls)
        except ModuleNotFoundError as exc:
            if exc.name != f"{__package__}.{module}":
                raise
    return out
