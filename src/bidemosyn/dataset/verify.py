"""``bidemosyn dataset verify``: check every stored byte of a dataset dir against its records.

Checks, each failure a :class:`~bidemosyn.dataset.manifest.Problem` naming the file:

- ``episodes.jsonl`` reads whole (no torn or corrupt line, no capture twice);
- every accepted line's shard exists, has the sha256 the line records, decodes (its CRC-32
  holds) and gives the line's episode and dense digests; no shard or temporary file lies in
  ``shards/`` without a line;
- every built format's files match ``dataset.json["files"]`` (present, size, sha256, no
  unrecorded file), and every format asked for in ``dataset.json["formats"]`` is built;
- each format read back holds the accepted captures, in capture-name order, and each of its
  episodes has the digests of its journal line (so a zeroed chunk or a changed value is
  caught even where the bytes were recorded after the damage);
- ``report.json`` exists and counts what ``episodes.jsonl`` holds (finalize completed).
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any, NamedTuple

from ..errors import InputError
from ..readers import read_json
from .checksum import dense_digest, episode_digest
from .journal import JOURNAL_NAME, read_journal
from .manifest import DATASET_JSON, FORMAT_RELPATHS, Problem, file_problems
from .reader import READERS
from .report import REPORT_NAME
from .shard import SHARD_DIR, SHARD_SUFFIX, ShardError, decode_shard

DENSE_FORMATS = ("zarr", "hdf5")  # the formats that store the dense trajectory


class Verification(NamedTuple):
    """What :func:`verify_dataset` found.

    Attributes:
        ok: nothing is wrong.
        problems: every problem found, one per damaged file (or per disagreement).
        captures: lines in ``episodes.jsonl``.
        accepted: accepted lines.
        formats: ``{format: episodes read back}`` for every built format.
        files: files whose bytes were checked (shards and format files).
    """

    ok: bool
    problems: list[Problem]
    captures: int
    accepted: int
    formats: dict[str, int]
    files: int

    def to_json(self) -> dict[str, Any]:
        return {"ok": self.ok, "captures": self.captures, "accepted": self.accepted, "formats": self.formats,
                "files_checked": self.files, "problems": [p._asdict() for p in self.problems]}


def verify_dataset(directory: str | Path) -> Verification:
    """Check the dataset dir ``directory`` (see the module doc); raises :class:`InputError`
    only when it is not a dataset dir at all."""
    root = Path(directory)
    journal = root / JOURNAL_NAME
    if not journal.is_file():
        raise InputError(f"not a dataset dir (no {JOURNAL_NAME})", root)
    problems: list[Problem] = []
    records = _journal(journal, problems)
    accepted = {r["capture"]: r for r in records if r["accepted"]}
    doc = _dataset_json(root, problems)
    files_checked = _check_shards(root, accepted, problems)
    recorded = doc.get("files") if isinstance(doc.get("files"), dict) else {}
    counts: dict[str, int] = {}
    for fmt, rel in FORMAT_RELPATHS.items():
        built = (root / rel).exists()
        if fmt in recorded:
            found = file_problems(root, fmt, recorded[fmt], sha256=True)
            problems += found
            files_checked += len(recorded[fmt])
        elif built:
            problems.append(Problem(rel, "no checksums recorded in dataset.json (run `bidemosyn dataset build`)"))
        if built:
            counts[fmt] = _check_episodes(root, fmt, accepted, problems)
        elif fmt in recorded:
            pass  # every recorded file was reported missing above
        elif accepted and fmt in (doc.get("formats") or []):
            problems.append(Problem(rel, "not built, though dataset.json lists it (finalize did not complete)"))
    _check_report(root, records, problems)
    return Verification(not problems, problems, len(records), len(accepted), counts, files_checked)


def _journal(path: Path, problems: list[Problem]) -> list[dict[str, Any]]:
    try:
        contents = read_journal(path)
    except InputError as exc:
        problems.append(Problem(JOURNAL_NAME, str(exc).split(": ", 1)[-1]))
        return []
    if contents.valid_bytes != path.stat().st_size:
        problems.append(Problem(JOURNAL_NAME, "torn last line (a killed run: `--resume` or `dataset build` repairs it)"))
    seen: set[str] = set()
    for rec in contents.records:
        if rec["capture"] in seen:
            problems.append(Problem(JOURNAL_NAME, f"capture {rec['capture']!r} has two lines"))
        seen.add(rec["capture"])
    return contents.records


def _dataset_json(root: Path, problems: list[Problem]) -> dict[str, Any]:
    try:
        doc = read_json(root / DATASET_JSON)
    except InputError as exc:
        problems.append(Problem(DATASET_JSON, str(exc).split(": ", 1)[-1]))
        return {}
    if not isinstance(doc, dict):
        problems.append(Problem(DATASET_JSON, "expected a JSON object"))
        return {}
    return doc


def _check_shards(root: Path, accepted: dict[str, dict[str, Any]], problems: list[Problem]) -> int:
    """Each accepted line's shard against the line; stray files in ``shards/``."""
    n = 0
    for capture, rec in sorted(accepted.items()):
        rel = f"{SHARD_DIR}/{capture}{SHARD_SUFFIX}"
        try:
            blob = (root / rel).read_bytes()
        except FileNotFoundError:
            problems.append(Problem(rel, "missing (its journal line says accepted)"))
            continue
        except OSError as exc:
            problems.append(Problem(rel, f"unreadable ({exc.strerror})"))
            continue
        n += 1
        if rec.get("sha256") is not None and hashlib.sha256(blob).hexdigest() != rec["sha256"]:
            problems.append(Problem(rel, "sha256 unlike the one its journal line records"))
            continue
        try:
            shard = decode_shard(blob, rel)
        except ShardError as exc:
            problems.append(Problem(rel, str(exc).split(": ", 1)[-1]))
            continue
        for key, digest in (("digest", episode_digest), ("dense_digest", dense_digest)):
            if rec.get(key) is not None and digest(shard.arrays) != rec[key]:
                problems.append(Problem(rel, f"arrays unlike the {key} of its journal line"))
    shards = root / SHARD_DIR
    for p in sorted(shards.iterdir()) if shards.is_dir() else ():
        name = p.name[: -len(SHARD_SUFFIX)] if p.name.endswith(SHARD_SUFFIX) else None
        if name not in accepted:
            problems.append(Problem(f"{SHARD_DIR}/{p.name}", "no accepted journal line for this file "
                                    "(a killed run: `--resume` or `dataset build` adopts or quarantines it)"))
    return n


