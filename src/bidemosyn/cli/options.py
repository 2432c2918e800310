"""Typer options built from a config dataclass, so that a command never re-declares a field.

The dataclass is the one source of every option's name, type, default and help: each field
carries its help as ``field(default=..., metadata={"help": "..."})``. The decorator
:func:`config_options` puts one option per field into a command's signature, at the place of
a placeholder parameter, and hands the parsed values to the command as one dict under that
parameter's name::

    @app.command()
    @handle_errors
    @config_options(SynthesisConfig, "synthesis", flags={"lam": "--lambda"})
    def synthesize(out: Path = typer.Option(...), synthesis: dict = FIELDS) -> None:
        config = SynthesisConfig(**synthesis)

Field name ``batch_size`` gives ``--batch-size``; a ``bool`` field that defaults to False
gives the flag ``--name``, one that defaults to True ``--name/--no-name``; a
``tuple[str, ...]`` field takes a comma-separated list. ``unset`` makes an option default to
None (the command fills it in, e.g. from a schedule) and says in its help what decides it.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import types
import typing
from collections.abc import Callable, Collection, Mapping
from pathlib import PurePath
from typing import Annotated, Any, Optional, TypeVar, Union

import typer

F = TypeVar("F", bound=Callable[..., Any])

HELP = "help"
"""The key of a field's help in ``dataclasses.field(metadata=...)``."""

_SCALARS = (bool, int, float, str)


class _Fields:
    def __repr__(self) -> str:
        return "FIELDS"


FIELDS: Any = _Fields()
"""Default of the placeholder parameter that :func:`config_options` replaces."""


@dataclasses.dataclass(frozen=True)
class FieldOption:
    """The typer option of one dataclass field."""

    field: str
    flag: str
    annotation: Any  # Annotated[type, typer.Option(flag, help=...)]
    default: Any  # ... when the field has no default (a required option)
    parse: Callable[[Any], Any]  # the parsed command-line value -> the field's value


def _identity(value: Any) -> Any:
    return value


def _split(value: Any) -> Any:
    return value if value is None else tuple(v.strip() for v in value.split(",") if v.strip())


def _append(help_: str, note: str) -> str:
    """``"Points per cloud."`` + ``"default: X"`` -> ``"Points per cloud (default: X)."``"""
    end = "." if help_.endswith(".") else ""
    return f"{help_.removesuffix('.')} ({note}){end}"


def _unoptional(tp: Any) -> tuple[Any, bool]:
    """``X | None`` or ``Optional[X]`` -> (X, True); any other type -> (type, False)."""
    if typing.get_origin(tp) in (Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1 and len(typing.get_args(tp)) == 2:
            return args[0], True
    return tp, False


def field_options(
    cls: type,
    *,
    only: Collection[str] | None = None,
    exclude: Collection[str] = (),
    flags: Mapping[str, str] | None = None,
    unset: Mapping[str, str] | None = None,
) -> list[FieldOption]:
    """One option per field of the dataclass ``cls``, in field order.

    Args:
        only: just these fields (default: all but ``exclude``).
        exclude: fields the command does not expose (e.g. a nested config).
        flags: option declarations other than ``--field-name`` (``{"lam": "--lambda"}``).
        unset: fields whose option defaults to None, each with what then decides the
            value; the help ends with ``(default: <that>)``.

    Raises:
        TypeError: a field lacks help or has a type that no option can take (a bug of the
            command, found when the CLI is built).
    """
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"{cls!r} is not a dataclass")
    flags, unset = dict(flags or {}), dict(unset or {})
    fields = {f.name: f for f in dataclasses.fields(cls)}
    for name in [*(only or ()), *exclude, *flags, *unset]:
        if name not in fields:
            raise TypeError(f"{cls.__name__} has no field {name!r}")
    hints = typing.get_type_hints(cls)
    out = []
    for name, f in fields.items():
        if (only is not None and name not in only) or name in exclude:
            continue
        tp, optional = _unoptional(hints[name])
        help_ = f.metadata.get(HELP)
        if not help_:
            raise TypeError(f"{cls.__name__}.{name} has no help: give it field(metadata={{{HELP!r}: ...}})")
        if f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        else:
            default = ...
        parse: Callable[[Any], Any] = _identity
        if typing.get_origin(tp) is tuple and typing.get_args(tp) == (str, Ellipsis):
            tp, parse = str, _split
            default = default if default is ... or default is None else ",".join(default)
            help_ = _append(help_, "comma-separated")
        elif not (tp in _SCALARS or (isinstance(tp, type) and issubclass(tp, PurePath))):
            raise TypeError(f"{cls.__name__}.{name}: no command-line option for type {hints[name]!r}")
        if name in unset:
            default, optional = None, True
            help_ = _append(help_, f"default: {unset[name]}")
        dash = name.replace("_", "-")
        flag = flags.get(name) or (f"--{dash}/--no-{dash}" if tp is bool and default is True else f"--{dash}")
        annotation = Annotated[Optional[tp] if optional else tp, typer.Option(flag, help=help_)]
        out.append(FieldOption(name, flag, annotation, default, parse))
    return out


def config_options(cls: type, dest: str, **select: Any) -> Callable[[F], F]:
    """Decorator: replace the command's parameter ``dest`` (default :data:`FIELDS`) by one
    option per field of ``cls`` (see :func:`field_options` for ``select``); the command gets
    ``{field: value}`` as ``dest``. Stack it under ``@handle_errors``; apply it once per
    dataclass (field names must not clash with the command's other parameters)."""
    options = field_options(cls, **select)

    def decorate(fn: F) -> F:
        sig = inspect.signature(fn)
        if dest not in sig.parameters:
            raise TypeError(f"{fn.__name__} has no parameter {dest!r} to hold the {cls.__name__} options")
        hints = typing.get_type_hints(fn, include_extras=True)
        params: list[inspect.Parameter] = []
        for p in sig.parameters.values():
            if p.name != dest:
                params.append(p.replace(annotation=hints.get(p.name, p.annotation)))
                continue
            for o in options:
                if o.field in sig.parameters:
                    raise TypeError(f"{fn.__name__}: {cls.__name__}.{o.field} clashes with a parameter")
                params.append(inspect.Parameter(o.field, inspect.Parameter.POSITIONAL_OR_KEYWORD,
                                                default=o.default, annotation=o.annotation))

        @functools.wraps(fn)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            kwargs[dest] = {o.field: o.parse(kwargs.pop(o.field, o.default)) for o in options}
            return fn(*args, **kwargs)

        wrapper.__signature__ = sig.replace(parameters=params)  # type: ignore[attr-defined]
        wrapper.__annotations__ = {p.name: p.annotation for p in params if p.annotation is not p.empty}
        return wrapper  # type: ignore[return-value]

    return decorate
