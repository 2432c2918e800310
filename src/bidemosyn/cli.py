"""The ``bidemosyn`` command: one sub-command per verb."""

from __future__ import annotations

import typer

app = typer.Typer(
    name="bidemosyn",
    help="Turn one real bimanual demonstration into thousands of feasible demonstrations.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _register() -> None:
    """Attach the sub-commands of each stage (imports stay light: heavy deps load lazily)."""
    from .commands import register as register_core

    register_core(app)
    from .policy.cli import register as register_policy; register_policy(app)


_register()


def main() -> None:
    app()


if __name__ == "__main__":
    main()
