"""``bidemosyn robot check``: exactly its JSON figures, the table and a bad workcell."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from bidemosyn.cli import app


def test_check_json_prints_exactly_its_figures() -> None:
    res = CliRunner().invoke(app, ["robot", "check", "primary", "--samples", "10", "--seed", "1", "--json"])
    assert res.exit_code == 0, res.output
    data = json.loads(res.stdout.strip().splitlines()[-1])
    assert set(data) == {"ik_success", "ik_ms_median", "validate_ms_median", "plan_ms_median", "plan_success",
                         "workspace_reach"}
    assert set(data["workspace_reach"]) == {"left_own_half", "right_own_half", "either"}
    assert data["workspace_reach"]["left_own_half"] == data["workspace_reach"]["right_own_half"] == 1.0
    assert 0 <= data["plan_success"] <= 1
    assert data["ik_success"] >= 0.9
    assert 0 < data["ik_ms_median"] < 50 and 0 < data["validate_ms_median"] < 500 and 0 < data["plan_ms_median"] < 5000


def test_check_table_and_bad_workcell() -> None:
    runner = CliRunner()
    res = runner.invoke(app, ["robot", "check", "primary", "--samples", "4"])
    assert res.exit_code == 0 and "IK success" in res.stdout
    bad = runner.invoke(app, ["robot", "check", "no-such-workcell", "--json"])
    assert bad.exit_code == 2
