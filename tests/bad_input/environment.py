"""Faults of the machine for the corpus: a folder this user may not write into."""

from __future__ import annotations

import os
from pathlib import Path


def unwritable(tmp_path: Path) -> Path:
    """A folder this process cannot create files in: a read-only copy under ``tmp_path``, or,
    for root (whom file modes do not stop), ``/sys``, which refuses new files to everyone."""
    if os.geteuid() == 0:
        return Path("/sys")
    d = tmp_path / "read-only"
    d.mkdir()
    d.chmod(0o555)
    return d
