"""The twin CLI with the part-2 tasks and the humanoid platform."""

import json
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import yaml  # noqa: E402
from typer.testing import CliRunner  # noqa: E402

from bidemosyn.capture import load_capture  # noqa: E402
from bidemosyn.cli import app  # noqa: E402
from bidemosyn.demo import load_demo  # noqa: E402

runner = CliRunner()


def _json(result):
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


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
