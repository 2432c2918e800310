"""The identity of a run: what a dataset's episodes depend on, recorded in ``dataset.json``.

``dataset.json["run"]`` holds the seed demos' content digests, the workcell (its file's
sha256), the task, and every setting that shapes an episode (``points``, ``align``,
``lambda``, ``seed``, ``segmenter``) plus the formats. A resumed run must have the same
identity: :func:`check_same_run` refuses any difference with an :class:`InputError` naming
the field, before the dataset dir is touched, so episodes of two runs never mix.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

from ..errors import InputError
from .checksum import file_sha256

RUN_KEY = "run"
_IGNORED = {"path"}  # where a demo lies may change between runs; its content may not


def dir_sha256(path: Path) -> str:
    """sha256 (hex) over every file under ``path``: relative names and contents, sorted by name."""
    h = hashlib.sha256()
    root = Path(path)
    for p in sorted(q for q in root.rglob("*") if q.is_file()):
        h.update(p.relative_to(root).as_posix().encode() + b"\0")
        h.update(file_sha256(p).sha256.encode())
    return h.hexdigest()


def content_sha256(path: Path) -> str | None:
    """sha256 of a file, or of a folder's files (:func:`dir_sha256`); None if ``path`` is neither."""
    p = Path(path)
    if p.is_file():
        return file_sha256(p).sha256
    if p.is_dir():
        return dir_sha256(p)
    return None


def check_same_run(stored: Any, current: dict[str, Any], where: Path) -> None:
    """Raise :class:`InputError` (file ``where``, field ``run.<key>``) where the ``current``
    run identity differs from the ``stored`` one. A key missing from ``stored`` (a dataset
    written before it was recorded) is not compared."""
    if not isinstance(stored, dict):
        return
    for key, value in current.items():
        if key not in stored:
            continue
        mine, theirs = _comparable(value), _comparable(stored[key])
        if mine != theirs:
            raise InputError(
                f"this run has {key} = {_show(value)}, the dataset was written with {_show(stored[key])}; "
                "--resume only continues the same run (same demos, workcell, task and settings): "
                "give those, or write to a new --out",
                where,
                f"{RUN_KEY}.{key}",
            )


def _comparable(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _comparable(v) for k, v in value.items() if k not in _IGNORED}
    if isinstance(value, (list, tuple)):
        return [_comparable(v) for v in value]
    return value


def _show(value: Any) -> str:
    if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        return "[" + ", ".join(f"{v.get('path', '?')} (sha256 {str(v.get('sha256'))[:12]})" for v in value) + "]"
    return repr(value)
