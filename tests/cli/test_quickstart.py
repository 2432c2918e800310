"""The README's main job, small: demo -> captures -> synthesis -> replay."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from bidemosyn.cli import app


def test_quickstart_runs_end_to_end(tmp_path):
    out = tmp_path / "qs"
    res = CliRunner().invoke(app, ["quickstart", "--out", str(out), "--captures", "3", "--replay", "2", "--workers", "1", "--json"])
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)
    assert summary["captures"] == 3 and summary["accepted"] >= 2
    assert summary["replayed"] == 2 and summary["replay_succeeded"] >= 1
    assert (out / "dataset" / "coverage.png").is_file() and (out / "summary.json").is_file()
    assert json.loads((out / "summary.json").read_text())["task"] == "pouring"
