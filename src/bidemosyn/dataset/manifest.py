"""The recorded files of each format: ``dataset.json["files"]``, written by finalize.

``{format: {relpath: {"sha256": hex, "bytes": int}}}``, relpaths from the dataset dir with
forward slashes (``zarr/data.zarr/data/state/0.0``, ``hdf5/data.hdf5``,
``lerobot/data/chunk-000/file-000.parquet``). :func:`file_problems` checks a built format's
files against it: present, of the recorded size (and, with ``sha256=True``, content), and no
file that was not recorded. :func:`open_dataset <bidemosyn.dataset.reader.open_dataset>`
runs the size check and refuses a damaged format with :class:`DamagedFormatError`;
``bidemosyn dataset verify`` runs the full one.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

from ..errors import InputError
from ..readers import read_json, write_json_atomic
from .checksum import file_sha256

DATASET_JSON = "dataset.json"
FILES_KEY = "files"
FORMAT_RELPATHS = {"zarr": "zarr/data.zarr", "lerobot": "lerobot", "hdf5": "hdf5/data.hdf5"}


class Problem(NamedTuple):
    """One thing wrong with a dataset: the file (relative to the dataset dir) and what."""

    file: str
    problem: str


class DamagedFormatError(InputError):
    """A built format whose files differ from those recorded in ``dataset.json``."""

    def __init__(self, fmt: str, directory: Path, problems: list[Problem]):
        self.problems = problems
        shown = "; ".join(f"{p.file}: {p.problem}" for p in problems[:5])
        more = f" (and {len(problems) - 5} more)" if len(problems) > 5 else ""
        super().__init__(
            f"the {fmt} format is damaged: {shown}{more}. `bidemosyn dataset verify` lists every file; "
            f"`bidemosyn dataset build --formats {fmt}` rebuilds it from the shards",
            directory,
        )


def recorded_files(directory: Path) -> dict[str, dict[str, dict[str, Any]]] | None:
    """``dataset.json["files"]`` of the dataset dir, or None when it records none (no
    ``dataset.json``, or a dataset finalized before files were recorded). An unreadable
    ``dataset.json`` raises :class:`InputError` naming it."""
    path = Path(directory) / DATASET_JSON
    if not path.exists():
        return None
    doc = read_json(path)
    files = doc.get(FILES_KEY) if isinstance(doc, dict) else None
    if files is not None and not isinstance(files, dict):
        raise InputError("expected an object {format: {file: {sha256, bytes}}}", path, FILES_KEY)
    return files


def record_files(directory: Path, files: dict[str, dict[str, dict[str, Any]]]) -> None:
    """Store the files of the formats just built in ``dataset.json`` (atomically), keeping
    the records of other formats that are still there."""
    path = Path(directory) / DATASET_JSON
    doc = read_json(path) if path.exists() else {}
    old = doc.get(FILES_KEY) if isinstance(doc.get(FILES_KEY), dict) else {}
    kept = {f: v for f, v in old.items()
            if f in FORMAT_RELPATHS and f not in files and (Path(directory) / FORMAT_RELPATHS[f]).exists()}
    doc[FILES_KEY] = dict(sorted({**kept, **files}.items()))
    write_json_atomic(path, doc)


def file_problems(directory: Path, fmt: str, recorded: dict[str, dict[str, Any]], sha256: bool = False) -> list[Problem]:
    """What differs between format ``fmt``'s files on disk and ``recorded``: a missing file,
    another size, another sha256 (only with ``sha256``), a file not recorded."""
    root = Path(directory)
    problems = []
    for rel, want in sorted(recorded.items()):
        p = root / rel
        if not p.is_file():
            problems.append(Problem(rel, "missing"))
            continue
        size = p.stat().st_size
        if size != want.get("bytes"):
            problems.append(Problem(rel, f"{size} bytes, {want.get('bytes')} recorded (truncated or rewritten)"))
        elif sha256 and file_sha256(p).sha256 != want.get("sha256"):
            problems.append(Problem(rel, "sha256 unlike the recorded one (content changed)"))
    base = root / FORMAT_RELPATHS[fmt]
    on_disk = [base] if base.is_file() else sorted(q for q in base.rglob("*") if q.is_file())
    for q in on_disk:
        rel = q.relative_to(root).as_posix()
        if rel not in recorded:
            problems.append(Problem(rel, "not among the format's recorded files"))
    return problems


def dataset_dir_of(path: Path, fmt: str) -> Path:
    """The dataset dir that holds format ``fmt`` at ``path`` (``.../zarr/data.zarr`` -> ``...``)."""
    depth = len(Path(FORMAT_RELPATHS[fmt]).parts)
    return Path(path).parents[depth - 1] if depth else Path(path)


def check_format(path: Path, fmt: str) -> None:
    """Raise :class:`DamagedFormatError` if the format at ``path`` differs (missing file,
    size, an unrecorded file) from what its dataset's ``dataset.json`` records; nothing to
    check when no record exists."""
    directory = dataset_dir_of(path, fmt)
    if (directory / FORMAT_RELPATHS[fmt]).resolve() != Path(path).resolve():
        return  # not inside a dataset dir: nothing recorded for it
    files = recorded_files(directory)
    if not files or fmt not in files:
        return
    problems = file_problems(directory, fmt, files[fmt])
    if problems:
        raise DamagedFormatError(fmt, directory, problems)
