"""Run ``bidemosyn`` with a SIGKILL of this very process at one chosen moment (kill tests).

    python kill_driver.py MOMENT N bidemosyn-args...

MOMENT is where the process kills itself, the N-th time it gets there:

- ``shard_rename``: just after a shard is renamed into ``shards/``, before its journal line;
- ``torn_line``: halfway through writing a journal line (half the bytes written and flushed);
- ``format_swap``: just after finalize swaps a built format into place (the parent builds
  the formats when it has no workers);
- ``report``: inside finalize, after the formats and ``dataset.json``, before ``report.json``;
- ``none``: no kill.

The moments are reached by wrapping the standard library's ``os.replace`` / ``os.rename``
and the journal's ``append`` in this process only; the product has no fault hook.
"""

from __future__ import annotations

import os
import runpy
import signal
import sys
from pathlib import Path


def _die() -> None:
    os.kill(os.getpid(), signal.SIGKILL)


def install(moment: str, n: int) -> None:
    count = [0]

    def hit() -> None:
        count[0] += 1
        if count[0] == n:
            _die()

    if moment == "shard_rename":
        real_replace = os.replace

        def replace(src, dst, *a, **k):
            real_replace(src, dst, *a, **k)
            if str(dst).endswith(".shard") and Path(dst).parent.name == "shards":
                hit()

        os.replace = replace
    elif moment == "torn_line":
        import json

        from bidemosyn.dataset import journal

        real_append = journal.Journal.append

        def append(self, record):
            if count[0] + 1 == n:
                blob = (json.dumps(record, sort_keys=True) + "\n").encode()
                self._f.write(blob[: len(blob) // 2])
                self._f.flush()
                _die()
            count[0] += 1
            real_append(self, record)

        journal.Journal.append = append
    elif moment == "format_swap":
        real_rename = os.rename

        def rename(src, dst, *a, **k):
            real_rename(src, dst, *a, **k)
            if Path(src).name.startswith(".tmp-") and Path(dst).name in ("data.zarr", "data.hdf5", "lerobot"):
                hit()

        os.rename = rename
    elif moment == "report":
        real_replace = os.replace

        def replace(src, dst, *a, **k):
            if Path(dst).name == "report.json":
                hit()
            real_replace(src, dst, *a, **k)

        os.replace = replace
    elif moment != "none":
        raise SystemExit(f"unknown moment {moment!r}")


if __name__ == "__main__":
    install(sys.argv[1], int(sys.argv[2]))
    sys.argv = ["bidemosyn", *sys.argv[3:]]
    runpy.run_module("bidemosyn", run_name="__main__")