def _check_episodes(root: Path, fmt: str, accepted: dict[str, dict[str, Any]], problems: list[Problem]) -> int:
    """Read format ``fmt`` back; compare its captures and each episode's digests with the
    journal. Returns the episodes it holds (0 if unreadable)."""
    rel = FORMAT_RELPATHS[fmt]
    try:
        with READERS[fmt](root / rel) as ds:
            captures = list(ds.captures)
            if captures != sorted(accepted):
                problems.append(Problem(rel, f"holds {len(captures)} episodes, episodes.jsonl lists "
                                        f"{len(accepted)} accepted captures ({_first_difference(captures, sorted(accepted))})"))
            for i, capture in enumerate(captures):
                rec = accepted.get(capture)
                if rec is None:
                    continue
                ep = ds.episode(i)
                if rec.get("digest") is not None and episode_digest(ep) != rec["digest"]:
                    problems.append(Problem(rel, f"episode {i} ({capture}): arrays unlike its journal line's digest"))
                if fmt in DENSE_FORMATS and rec.get("dense_digest") is not None and dense_digest(ep) != rec["dense_digest"]:
                    problems.append(Problem(rel, f"episode {i} ({capture}): dense trajectory unlike its journal line's digest"))
            return len(captures)
    except Exception as exc:  # noqa: BLE001 - the libraries raise many types for a damaged file
        problems.append(Problem(rel, f"does not read back ({type(exc).__name__}: {exc})"))
        return 0


def _first_difference(have: list[str], want: list[str]) -> str:
    extra, missing = sorted(set(have) - set(want)), sorted(set(want) - set(have))
    if missing:
        return f"missing {missing[0]}" + (f" and {len(missing) - 1} more" if len(missing) > 1 else "")
    if extra:
        return f"{extra[0]} is not an accepted capture"
    return "another order"


def _check_report(root: Path, records: list[dict[str, Any]], problems: list[Problem]) -> None:
    try:
        report = read_json(root / REPORT_NAME)
    except InputError as exc:
        problems.append(Problem(REPORT_NAME, str(exc).split(": ", 1)[-1] + " (finalize did not complete)"))
        return
    acc = sum(1 for r in records if r["accepted"])
    if not isinstance(report, dict) or report.get("captures") != len(records) or report.get("accepted") != acc:
        got = (report.get("captures"), report.get("accepted")) if isinstance(report, dict) else None
        problems.append(Problem(REPORT_NAME, f"counts {got} unlike episodes.jsonl's ({len(records)}, {acc}) "
                                "(finalize did not complete: `--resume` or `dataset build`)"))
