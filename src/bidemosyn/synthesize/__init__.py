"""The synthesis run: one or more seed demos and a folder of captures in, a dataset out. It
only orchestrates the stages (perceive, align, validate, write):

- :func:`synthesize` (:mod:`.run`) runs it over a folder of capture dirs;
- :class:`Synthesizer` (:mod:`.pipeline`) handles one capture;
- :mod:`.seed` prepares the demo(s) once;
- :mod:`.workers` and :mod:`.forkserver` run captures in worker processes.

The names are imported on first use, so that the CLI can start the fork server
(:mod:`.forkserver`, which imports nothing heavy) before the pipeline is imported.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

_EXPORTS = {
    "SynthesisConfig": "config", "Synthesizer": "pipeline",
    "list_captures": "run", "synthesize": "run",
    "Seed": "seed", "load_seed": "seed", "select_seed": "seed",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
