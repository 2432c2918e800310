"""Conventions shared by every sub-command (see docs/architecture.md, "CLI").

- With ``--json`` stdout carries exactly one JSON document; progress and logs go to stderr.
- Exit codes: 0 the command did its job (even if every capture was rejected), 2 bad
  arguments, bad input or a fault of the machine's environment (a path that cannot be
  written, a full disk, a file-size limit: one line naming the path and what to do),
  1 internal error.
"""

from __future__ import annotations

import errno
import functools
import json
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import typer
from rich.markup import escape

from ..console import err_console
from ..errors import BiDemoSynError, InputError

F = TypeVar("F", bound=Callable[..., Any])

EXIT_OK, EXIT_INTERNAL, EXIT_INPUT = 0, 1, 2


OUTPUT_OPTIONS = {"out": "--out", "viz": "--viz", "png": "--png", "rrd": "--rrd"}
"""Command parameters that name what a command writes: an OS error without a file name is
reported against them."""

_WHAT_TO_DO = {
    errno.EACCES: "not writable or readable by this user: give another path or change its permissions",
    errno.EPERM: "not permitted: give another path or change its permissions",
    errno.EROFS: "on a read-only file system: give a path on a writable disk",
    errno.ENOSPC: "the disk is full: free space or give a path on another disk (a dataset run then continues "
                  "with --resume)",
    errno.EDQUOT: "the disk quota is used up: free space or give a path on another disk",
    errno.EFBIG: "the file-size limit was reached (ulimit -f): raise the limit or give a path on another disk",
    errno.ENOENT: "not found: check the path",
    errno.ENOTDIR: "a part of the path is a file, not a folder: give another path",
    errno.EISDIR: "is a folder where a file was expected: give a file path",
    errno.EEXIST: "exists already: give a new path",
    errno.ENAMETOOLONG: "the path is too long: give a shorter one",
    errno.EMFILE: "too many open files: raise the limit (ulimit -n)",
    errno.ENOMEM: "out of memory: lower the sizes given (e.g. --points, --batch-size) or free memory",
}


def environment_fault(exc: OSError, outputs: dict[str, Any]) -> str:
    """The one-line message of an OS error: the path (the error's own file name, else the
    command's output options), the system's reason and what to do."""
    where = exc.filename
    if where is None:
        named = [f"{flag} {outputs[name]}" for name, flag in OUTPUT_OPTIONS.items() if outputs.get(name) is not None]
        where = "writing " + ", ".join(named) if named else "a file of this command"
    reason = exc.strerror or type(exc).__name__
    todo = _WHAT_TO_DO.get(exc.errno, "check the path and the machine (disk, permissions, limits)")
    return f"{where}: {reason}; {todo}"


def handle_errors(fn: F) -> F:
    """Map :class:`BiDemoSynError` to a one-line message and exit code 2, and an
    :class:`OSError` of the machine (a path that cannot be written, a full disk, a file-size
    limit) to a one-line message naming the path and what to do, also exit code 2. Python
    ignores ``SIGXFSZ``, so a write beyond ``ulimit -f`` is an ``EFBIG`` error here."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except BiDemoSynError as exc:  # escaped: "pip install 'bidemosyn[viz]'" is text, not markup
            err_console.print(f"[bold red]error:[/] {escape(str(exc))}", highlight=False, soft_wrap=True)
            raise typer.Exit(EXIT_INPUT) from None
        except (typer.Exit, typer.Abort, KeyboardInterrupt):
            raise
        except OSError as exc:
            if os.environ.get("BIDEMOSYN_DEBUG"):
                raise
            if exc.errno is None:  # a library's OSError that is no fault of the machine
                _internal(exc)
            err_console.print(f"[bold red]error:[/] {environment_fault(exc, kwargs)}", highlight=False,
                              soft_wrap=True)
            raise typer.Exit(EXIT_INPUT) from None
        except MemoryError:
            err_console.print("[bold red]error:[/] out of memory: lower the sizes given (e.g. --points, "
                              "--batch-size) or free memory", highlight=False, soft_wrap=True)
            raise typer.Exit(EXIT_INPUT) from None
        except Exception as exc:  # an internal error: keep the traceback for a bug report
            if os.environ.get("BIDEMOSYN_DEBUG"):
                raise
            _internal(exc)

    return wrapper  # type: ignore[return-value]


def _internal(exc: BaseException) -> None:
    err_console.print(
        f"[bold red]internal error:[/] {type(exc).__name__}: {exc} "
        "(set BIDEMOSYN_DEBUG=1 for the traceback)",
        highlight=False,
        soft_wrap=True,
    )
    raise typer.Exit(EXIT_INTERNAL) from None


def new_file(path: Path, option: str) -> Path:
    """``path``, checked as a file that the command is to create at the user's request (a
    figure given by ``option``): an :class:`InputError` (exit 2) naming it if it exists, since
    a command never overwrites a file in a folder it does not own, or if its folder is
    not writable."""
    if path.exists():
        raise InputError(f"exists; {option} never overwrites a file (give a new path or remove it)", path)
    parent = path.parent
    if parent.is_dir() and not os.access(parent, os.W_OK):
        raise InputError(f"the folder of {option} is not writable: give another path or change its permissions",
                         parent)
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
