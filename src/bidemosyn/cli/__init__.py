"""The ``bidemosyn`` command line: the typer app (:mod:`.app`) and one module per command
group; each command module imports its stage lazily, so ``bidemosyn --help`` stays fast."""

from .app import app, main

__all__ = ["app", "main"]
