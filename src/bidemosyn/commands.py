"""Core sub-commands: version, deconstruct, quickstart."""

from __future__ import annotations

import typer


def register(app: typer.Typer) -> None:
    @app.command()
    def version() -> None:
        """Print the bidemosyn version."""
        from . import __version__

        typer.echo(__version__)
