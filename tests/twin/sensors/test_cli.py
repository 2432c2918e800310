"""``--sensor`` on the twin commands that render captures: the choice reaches meta.json; a bad name exits 2."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from bidemosyn.cli import app


@pytest.mark.parametrize("argv", [
    ["twin", "capture", "--task", "pouring", "--out", "OUT", "--count", "1"],
    ["twin", "demo", "--task", "pouring", "--out", "OUT"],
    ["twin", "eval", "--task", "pouring", "--trials", "1", "--baseline", "align", "--demo", "OUT"],
    ["quickstart", "--out", "OUT", "--captures", "1"],
])
def test_unknown_sensor_exits_2_naming_the_valid_ones(tmp_path, argv):
    argv = [str(tmp_path / "x") if a == "OUT" else a for a in argv]
    res = CliRunner().invoke(app, argv + ["--sensor", "lidar"])
    assert res.exit_code == 2
    assert "unknown sensor 'lidar'" in res.stderr and "d435, ideal, stereo" in res.stderr
    assert not (tmp_path / "x").exists()


def test_capture_records_the_sensor_in_meta(tmp_path):
    res = CliRunner().invoke(app, ["twin", "capture", "--task", "pouring", "--out", str(tmp_path), "--count", "1",
                                   "--seed", "4", "--sensor", "d435", "--json"])
    assert res.exit_code == 0, res.stderr
    assert json.loads(res.stdout)["sensor"] == "d435"
    meta = json.loads((tmp_path / "pouring_id_0000" / "meta.json").read_text())
    assert meta["sensor"]["name"] == "d435" and meta["sensor"]["params"]["subpixel_px"] == 0.08
    assert meta["seed"] == 4
