"""Small strict readers used by every loader: they name the file and field on failure."""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InputError


def read_bytes(path: Path) -> bytes:
    """The bytes of a user's file; a missing or unreadable one raises :class:`InputError`
    naming it (so that a per-capture loader rejects the capture instead of crashing)."""
    if not path.is_file():
        raise InputError("file not found", path)
    try:
        return path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot be read ({exc.strerror or exc}); check its permissions", path) from None


def read_text(path: Path) -> str:
    """The UTF-8 text of a user's file (see :func:`read_bytes`)."""
    try:
        return read_bytes(path).decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"not UTF-8 text (byte {exc.start})", path) from None


def read_json(path: Path) -> Any:
    """Parse a JSON file; a missing or corrupt file raises :class:`InputError` naming it."""
    text = read_text(path)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"not valid JSON at line {exc.lineno}, column {exc.colno} ({exc.msg})", path) from None


def read_yaml_document(path: Path, fmt: str) -> dict:
    """Parse a YAML config file (safe loader: never executes code) whose ``format`` is ``fmt``."""
    import yaml

    text = read_text(path)
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise InputError(f"not valid YAML {_yaml_problem(exc)}", path) from None
    if not isinstance(data, dict):
        raise InputError("expected a mapping at the top level", path)
    if data.get("format") != fmt:
        raise InputError(f"expected '{fmt}', got {data.get('format')!r}", path, "format")
    return data


def _yaml_problem(exc: Exception) -> str:
    """One line from a PyYAML error: where (1-based line and column) and what."""
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    what = " ".join(str(getattr(exc, "problem", None) or exc).split())
    if mark is None:
        return f"({what})"
    return f"at line {mark.line + 1}, column {mark.column + 1} ({what})"


def check_keys(obj: dict, valid: Iterable[str], path: Path | None, field: str) -> None:
    """An :class:`InputError` naming the first key of ``obj`` not in ``valid`` (a typo) and
    listing the valid names."""
    valid = list(valid)
    unknown = [k for k in obj if k not in valid]
    if unknown:
        where = f"{field}.{unknown[0]}" if field else str(unknown[0])
        raise InputError(f"unknown key {unknown[0]!r}; valid keys: {', '.join(valid)}", path, where)


def as_number(
    value: Any, path: Path | None, field: str, *, integer: bool = False,
    low: float | None = None, high: float | None = None, unit: str = "",
) -> float | int:
    """``value`` as a finite number (an ``int`` when ``integer``) within ``[low, high]``;
    strings, booleans and NaN are rejected with the field and the expected range named."""
    kind = "an integer" if integer else "a number"
    rng = _range(low, high, unit)
    ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    if integer and isinstance(value, float) and value.is_integer():
        value = int(value)
    if not ok or (integer and not isinstance(value, int)) or not np.isfinite(value):
        raise InputError(f"expected {kind}{rng}, got {value!r}", path, field)
    if (low is not None and value < low) or (high is not None and value > high):
        raise InputError(f"expected {kind}{rng}, got {value!r}", path, field)
    return int(value) if integer else float(value)


def _range(low: float | None, high: float | None, unit: str) -> str:
    u = f" {unit}" if unit else ""
    if low is not None and high is not None:
        return f" in [{low:g}, {high:g}]{u}"
    if low is not None:
        return f" >= {low:g}{u}"
    if high is not None:
        return f" <= {high:g}{u}"
    return f" ({unit})" if unit else ""


def require(obj: Any, key: str, path: Path, field: str) -> Any:
    """``obj[key]``, or an error naming ``field.key`` when ``obj`` is no dict or lacks it."""
    if not isinstance(obj, dict):
        raise InputError(f"expected an object, got {type(obj).__name__}", path, field or None)
    if key not in obj:
        name = f"{field}.{key}" if field else key
        raise InputError("missing required key", path, name)
    return obj[key]


def as_array(
    value: Any, shape: tuple[int | None, ...], path: Path, field: str, *, finite: bool = True
) -> np.ndarray:
    """A float64 array of the given shape (None = any length); NaN/inf rejected if ``finite``."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"expected numbers of shape {_fmt(shape)}", path, field) from None
    if arr.ndim != len(shape) or any(s is not None and s != a for s, a in zip(shape, arr.shape)):
        raise InputError(f"expected shape {_fmt(shape)}, got {arr.shape}", path, field)
    if finite and not np.all(np.isfinite(arr)):
        raise InputError("contains NaN or infinite values", path, field)
    return arr


def as_pose7(value: Any, path: Path, field: str, tol: float = 1e-3) -> np.ndarray:
    """A pose ``[x, y, z, qw, qx, qy, qz]`` whose quaternion is unit within ``tol``."""
    arr = as_array(value, (7,), path, field)
    n = float(np.linalg.norm(arr[3:]))
    if abs(n - 1.0) > tol:
        raise InputError(f"quaternion must be unit length (|q| = {n:.6f})", path, field)
    arr[3:] /= n
    return arr


def as_transform(value: Any, path: Path, field: str, tol: float = 1e-4) -> np.ndarray:
    """A rigid 4x4 transform: orthonormal rotation, last row [0, 0, 0, 1]."""
    T = as_array(value, (4, 4), path, field)
    R = T[:3, :3]
    if not np.allclose(T[3], [0, 0, 0, 1], atol=tol):
        raise InputError("last row of a 4x4 transform must be [0, 0, 0, 1]", path, field)
    if not np.allclose(R.T @ R, np.eye(3), atol=tol) or np.linalg.det(R) < 0:
        raise InputError("rotation part is not a proper rotation matrix", path, field)
    return T


def as_choice(value: Any, choices: tuple, path: Path, field: str) -> Any:
    """``value`` if it is one of ``choices``."""
    if value not in choices:
        raise InputError(f"expected one of {list(choices)}, got {value!r}", path, field)
    return value


def write_json_atomic(path: Path, data: Any) -> None:
    """Write JSON through a temporary file and an atomic rename."""
    write_text_atomic(path, json.dumps(data, indent=1))


def write_text_atomic(path: Path, text: str) -> None:
    """Write ``text`` through a temporary file (unique to this process) and an atomic rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text)
    tmp.replace(path)


def _fmt(shape: tuple[int | None, ...]) -> str:
    return "(" + ", ".join("N" if s is None else str(s) for s in shape) + ")"
