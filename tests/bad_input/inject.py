"""One defect at a time: copy the valid inputs, change one thing, run the real CLI, and
check the outcome a user sees (exit code, one clear line naming the file or field)."""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import yaml
from typer.testing import CliRunner

from bidemosyn.cli import app

runner = CliRunner()


class Case(NamedTuple):
    """A kind of bad input: ``inject`` changes one thing in a copy of the valid inputs;
    ``names`` must all appear in the message (the file, the field or the option)."""

    kind: str
    inject: Callable[["Inputs"], Any]
    names: tuple[str, ...]


class Inputs(NamedTuple):
    """A per-case copy of the valid inputs: a twin demo dir and one capture dir."""

    root: Path
    demo: Path
    capture: Path

    @property
    def demo_json(self) -> Path:
        return self.demo / "demo.json"

    @property
    def task_yaml(self) -> Path:
        return self.demo / "task.yaml"


def copy_inputs(demo: Path, capture: Path, root: Path) -> Inputs:
    """Copies of ``demo`` and ``capture`` under ``root``."""
    shutil.copytree(demo, root / "demo")
    shutil.copytree(capture, root / "capture")
    return Inputs(root, root / "demo", root / "capture")


def edit_json(path: Path, change: Callable[[Any], Any]) -> None:
    """``path``'s JSON document changed in place by ``change(doc)``."""
    doc = json.loads(path.read_text())
    change(doc)
    path.write_text(json.dumps(doc))


def edit_yaml(path: Path, change: Callable[[Any], Any]) -> None:
    """``path``'s YAML document changed in place by ``change(doc)``."""
    doc = yaml.safe_load(path.read_text())
    change(doc)
    path.write_text(yaml.safe_dump(doc, sort_keys=False))


def invoke(args: list[str]):
    """The CLI run in-process, as a user runs it."""
    return runner.invoke(app, [str(a) for a in args])


def assert_clear_error(res, names: tuple[str, ...]) -> None:
    """Exit 2, no traceback, exactly one ``error:`` line, and it names every one of ``names``."""
    out = res.output
    assert res.exit_code == 2, f"exit {res.exit_code}: {out}"
    assert "Traceback" not in out and "internal error" not in out, out
    errors = [line for line in res.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 1, res.stderr
    for name in names:
        assert name in errors[0], f"{name!r} not in: {errors[0]}"
