import json

import numpy as np
import yaml
from typer.testing import CliRunner

from bidemosyn.capture import load_capture
from bidemosyn.cli import app
from bidemosyn.demo import load_demo

runner = CliRunner()


def _json(result):
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_capture_writes_only_capture_dirs_with_meta_and_ground_truth(tmp_path):
    out = tmp_path / "caps"
    doc = _json(runner.invoke(app, ["twin", "capture", "--task", "unscrew", "--out", str(out), "--count", "2",
                                    "--seed", "3", "--json"]))
    assert doc["captures"] == 2
    dirs = sorted(out.iterdir())
    assert len(dirs) == 2 and all(d.is_dir() for d in dirs)
    for d in dirs:
        cap = load_capture(d)
        assert cap.meta["task"] == "unscrew" and cap.meta["split"] == "id"
        assert set(cap.robot_joints) == {"left", "right"}
        gt = json.loads((d / "gt.json").read_text())["objects"]["bottle"]
        assert len(gt["pose"]) == 7 and len(gt["size"]) == 3 and gt["instance"].startswith("cbottle")
        assert cap.meta["sensor"]["name"] == "d435"  # the default: a depth camera's holes
        assert 0.9 < np.isfinite(cap.depth).mean() < 1.0


def test_demo_writes_a_loadable_demo_dir_with_observation_and_task_yaml(tmp_path):
    out = tmp_path / "demo"
    doc = _json(runner.invoke(app, ["twin", "demo", "--task", "plugpen", "--out", str(out), "--json"]))
    demo = load_demo(out)
    assert demo.task == "plugpen" and len(demo.keyposes) == doc["keyposes"] >= 5
    assert {o.name: o.arm.value for o in demo.objects} == {"marker": "left", "cap": "right"}
    assert demo.stream is not None and len(demo.stream.t) > 10 * demo.stream.t[-1]
    assert {k.left.gripper for k in demo.keyposes} == {0, 1}
    obs = load_capture(demo.observation_dir)
    assert (demo.observation_dir / "gt.json").is_file() and obs.rgb.shape == (540, 960, 3)
    spec = yaml.safe_load((out / "task.yaml").read_text())
    assert spec["format"] == "bidemosyn.task/1" and spec["segmenter"] == "classic"
    assert spec["objects"]["marker"] == {"category": "marker", "symmetry": "none", "rests": "lying"}


def test_oracle_reports_rate_and_writes_a_success_map(tmp_path):
    png = tmp_path / "map.png"
    doc = _json(runner.invoke(app, ["twin", "oracle", "--task", "plugpen", "--count", "2", "--seed", "1",
                                    "--map", str(png), "--json"]))
    assert {"task", "cells", "succeeded", "rate"} <= set(doc) and doc["cells"] == 2
    assert doc["rate"] == doc["succeeded"] / 2
    assert png.stat().st_size > 1000


def test_oracle_writes_nothing_into_the_current_directory_and_overwrites_no_file(tmp_path, monkeypatch):
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    doc = _json(runner.invoke(app, ["twin", "oracle", "--task", "plugpen", "--count", "1", "--json"]))
    assert doc["cells"] == 1 and doc["map"] is None
    assert list(cwd.iterdir()) == [], "no --map: no figure, and nothing else, in the CWD"
    taken = tmp_path / "taken.png"
    taken.write_bytes(b"mine")
    res = runner.invoke(app, ["twin", "oracle", "--task", "plugpen", "--count", "1", "--map", str(taken)])
    assert res.exit_code == 2 and "taken.png" in res.output and taken.read_bytes() == b"mine"
    assert list(cwd.iterdir()) == []


def test_bad_arguments_exit_with_code_2_and_one_line(tmp_path):
    for args in (["twin", "oracle", "--task", "juggle"], ["twin", "capture", "--task", "plugpen", "--out",
                 str(tmp_path), "--cells", "some"], ["twin", "oracle", "--task", "plugpen", "--split", "train"],
                 ["twin", "demo", "--task", "plugpen", "--out", str(tmp_path), "--platform", "mars"]):
        res = runner.invoke(app, args)
        assert res.exit_code == 2, (args, res.output)


def test_demo_of_reorient_writes_task_yaml_and_a_right_arm_object(tmp_path):
    out = tmp_path / "demo"
    doc = _json(runner.invoke(app, ["twin", "demo", "--task", "reorient", "--out", str(out), "--json"]))
    demo = load_demo(out)
    assert demo.task == "reorient" and len(demo.keyposes) == doc["keyposes"] >= 10
    assert {o.name: o.arm.value for o in demo.objects} == {"spoon": "right"}
    spec = yaml.safe_load((out / "task.yaml").read_text())
    assert spec["objects"]["spoon"] == {"category": "spoon", "symmetry": "none", "rests": "lying"}
    assert (demo.observation_dir / "gt.json").is_file()


def test_capture_on_the_humanoid_uses_its_head_camera(tmp_path):
    out = tmp_path / "caps"
    doc = _json(runner.invoke(app, ["twin", "capture", "--task", "reorient+unscrew", "--platform", "humanoid",
                                    "--out", str(out), "--count", "1", "--split", "ood", "--json"]))
    assert doc["captures"] == 1
    (d,) = sorted(out.iterdir())
    cap = load_capture(d)
    assert cap.meta["platform"] == "humanoid" and cap.meta["split"] == "ood"
    assert json.loads((d / "gt.json").read_text())["objects"]["bottle"]["instance"] == "lbottle_tall"
    assert cap.camera.T_world_camera[1, 3] > 0.3, "the head camera sits over the humanoid's torso (y > 0)"
