"""The collection station: a web page over a capture source for a human in the loop.

The operator re-places the objects; the page shows the live feed with each object's zone
grid, the perceived objects and their deviation from the demo, and runs the cycle
capture -> perceive -> align -> validate -> save (synthesize's pipeline and dataset writer)
on Save or, in auto mode, when the scene stands still in uncollected cells.

- :class:`StationConfig` (:mod:`.config`): the settings;
- :class:`Station` (:mod:`.station`): the sources, the cycle thread, the state the page shows;
- :func:`serve` (:mod:`.server`): the web server (extra ``station``);
- :class:`TwinSource`, :class:`FolderSource` (:mod:`.sources`): the capture sources.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

_EXPORTS = {
    "StationConfig": "config", "Station": "station", "serve": "server", "build_app": "server",
    "DatasetRun": "dataset_run", "run_cycle": "cycle", "CycleResult": "cycle",
    "Coverage": "coverage", "Zone": "zones", "object_zones": "zones",
    "parse_command": "requests", "TwinSource": "sources.twin", "FolderSource": "sources.folder",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
