"""Faults of the machine, not of the input: a path that cannot be written, a full disk, a
file-size limit. Each exits 2 with one line naming the path and saying what to do."""

from __future__ import annotations

import errno
import os
import resource
import subprocess
import sys

from tests.bad_input.environment import unwritable
from tests.bad_input.inject import assert_clear_error, invoke


def test_an_unwritable_viz_path_exits_2_naming_it(inputs):
    viz = unwritable(inputs.root) / "overlay.png"
    res = invoke(["perceive", inputs.capture, "--demo", inputs.demo, "--viz", viz])
    assert_clear_error(res, (str(viz), "permission"))


def test_a_full_disk_exits_2_naming_the_output_and_what_to_do(inputs, monkeypatch):
    """ENOSPC from a write that carries no file name (as a full disk reports it mid-file)."""
    from PIL import Image

    def full(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(Image.Image, "save", full)
    viz = inputs.root / "overlay.png"
    res = invoke(["perceive", inputs.capture, "--demo", inputs.demo, "--viz", viz])
    assert_clear_error(res, ("--viz", str(viz), "disk is full", "free space"))


def test_a_file_size_limit_exits_2_naming_it(inputs):
    """``ulimit -f``: the write that crosses it fails with EFBIG (the CLI's Python ignores
    SIGXFSZ, so the process is not killed) and the run ends with exit 2 and one line."""
    viz = inputs.root / "overlay.png"
    limit = 64 * 1024  # bytes: below the overlay PNG of a 960x540 capture

    def cap_file_size() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path), "PYTHONDONTWRITEBYTECODE": "1"}
    proc = subprocess.run([sys.executable, "-m", "bidemosyn", "perceive", str(inputs.capture), "--demo",
                           str(inputs.demo), "--viz", str(viz)], capture_output=True, text=True, env=env,
                          preexec_fn=cap_file_size, timeout=300)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    errors = [line for line in proc.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and "--viz" in errors[0] and "ulimit -f" in errors[0], proc.stderr
