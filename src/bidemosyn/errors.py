"""The exception hierarchy of bidemosyn.

Every error raised for bad input derives from :class:`BiDemoSynError`. Messages name the
file and the field that is wrong and say what was expected, so a user can fix the input
without reading code.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path


class BiDemoSynError(Exception):
    """Root of every error that bidemosyn raises on purpose."""


class InputError(BiDemoSynError):
    """A file or value supplied by the user is malformed.

    Args:
        message: what is wrong and what was expected.
        path: the offending file, if any.
        field: the offending field inside that file (dotted path, e.g. ``keyposes[3].left.pose``).
    """

    def __init__(self, message: str, path: str | Path | None = None, field: str | None = None):
        self.path = None if path is None else Path(path)
        self.field = field
        where = []
        if path is not None:
            where.append(str(path))
        if field:
            where.append(f"field '{field}'")
        prefix = ": ".join(where)
        super().__init__(f"{prefix}: {message}" if prefix else message)


class AmbiguousObjectError(InputError):
    """A capture shows two candidates for one object that perception cannot tell apart (a
    same-colour distractor about as like the demo's object as the object's own, partly
    hidden, view): choosing either could put the object elsewhere. Synthesis records it as
    ``perceive / ambiguous-object``."""


class ConfigError(BiDemoSynError, ValueError):
    """A setting or argument has an invalid value (a config dataclass's field, a function's
    or the command line's argument). The message names the setting and says what was
    expected; a ``ValueError`` too, so ``except ValueError`` keeps catching it.

    Args:
        message: the setting, what is wrong and what was expected.
        setting: the offending field or argument (e.g. ``lam`` of ``AlignParams``), kept for callers.
    """

    def __init__(self, message: str, setting: str | None = None):
        self.setting = setting
        super().__init__(message)


class UnknownNameError(BiDemoSynError, KeyError):
    """A name (task, platform, segmenter, object, ...) is not one of the valid choices."""

    def __init__(self, kind: str, name: str, valid: Iterable[str]):
        self.kind, self.name, self.valid = kind, name, sorted(valid)
        super().__init__(f"unknown {kind} '{name}'; valid names: {', '.join(self.valid) or '(none)'}")

    def __str__(self) -> str:  # KeyError would quote the message otherwise
        return self.args[0]


class MissingExtraError(BiDemoSynError, ImportError):
    """An optional dependency is not installed."""

    def __init__(self, package: str, extra: str, feature: str):
        super().__init__(
            f"{feature} needs the optional package '{package}'; install it with "
            f"pip install 'bidemosyn[{extra}]'"
        )


class SystemSetupError(BiDemoSynError):
    """The machine lacks something bidemosyn needs (for example EGL for headless rendering)."""
