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
    from .core import register as register_core
    from .dataset import register as register_dataset
    from .demo import register as register_demo
    from .evaluate import register as register_eval
    from .peer import register as register_peer
    from .perceive import register as register_perception
    from .train import register as register_policy
    from .quickstart import register as register_quickstart
    from .robot import register as register_robot
    from .station import register as register_station
    from .synthesize import register as register_synthesize
    from .twin import register as register_twin

    register_core(app)
    register_quickstart(app)
    register_perception(app)
    register_synthesize(app)
    register_dataset(app)
    register_station(app)
    register_demo(app)
    register_policy(app)
    register_robot(app)
    register_twin(app)
    register_eval(app)  # adds `twin eval`
    register_peer(app)


def _prestart() -> None:
    """``bidemosyn synthesize --workers N``: start the fork server before the sub-commands'
    imports, so that it imports the pipeline on the other core meanwhile (:mod:`.forkserver`)."""
    import sys

    from ..synthesize.forkserver import prestart_for_command

    prestart_for_command(sys.argv)


_prestart()
_register()


def main() -> None:
    app()


if __name__ == "__main__":
    main()
