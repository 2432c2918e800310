"""``bidemosyn twin eval``: argument checks."""

from __future__ import annotations
import json


def test_eval_cli_needs_a_checkpoint_or_baseline():
    from typer.testing import CliRunner

    from bidemosyn.cli import app

    res = CliRunner().invoke(app, ["twin", "eval", "--task", "pouring", "--trials", "1", "--json"])
    assert res.exit_code == 2 and "--checkpoint" in res.stderr
    _ = json
