"""task.yaml, workcell.yaml and the demo.json JSON Schema."""

from __future__ import annotations

import json
from importlib.resources import files

import jsonschema
import pytest

from bidemosyn.demo import save_demo
from bidemosyn.errors import InputError, UnknownNameError
from bidemosyn.taskspec import load_task_spec
from bidemosyn.workcell import load_workcell
from factories import DemoBuilder


def test_saved_demo_matches_the_published_schema(tmp_path):
    schema = json.loads((files("bidemosyn") / "schemas" / "demo.schema.json").read_text())
    d = save_demo(DemoBuilder([("box", "left")]).grip("left", 1).build(), tmp_path / "d")
    doc = json.loads((d / "demo.json").read_text())
    jsonschema.validate(doc, schema)
    doc["keyposes"][0]["left"]["gripper"] = 2
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(doc, schema)


def test_task_spec_errors_name_the_field(tmp_path):
    p = tmp_path / "task.yaml"
    p.write_text("format: bidemosyn.task/1\ntask: t\nobjects:\n  bottle: {category: bottle, symmetry: round}\n")
    with pytest.raises(InputError, match=r"objects.bottle.*symmetry must be one of \['none', 'axial'\]"):
        load_task_spec(p)
    p.write_text("format: bidemosyn.task/1\ntask: t\nblocks:\n  - {index: 0, label: maybe}\n")
    with pytest.raises(InputError, match=r"blocks\[0\].*label must be one of"):
        load_task_spec(p)
    p.write_text("format: bidemosyn.task/1\ntask: t\nobjects:\n  mug: {category: mug, rests: upright}\n")
    assert load_task_spec(p).objects["mug"].rests == "upright"


WORKCELL = """format: bidemosyn.workcell/1
name: mine
model: robot.xml
arms:
  left: {joints: [a, b], tcp_site: lt, gripper_actuator: lg, base_body: lb, home: [0, 0]}
  right: {joints: [c, d], tcp_site: rt, gripper_actuator: rg, base_body: rb, home: [0, 0]}
camera: {name: cam}
table: {center: [0, 0, 0], size: [1.1, 0.7]}
workspace: {center: [0, 0], size: [0.675, 0.615]}
"""


def test_user_workcell_file(tmp_path):
    (tmp_path / "robot.xml").write_text("<mujoco/>")
    p = tmp_path / "workcell.yaml"
    p.write_text(WORKCELL)
    wc = load_workcell(p)
    assert wc.name == "mine" and wc.arms["left"].joints == ("a", "b") and wc.model_path == (tmp_path / "robot.xml").resolve()
    assert wc.workspace.contains([[0.3, 0.3], [0.4, 0.0]]).tolist() == [True, False]
    p.write_text(WORKCELL.replace("home: [0, 0]}\n  right", "home: [0]}\n  right"))
    with pytest.raises(InputError, match=r"arms.left.home.*expected 2 finite numbers"):
        load_workcell(p)
    p.write_text(WORKCELL.replace("model: robot.xml", "model: nothere.xml"))
    with pytest.raises(InputError, match="field 'model'.*not found"):
        load_workcell(p)


def test_unknown_workcell_name_lists_builtins():
    with pytest.raises(UnknownNameError, match="unknown workcell"):
        load_workcell("no-such-cell")


def test_a_bad_setting_is_a_config_error_and_still_a_value_error():
    from bidemosyn.align import AlignParams
    from bidemosyn.errors import BiDemoSynError, ConfigError
    from bidemosyn.synthesize import SynthesisConfig

    for make, setting in ((lambda: AlignParams(lam=3.0), "lam"), (lambda: SynthesisConfig(points=4), "points")):
        with pytest.raises(ConfigError) as info:
            make()
        assert isinstance(info.value, ValueError) and isinstance(info.value, BiDemoSynError)
        assert info.value.setting == setting and setting in str(info.value)
