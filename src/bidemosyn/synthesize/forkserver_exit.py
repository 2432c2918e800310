"""Imported by the fork server only (the last entry of its preload): its exit skips the
interpreter's teardown.

The fork server exits when the ``bidemosyn synthesize`` process does; with the pipeline,
the format writers loaded, tearing them down takes ~0.25 s, and a caller that
reads the command's output pipes waits for it (the server holds them too). It has nothing
to save: its workers are gone (they leave by ``os._exit`` themselves) and it writes no file.
"""

from __future__ import annotations

import atexit
import os
import sys


def _quick_exit() -> None:
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except Exception:  # a closed or broken pipe: nothing left to say
            pass
    os._exit(0)


atexit.register(_quick_exit)  # after the preloaded modules' handlers, so it runs before them (nothing for them to do here)
