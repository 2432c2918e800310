"""Small strict readers used by every loader: they name the file and field on failure."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from .errors import InputError


def read_json(path: Path) -> Any:
    """Parse a JSON file; a missing or corrupt file raises :class:`InputError` naming it."""
    if not path.is_file():
        raise InputError("file not found", path)
    try:
        return json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"not valid JSON ({exc})", path) from None


def read_yaml_document(path: Path, fmt: str) -> dict:
    """Parse a YAML config file (safe loader: never executes code) whose ``format`` is ``fmt``."""
    import yaml

    if not path.is_file():
        raise InputError("file not found", path)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise InputError(f"not valid YAML ({exc})", path) from None
    if not isinstance(data, dict):
        raise InputError("expected a mapping at the top level", path)
    if data.get("format") != fmt:
        raise InputError(f"expected '{fmt}', got {data.get('format')!r}", path, "format")
    return data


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
