"""The valid inputs of the bad-input corpus, built once per test run: the twin's pouring demo
and captures (``twin_pouring``) and a copy of the primary workcell's files."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from tests.bad_input.inject import Inputs, copy_inputs


@pytest.fixture
def inputs(twin_pouring, tmp_path) -> Inputs:
    """A fresh copy of the valid demo and of one valid capture, to inject one defect into."""
    demo, captures = twin_pouring
    return copy_inputs(demo, sorted(captures.iterdir())[0], tmp_path)


@pytest.fixture
def workcell_copy(tmp_path) -> Path:
    """A copy of the primary workcell's folder (workcell.yaml and its model)."""
    from bidemosyn.workcell import builtin_workcells

    dst = tmp_path / "workcell"
    shutil.copytree(builtin_workcells()["primary"].parent, dst)
    return dst / "workcell.yaml"
