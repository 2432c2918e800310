import json

import pytest
from typer.testing import CliRunner

from bidemosyn.cli import app
from bidemosyn.demo import load_demo
from tests.demo_import.helpers import assert_same_keyposes
from tests.demo_import.logs import write_csv, write_rosbag2

runner = CliRunner()


def test_demo_import_from_a_bag_writes_a_demo_dir_and_one_json_document(pouring_log, tmp_path):
    pytest.importorskip("rosbags")
    p = pouring_log
    bag = write_rosbag2(tmp_path / "bag", p.t, p.names, p.q, p.grip)
    out = tmp_path / "demo"
    res = runner.invoke(app, ["demo", "import", str(bag), "--workcell", "primary", "--from", "rosbag2", "--out", str(out),
                              "--task", "pouring", "--gripper-topic", "/gripper_command", "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    demo = load_demo(out)
    assert doc["keyposes"] == len(demo.keyposes) == len(p.keyposes) and doc["gripper_switches"] == {"left": 1, "right": 1}
    assert [o.name for o in demo.objects] == ["bottle", "mug"]  # the twin task's objects stand in
    assert demo.extra["source"]["joint_topic"] == "/joint_states" and demo.extra["source"]["format"] == "rosbag2"
    assert_same_keyposes(demo.keyposes, p.keyposes)

    again = runner.invoke(app, ["demo", "import", str(bag), "--workcell", "primary", "--from", "rosbag2", "--out",
                                str(out), "--task", "pouring", "--gripper-topic", "/gripper_command"])
    assert again.exit_code == 2 and "exists and is not empty" in again.output and str(out) in again.output


def test_demo_import_errors_exit_2_with_one_line(pouring_log, tmp_path):
    p = pouring_log
    csv = write_csv(tmp_path / "log.csv", p.t[:40], p.names, p.q[:40], {a: g[:40] for a, g in p.grip.items()})
    base = ["demo", "import", str(csv), "--workcell", "primary", "--from", "csv"]
    res = runner.invoke(app, base + ["--out", str(tmp_path / "a")])
    assert res.exit_code == 2 and "give --objects" in res.output
    bad = tmp_path / "bad.csv"
    bad.write_text(csv.read_text().replace("left_j2", "left_jX"))
    res = runner.invoke(app, ["demo", "import", str(bad), "--workcell", "primary", "--from", "csv", "--objects",
                              "box:left", "--out", str(tmp_path / "b")])
    assert res.exit_code == 2 and "bad.csv" in res.output and "no joint 'left_j2'" in res.output
    assert not (tmp_path / "b").exists()
    res = runner.invoke(app, base + ["--objects", "box:left", "--out", str(tmp_path / "c"), "--rate", "5"])
    assert res.exit_code == 2 and "rate must be at least 10 Hz" in res.output
    res = runner.invoke(app, ["demo", "import", str(csv), "--workcell", "primary", "--from", "bag", "--objects",
                              "box:left", "--out", str(tmp_path / "c")])
    assert res.exit_code == 2 and "unknown log format 'bag'" in res.output
    res = runner.invoke(app, base + ["--objects", "box:left", "--out", str(tmp_path / "d"), "--joint-map",
                                     "left_j1=right_j1"])
    assert res.exit_code == 2 and "the same name" in res.output
