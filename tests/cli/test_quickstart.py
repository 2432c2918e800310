"""The README's main job, small: demo -> captures -> synthesis -> replay."""

from __future__ import annotations

import json
from pathlib import Path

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


def test_quickstart_refuses_a_folder_that_holds_files(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    res = CliRunner().invoke(app, ["quickstart", "--out", str(out), "--captures", "1", "--replay", "0"])
    assert res.exit_code == 2, res.output
    assert "--out" in res.output and "mine" in res.output
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"] and (out / "notes.txt").read_text() == "keep me"


def test_without_out_each_run_takes_the_next_free_folder(tmp_path, monkeypatch):
    from bidemosyn.cli.quickstart import output_dir

    monkeypatch.chdir(tmp_path)
    assert output_dir(None) == Path("runs/quickstart")
    Path("runs/quickstart").mkdir(parents=True)
    assert output_dir(None) == Path("runs/quickstart"), "an empty folder is free"
    (Path("runs/quickstart") / "summary.json").write_text("{}")
    Path("runs/quickstart-2").mkdir()
    (Path("runs/quickstart-2") / "x").write_text("")
    assert output_dir(None) == Path("runs/quickstart-3")
    assert output_dir(tmp_path / "new") == tmp_path / "new"
