from __future__ import annotations

import json

from typer.testing import CliRunner

from bidemosyn.capture import load_capture
from bidemosyn.cli.app import app


def test_peer_aloha_capture_writes_capture_dirs(tmp_path):
    res = CliRunner().invoke(app, ["peer", "aloha", "capture", "--task", "transfer-cube", "--count", "1",
                                   "--seed", "5", "--out", str(tmp_path), "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["captures"] == 1
    cap = load_capture(tmp_path / "transfer-cube_0000")
    assert cap.meta["task"] == "transfer-cube" and (tmp_path / "transfer-cube_0000" / "gt.json").is_file()


def test_an_unknown_task_is_a_usage_error(tmp_path):
    res = CliRunner().invoke(app, ["peer", "aloha", "demo", "--task", "pouring", "--out", str(tmp_path / "d")])
    assert res.exit_code == 2 and "transfer-cube" in res.output
