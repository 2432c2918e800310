"""The dataset writer: crash-safe per-episode shards, then formats on ``finalize``.

Protocol, for each capture (one call to :meth:`DatasetWriter.add`):

1. an accepted episode is checked and written to ``shards/<capture>.shard`` atomically
   (temporary name, ``os.replace``; a CRC-32 guards its content);
2. only then is its line appended to ``episodes.jsonl`` (one write, flushed, fsync'd when
   ``durable``).

The line records the shard's sha256 and the digests of its arrays
(:mod:`~bidemosyn.dataset.checksum`).

A kill at any moment therefore leaves complete shards and complete lines, at most one torn
last line and perhaps an orphan shard or temporary file. ``resume=True`` cuts the torn
line, deletes temporaries, adopts an orphan shard that is whole (its line is rebuilt from
its header), moves a shard that is missing, torn or unlike its line's sha256 to
``quarantine/`` (its line goes to ``quarantine/episodes.jsonl``; the capture is done again)
and re-offers exactly the captures without a line (:meth:`done_captures`), so the resumed
run has no duplicate and no gap. No shard is ever deleted. :attr:`DatasetWriter.recovery`
lists what was adopted or quarantined.

A resumed run must be the same run: given ``run`` (the identity of
:mod:`~bidemosyn.dataset.identity`), the writer compares it with ``dataset.json`` before it
touches the dir. A dir that holds files but no dataset, or a path that is a file, is refused.
:meth:`finalize` builds the formats from the shards in capture-name order, which makes the
output independent of worker scheduling.

The writer lives in one process (the parent of the pipeline's workers); an exclusive
``flock`` on ``<out>/.lock`` stops a second writer from opening the same directory, and a
thread lock serialises :meth:`add`.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import threading
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..readers import read_json, write_json_atomic
from ..errors import BiDemoSynError, InputError, UnknownNameError
from .build import FORMATS, build_outputs, format_paths
from .checksum import dense_digest, episode_digest
from .episode import Episode, Rejection
from .identity import RUN_KEY, check_same_run
from .journal import JOURNAL_NAME, Journal, make_record, read_journal, rewrite_journal, to_jsonable
from .manifest import DATASET_JSON
from .prepare import INVALID, WRITE_STAGE, PreparedEpisode, prepare_episode
from .report import REPORT_NAME, Report
from .shard import (QUARANTINE_DIR, SHARD_DIR, SHARD_SUFFIX, Shard, ShardError, clean_temporaries, decode_shard,
                    quarantine, shard_path, write_shard)

CACHE_BYTES = 1 << 30  # keep up to 1 GiB of written shards in memory for finalize


@dataclass(frozen=True)
class WriterConfig:
    """How a :class:`DatasetWriter` stores data.

    Attributes:
        formats: any of ``"zarr"``, ``"lerobot"``, ``"hdf5"``.
        durable: fsync ``episodes.jsonl`` after every line (a few ms of I/O wait per
            capture, no CPU), so a power loss loses no finished line. A killed *process* loses nothing
            either way (lines are flushed to the OS at once). Shards are not fsync'd: a shard
            torn by a power loss fails its checksum on resume and is redone.
    """

    formats: tuple[str, ...] = field(default=FORMATS, metadata={"help": "Formats to build: zarr, lerobot, hdf5."})
    durable: bool = field(default=True, metadata={"help": "fsync episodes.jsonl after every line."})

    def __post_init__(self) -> None:
        formats = (self.formats,) if isinstance(self.formats, str) else tuple(self.formats)
        if not formats or formats == ("",):
            raise InputError(f"give at least one format of {', '.join(FORMATS)}, got none", field="formats")
        for f in formats:
            if f not in FORMATS:
                raise UnknownNameError("dataset format", f, FORMATS)
        if len(set(formats)) != len(formats):
            raise InputError(f"formats listed twice in {list(formats)}", field="formats")
        object.__setattr__(self, "formats", formats)


class DatasetWriter:
    """Write a dataset dir capture by capture; see the module doc for the crash protocol.

    Args:
        out_dir: the dataset dir (created if needed).
        formats: formats built by :meth:`finalize` (``zarr``, ``lerobot``, ``hdf5``).
        resume: continue a dataset dir left by an earlier (possibly killed) run. Without
            it the dir must hold no dataset yet.
        meta: dataset-level metadata: ``task``, ``workcell``, ``base_poses``
            (``{"left": pose7, "right": pose7}``), ``fps`` (LeRobot frame rate), and any
            JSON-able extra; stored in ``dataset.json`` (on resume, merged over what the
            first run stored).
        durable: see :class:`WriterConfig`.
        run: the run's identity (:mod:`~bidemosyn.dataset.identity`), stored in
            ``dataset.json["run"]``; on resume it must equal the stored one (an
            :class:`InputError` names the first field that differs).

    Attributes:
        recovery: on resume, one ``{"capture", "file", "problem", "action"}`` per shard
            adopted (``action`` "adopted") or moved to ``quarantine/`` ("quarantined").
    """

    def __init__(
        self,
        out_dir: str | Path,
        formats: Iterable[str] | str = FORMATS,
        resume: bool = False,
        meta: dict[str, Any] | None = None,
        durable: bool = True,
        run: dict[str, Any] | None = None,
    ):
        self.config = WriterConfig(formats if isinstance(formats, str) else tuple(formats), durable)
        self.out_dir = Path(out_dir)
        self.meta = dict(meta or {})
        self.recovery: list[dict[str, Any]] = []
        self._t0 = time.perf_counter()
        self._mutex = threading.Lock()
        self._cache: dict[str, Shard] = {}  # shards written by this process, kept for finalize
        self._cache_bytes = 0
        _check_out_dir(self.out_dir)
        try:
            self.out_dir.mkdir(parents=True, exist_ok=True)
            self._lock_file = open(self.out_dir / ".lock", "w")
        except OSError as exc:
            raise InputError(f"cannot write the dataset dir ({exc.strerror}); choose a writable folder", self.out_dir) from None
        try:
            fcntl.flock(self._lock_file, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self._lock_file.close()
            raise InputError("another process is writing this dataset dir", self.out_dir) from None
        try:
            previous = _previous_meta(self.out_dir) if resume else {}
            if run is not None:
                check_same_run(previous.get(RUN_KEY), to_jsonable(run), self.out_dir / DATASET_JSON)
            self._records = self._open(resume)
        except BaseException:
            self.close()
            raise
        self._done = {r["capture"] for r in self._records}
        self._shape = next((r["shape"] for r in self._records if r["accepted"] and "shape" in r), None)
        self._journal = Journal(self.out_dir / JOURNAL_NAME, durable)
        self.resumed = len(self._records)  # lines kept from earlier runs
        self.meta = {**previous, **self.meta}  # on resume, keep what the first run recorded
        if run is not None:
            self.meta[RUN_KEY] = run
        self.meta.pop("formats", None)
        write_json_atomic(self.out_dir / DATASET_JSON, {"formats": list(self.config.formats), **to_jsonable(self.meta)})

    # ------------------------------------------------------------------ opening and resume
    def _open(self, resume: bool) -> list[dict[str, Any]]:
        shards = self.out_dir / SHARD_DIR
        journal = self.out_dir / JOURNAL_NAME
        has_data = (journal.exists() and journal.stat().st_size > 0 or any(shards.glob(f"*{SHARD_SUFFIX}"))
                    or (self.out_dir / REPORT_NAME).exists() or any(p.exists() for p in format_paths(self.out_dir)))
        if has_data and not resume:
            raise InputError(
                "already holds a dataset; pass --resume to continue it or choose an empty --out", self.out_dir
            )
        shards.mkdir(exist_ok=True)
        if not resume:
            journal.write_bytes(b"")
            return []
        clean_temporaries(shards)
        contents = read_journal(journal)
        kept, seen, dropped = [], set(), []
        for rec in contents.records:  # keep the first line of a capture; a bad shard goes to quarantine
            if rec["capture"] in seen:
                continue
            if rec["accepted"]:
                path = shard_path(self.out_dir, rec["capture"])
                shard, problem = _read_checked(path, rec.get("sha256"))
                if shard is None:  # missing, torn by a power loss without fsync, or replaced
                    self._quarantine(rec["capture"], path, problem)
                    dropped.append(rec)
                    continue
                self._remember(rec["capture"], shard)
            seen.add(rec["capture"])
            kept.append(rec)
        shape = next((r["shape"] for r in kept if r["accepted"] and "shape" in r), None)
        for path in sorted(shards.glob(f"*{SHARD_SUFFIX}")):  # orphans: shard renamed in place, no line yet
            capture = path.name[: -len(SHARD_SUFFIX)]
            if capture in seen:
                continue
            shard, problem = _read_checked(path, None)
            if shard is not None and shard.header.get("capture") != capture:
                shard, problem = None, f"its header names capture {shard.header.get('capture')!r}"
            if shard is not None and shape is not None and any(
                    _shape_of(shard)[k] != shape[k] for k in ("P", "J")):
                shard, problem = None, f"shape {_shape_of(shard)} unlike the dataset's {shape}"
            if shard is None:
                self._quarantine(capture, path, problem)
                continue
            rec = make_record(capture, True, None, None, shard.header.get("objects") or {}, {},
                              "recovered from its shard (no journal line)", shard.header.get("meta") or {})
            rec.update(_checksums(shard, hashlib.sha256(path.read_bytes()).hexdigest()))
            shape = shape or rec["shape"]
            self.recovery.append({"capture": capture, "file": _rel(path, self.out_dir),
                                  "problem": "no journal line", "action": "adopted"})
            self._remember(capture, shard)
            seen.add(capture)
            kept.append(rec)
        if dropped:
            _append_lines(self.out_dir / QUARANTINE_DIR / JOURNAL_NAME, dropped)
        adopted = any(r["action"] == "adopted" for r in self.recovery)
        if adopted or len(kept) != len(contents.records) or (
                journal.exists() and contents.valid_bytes != journal.stat().st_size):
            rewrite_journal(journal, kept)
        return kept

    def _quarantine(self, capture: str, path: Path, problem: str) -> None:
        moved = quarantine(path, self.out_dir) if path.exists() else None
        self.recovery.append({"capture": capture, "file": _rel(path, self.out_dir), "problem": problem,
                              "action": "quarantined" if moved else "missing",
                              **({"quarantine": _rel(moved, self.out_dir)} if moved else {})})

    def done_captures(self) -> set[str]:
        """Capture names that already have their line (skip them when resuming)."""
        with self._mutex:
            return set(self._done)

    # ------------------------------------------------------------------ adding
    def add(self, item: Episode | PreparedEpisode | Rejection) -> dict[str, Any]:
        """Store one capture's outcome and return its ``episodes.jsonl`` line.

        ``item`` is an :class:`Episode`, a :class:`PreparedEpisode` (from
        :func:`prepare_episode` in a worker) or a rejection: any object with ``capture``,
        ``stage``, ``reason`` (optionally ``detail``, ``objects``, ``timing_ms``, ``meta``).
        An episode that cannot be stored (NaN, missing joints, a point or joint count unlike
        the dataset's) becomes a rejection at stage ``"write"``, reason
        ``"invalid_episode"``; it never raises. Adding a capture twice raises
        :class:`BiDemoSynError`.
        """
        with self._mutex:
            if self._journal.closed:
                raise BiDemoSynError(f"the writer of {self.out_dir} is closed (finalize or close was called)")
            capture = getattr(item, "capture", None)
            if capture in self._done:
                raise BiDemoSynError(
                    f"capture {capture!r} is already in {self.out_dir / JOURNAL_NAME}; "
                    "skip the names in done_captures()"
                )
            if isinstance(item, Episode):
                item = prepare_episode(item)
            if isinstance(item, PreparedEpisode):
                item = self._check_shape(item)
            if isinstance(item, PreparedEpisode):
                t0 = time.perf_counter()
                path = shard_path(self.out_dir, item.capture)
                try:
                    sha256 = write_shard(path, item.shard)
                except OSError as exc:
                    raise _write_error(exc, path) from None
                if self._shape is None:
                    self._shape = item.shape
                self._remember(item.capture, item.shard)
                timing = {**item.timing_ms, WRITE_STAGE: _ms(t0)}
                record = make_record(item.capture, True, None, None, item.objects, timing, "", item.meta)
                record.update(_checksums(item.shard, sha256, item.shape))
            else:
                record = make_record(
                    str(capture),
                    False,
                    str(item.stage),
                    str(item.reason),
                    getattr(item, "objects", None) or {},
                    getattr(item, "timing_ms", None) or {},
                    getattr(item, "detail", ""),
                    getattr(item, "meta", None) or {},
                )
            try:
                self._journal.append(record)
            except OSError as exc:
                raise _write_error(exc, self._journal.path) from None
            self._records.append(record)
            self._done.add(record["capture"])
            return record

    def _remember(self, capture: str, shard: Shard) -> None:
        if self._cache_bytes < CACHE_BYTES:
            self._cache[capture] = shard
            self._cache_bytes += sum(a.nbytes for a in shard.arrays)

    def _check_shape(self, item: PreparedEpisode) -> PreparedEpisode | Rejection:
        """The dataset's arrays need one point count and one joint count."""
        if self._shape is not None:
            for key, what in (("P", "points"), ("J", "joints per arm")):
                if item.shape[key] != self._shape[key]:
                    detail = f"{key}: {item.shape[key]} {what}, the dataset has {self._shape[key]}"
                    return Rejection(item.capture, WRITE_STAGE, INVALID, detail, item.objects, item.timing_ms, item.meta)
        return item

    # ------------------------------------------------------------------ finishing
    def finalize(self, report_extra: dict[str, Any] | None = None, executor: Any = None) -> Report:
        """Build the formats, ``report.json`` and the figures; then close the writer.

        ``report_extra`` adds keys to ``report.json``; a ``wall_s`` there replaces the
        writer's own (time since it was opened). ``executor`` (``submit(fn, *args)``, e.g.
        idle worker processes) runs the builders instead of this process's threads.
        """
        with self._mutex:
            self._journal.close()
            records = read_journal(self.out_dir / JOURNAL_NAME).records
            wall = time.perf_counter() - self._t0
            if self.recovery:
                report_extra = {**(report_extra or {}), "recovered": list(self.recovery)}
            try:
                report = build_outputs(
                    self.out_dir, records, self.config.formats, self.meta, wall, report_extra, cache=self._cache,
                    executor=executor,
                )
            except OSError as exc:
                raise _write_error(exc, Path(exc.filename) if exc.filename else self.out_dir) from None
        self.close()
        return report

    def close(self) -> None:
        """Release the directory (without building formats); safe to call twice."""
        journal = getattr(self, "_journal", None)
        if journal is not None:
            journal.close()
        if not self._lock_file.closed:
            fcntl.flock(self._lock_file, fcntl.LOCK_UN)
            self._lock_file.close()

    def __enter__(self) -> "DatasetWriter":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __len__(self) -> int:
        return len(self._records)


def _ms(t0: float) -> float:
    return (time.perf_counter() - t0) * 1e3


def _check_out_dir(out_dir: Path) -> None:
    """Refuse a path that is a file, and a folder that holds files but no dataset (the writer
    would overwrite them)."""
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError("is a file, not a folder; give a new or empty folder for the dataset", out_dir)
    if not out_dir.is_dir():
        return
    try:
        entries = sorted(p.name for p in out_dir.iterdir() if p.name != ".lock")
    except OSError as exc:
        raise InputError(f"cannot read the folder ({exc.strerror})", out_dir) from None
    if entries and DATASET_JSON not in entries and JOURNAL_NAME not in entries and not _locked(out_dir / ".lock"):
        shown = ", ".join(entries[:5]) + (", ..." if len(entries) > 5 else "")
        raise InputError(
            f"holds files that are not a dataset ({shown}); a dataset is written only to a new or empty "
            "folder (or resumed in a dataset dir): choose another folder", out_dir)


def _write_error(exc: OSError, path: Path) -> InputError:
    """An :class:`InputError` for a write the system refused (a full disk, a file-size limit,
    a folder made read-only): the path, the system's reason and what to do."""
    return InputError(f"cannot write ({exc.strerror or exc}); free space or fix the folder's permissions, "
                      "then run the same command with --resume (nothing written so far is lost)", path)


def _locked(lock: Path) -> bool:
    """True if another process holds ``lock`` (a writer that is just creating its dataset)."""
    try:
        with open(lock) as f:
            fcntl.flock(f, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except FileNotFoundError:
        return False
    except OSError:
        return True
    return False


def _previous_meta(out_dir: Path) -> dict[str, Any]:
    """The ``dataset.json`` of an earlier run ({} when there is none)."""
    path = out_dir / DATASET_JSON
    if not path.exists():
        return {}
    previous = read_json(path)
    if not isinstance(previous, dict):
        raise InputError("expected a JSON object (the dataset's metadata)", path)
    return previous


def _read_checked(path: Path, sha256: str | None) -> tuple[Shard | None, str]:
    """(the shard, "") or (None, what is wrong): missing, unreadable, or unlike ``sha256``."""
    try:
        blob = path.read_bytes()
    except FileNotFoundError:
        return None, "missing"
    except OSError as exc:
        return None, f"unreadable ({exc.strerror})"
    if sha256 is not None and hashlib.sha256(blob).hexdigest() != sha256:
        return None, "sha256 unlike the one its journal line records"
    try:
        return decode_shard(blob, str(path)), ""
    except ShardError as exc:
        return None, str(exc).split(": ", 1)[-1]


def _shape_of(shard: Shard) -> dict[str, int]:
    a = shard.arrays
    return {"K": int(a.state.shape[0]), "P": int(a.point_cloud.shape[0]), "J": int(a.joints.shape[2]),
            "T": int(a.dense_joints.shape[0])}


def _checksums(shard: Shard, sha256: str, shape: dict[str, int] | None = None) -> dict[str, Any]:
    """The journal fields that pin an accepted line to its shard: shape, the file's sha256,
    the episode and dense digests."""
    return {"shape": shape or _shape_of(shard), "sha256": sha256, "digest": episode_digest(shard.arrays),
            "dense_digest": dense_digest(shard.arrays)}


def _rel(path: Path, root: Path) -> str:
    return path.relative_to(root).as_posix()


def _append_lines(path: Path, records: list[dict[str, Any]]) -> None:
    """Append ``records`` to the JSON-lines file ``path`` (made if needed), fsync'd."""
    path.parent.mkdir(exist_ok=True)
    with open(path, "ab") as f:
        f.write(b"".join((json.dumps(r, sort_keys=True) + "\n").encode() for r in records))
        f.flush()
        os.fsync(f.fileno())
