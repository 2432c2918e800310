"""Conventions shared by every sub-command (see docs/architecture.md, "CLI").

- With ``--json`` stdout carries exactly one JSON document; progress and logs go to stderr.
- Exit codes: 0 the command did its job (even if every capture was rejected), 2 bad
  arguments or bad input (one-line message), 1 internal error.
"""

from __future__ import annotations

import functools
import json
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import typer

from ..console import err_console
from ..errors import BiDemoSynError, InputError

F = TypeVar("F", bound=Callable[..., Any])

EXIT_OK, EXIT_INTERNAL, EXIT_INPUT = 0, 1, 2


def handle_errors(fn: F) -> F:
    """Map :class:`BiDemoSynError` to a one-line message and exit code 2."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except BiDemoSynError as exc:
            err_console.print(f"[bold red]error:[/] {exc}", highlight=False, soft_wrap=True)
            raise typer.Exit(EXIT_INPUT) from None
        except (typer.Exit, typer.Abort, KeyboardInterrupt):
            raise
        except Exception as exc:  # an internal error: keep the traceback for a bug report
            if os.environ.get("BIDEMOSYN_DEBUG"):
                raise
            err_console.print(
                f"[bold red]internal error:[/] {type(exc).__name__}: {exc} "
                "(set BIDEMOSYN_DEBUG=1 for the traceback)",
                highlight=False,
                soft_wrap=True,
            )
            raise typer.Exit(EXIT_INTERNAL) from None

    return wrapper  # type: ignore[return-value]


def new_file(path: Path, option: str) -> Path:
    """``path``, checked as a file that the command is to create at the user's request (a
    figure given by ``option``): an :class:`InputError` (exit 2) naming it if it exists, since
    a command never overwrites a file in a folder it does not own."""
    if path.exists():
        raise InputError(f"exists; {option} never overwrites a file (give a new path or remove it)", path)
    return path


def emit_summary(data: Any, as_json: bool, message: str) -> None:
    """A command's result: ``data`` as the one JSON document on stdout with ``--json``,
    else ``message`` on stderr."""
    if as_json:
        emit_json(data)
    else:
        err_console.print(message)


def emit_json(data: Any) -> None:
    """Write one JSON document to stdout."""
    sys.stdout.write(json.dumps(data, default=_default) + "\n")
    sys.stdout.flush()


def _default(o: Any) -> Any:
    import numpy as np

    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")
