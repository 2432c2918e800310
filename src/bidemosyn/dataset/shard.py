"""Per-episode shard files: the unit of atomic writing.

A shard ``shards/<capture>.shard`` holds the :class:`~bidemosyn.dataset.episode.EpisodeArrays`
of one episode plus a JSON header (capture, task, objects, meta, dense_dt). Layout::

    b"BDSHARD1" | uint64 little-endian header length | header JSON | raw C-order arrays

The header lists each array's dtype, shape and byte offset, the data size and a CRC-32 of
the data, so a truncated or garbled file is detected (resume re-checks every shard); the
sha256 of the whole file is recorded in its ``episodes.jsonl`` line. A bad shard is moved to
``quarantine/`` (:func:`quarantine`), never deleted. A shard
is written to a hidden temporary name in one ``write`` and renamed into place with
``os.replace``: a reader never sees a partial shard. Format builders read only shards (or the writer's copy of them).
"""

from __future__ import annotations

import hashlib
import json
import os
import struct
import zlib
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ..errors import InputError
from .episode import EpisodeArrays

SHARD_DIR = "shards"
QUARANTINE_DIR = "quarantine"
SHARD_SUFFIX = ".shard"
TMP_PREFIX = ".tmp-"
_MAGIC = b"BDSHARD1"
_LEN = struct.Struct("<Q")


class Shard(NamedTuple):
    """A shard: its arrays and its JSON header."""

    arrays: EpisodeArrays
    header: dict[str, Any]


def shard_path(out_dir: Path, capture: str) -> Path:
    return out_dir / SHARD_DIR / f"{capture}{SHARD_SUFFIX}"


def encode_shard(shard: Shard) -> bytes:
    """The bytes of a shard file."""
    parts, layout, offset = [], {}, 0
    for name, arr in shard.arrays._asdict().items():
        arr = np.ascontiguousarray(arr)
        layout[name] = {"dtype": arr.dtype.str, "shape": list(arr.shape), "offset": offset}
        parts.append(arr.tobytes())
        offset += arr.nbytes
    crc = 0
    for part in parts:
        crc = zlib.crc32(part, crc)
    head = json.dumps(
        {"header": shard.header, "arrays": layout, "data_bytes": offset, "crc32": crc}, sort_keys=True
    ).encode()
    return b"".join([_MAGIC, _LEN.pack(len(head)), head, *parts])


class ShardError(InputError, ValueError):
    """A shard file is truncated or foreign. A ``ValueError`` too: what :func:`read_shard`
    raised before, which the writer's resume catches."""


def decode_shard(blob: bytes, where: str = "shard") -> Shard:
    """Parse shard bytes; raises :class:`ShardError` naming ``where`` if truncated or foreign."""
    try:
        if blob[:8] != _MAGIC:
            raise ValueError("bad magic")
        (n,) = _LEN.unpack_from(blob, 8)
        meta = json.loads(blob[16 : 16 + n])
        base = 16 + n
        if len(blob) != base + meta["data_bytes"]:
            raise ValueError(f"{len(blob)} bytes, expected {base + meta['data_bytes']}")
        if zlib.crc32(memoryview(blob)[base:]) != meta["crc32"]:
            raise ValueError("checksum mismatch")
        arrays = {}
        for name in EpisodeArrays._fields:
            a = meta["arrays"][name]
            count = int(np.prod(a["shape"], dtype=np.int64))
            arrays[name] = np.frombuffer(blob, a["dtype"], count, base + a["offset"]).reshape(a["shape"])
    except (ValueError, KeyError, TypeError, struct.error) as exc:
        raise ShardError(f"unreadable shard ({exc})", where) from None
    return Shard(EpisodeArrays(**arrays), meta["header"])


def write_shard(path: Path, shard: Shard, durable: bool = False) -> str:
    """Write one shard atomically (temp file, fsync if ``durable``, ``os.replace``); returns
    the sha256 (hex) of the file's bytes.

    The writer does not fsync shards: their checksum catches a shard torn by a power loss.
    """
    tmp = path.with_name(f"{TMP_PREFIX}{os.getpid()}-{path.name}")
    blob = encode_shard(shard)
    try:
        with open(tmp, "wb") as f:
            f.write(blob)
            f.flush()
            if durable:
                os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return hashlib.sha256(blob).hexdigest()


def read_shard(path: Path) -> Shard:
    """Read one shard; a truncated or foreign file raises :class:`ShardError` naming it."""
    try:
        blob = path.read_bytes()
    except OSError as exc:
        raise ShardError(f"unreadable shard ({exc})", path) from None
    return decode_shard(blob, str(path))


def quarantine(path: Path, out_dir: Path) -> Path:
    """Move the file ``path`` into ``<out_dir>/quarantine/`` under its own name (``.1``,
    ``.2``... appended when that name is taken); returns where it now lies. Nothing is deleted."""
    qdir = out_dir / QUARANTINE_DIR
    qdir.mkdir(exist_ok=True)
    dest, n = qdir / path.name, 0
    while dest.exists():
        n += 1
        dest = qdir / f"{path.name}.{n}"
    os.replace(path, dest)
    return dest


def clean_temporaries(shard_dir: Path) -> int:
    """Delete leftover temporary shard files of killed runs; returns how many."""
    n = 0
    for tmp in shard_dir.glob(f"{TMP_PREFIX}*"):
        tmp.unlink(missing_ok=True)
        n += 1
    return n
