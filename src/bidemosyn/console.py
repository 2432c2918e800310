"""The stderr console that progress bars and log lines go to: with ``--json``, stdout
carries exactly one JSON document, so nothing else may print there."""

from __future__ import annotations

from rich.console import Console

err_console = Console(stderr=True)
