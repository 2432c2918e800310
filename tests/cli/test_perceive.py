import json

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from bidemosyn.perception.synthetic import save_synthetic
from bidemosyn.cli import app
from bidemosyn.demo import ArmState, Demonstration, DemoObject, Arm, Keypose, save_demo
from bidemosyn.geometry import T_inv, pose7_to_T

from tests.perception.perception_scenes import pouring


def _demo_dir(tmp_path, obs, task_yaml=True, prompts=("bottle", "mug")):
    state = ArmState(np.eye(4), 0)
    demo = Demonstration("pouring", "primary",
                         [DemoObject("bottle", prompts[0], Arm.LEFT), DemoObject("mug", prompts[1], Arm.RIGHT)],
                         [Keypose(0.0, state, state), Keypose(1.0, state, state)])
    d = save_demo(demo, tmp_path / "demo")
    save_synthetic(obs, d / "observation")
    if task_yaml:
        (d / "task.yaml").write_text(yaml.safe_dump({
            "format": "bidemosyn.task/1", "task": "pouring", "segmenter": "classic",
            "objects": {"bottle": {"category": "bottle", "symmetry": "axial", "rests": "upright"},
                        "mug": {"category": "mug", "symmetry": "none", "rests": "upright"}}}))
    return d


@pytest.mark.parametrize("task_yaml", [True, False])
def test_perceive_json_matches_ground_truth(render, tmp_path, task_yaml):
    obs = render(pouring())
    cap = render(pouring(bottle_xy=(-0.22, -0.1), mug_xy=(0.1, 0.12)))
    demo = _demo_dir(tmp_path, obs, task_yaml, prompts=("bottle", "green mug"))
    save_synthetic(cap, tmp_path / "cap")
    viz = tmp_path / "viz.png"
    res = CliRunner().invoke(app, ["perceive", str(tmp_path / "cap"), "--demo", str(demo), "--json",
                                   "--viz", str(viz)])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert set(doc) == {"objects"} and set(doc["objects"]) == {"bottle", "mug"}
    for name, o in doc["objects"].items():
        assert set(o) == {"pose", "size", "points", "T_demo_capture"}
        T = np.array(o["T_demo_capture"])
        T_true = cap.meta["gt"][name]["T_world_obj"] @ T_inv(obs.meta["gt"][name]["T_world_obj"])
        assert np.linalg.norm(T[:3, 3] - T_true[:3, 3]) < 0.004
        assert np.allclose(pose7_to_T(o["pose"])[:3, 3], cap.meta["gt"][name]["T_world_obj"][:3, 3], atol=0.003)
        assert o["points"] > 100
    assert viz.is_file() and viz.stat().st_size > 10000


def test_perceive_never_overwrites_the_viz_file(tmp_path):
    viz = tmp_path / "viz.png"
    viz.write_bytes(b"mine")
    res = CliRunner().invoke(app, ["perceive", str(tmp_path / "cap"), "--demo", str(tmp_path / "demo"),
                                   "--viz", str(viz)])
    assert res.exit_code == 2 and "viz.png" in res.output and viz.read_bytes() == b"mine"


def test_perceive_missing_object_exits_2_naming_it(render, tmp_path):
    from bidemosyn.perception.synthetic import SceneObject

    obs = render(pouring())
    only_bottle = render((SceneObject("bottle", "bottle", (-0.15, 0.05)),))
    demo = _demo_dir(tmp_path, obs)
    save_synthetic(only_bottle, tmp_path / "cap")
    res = CliRunner().invoke(app, ["perceive", str(tmp_path / "cap"), "--demo", str(demo), "--json"])
    assert res.exit_code == 2
    assert "'mug'" in res.output and res.stdout.strip() == "" or "'mug'" in res.output


def test_perceive_unknown_segmenter_lists_names(render, tmp_path):
    obs = render(pouring())
    demo = _demo_dir(tmp_path, obs)
    save_synthetic(obs, tmp_path / "cap")
    res = CliRunner().invoke(app, ["perceive", str(tmp_path / "cap"), "--demo", str(demo), "--segmenter", "nope"])
    assert res.exit_code == 2 and "classic" in res.output and "florence2-sam2" in res.output


def test_perceive_exits_2_naming_stage_and_reason_on_ambiguous_orientation(render, tmp_path, monkeypatch):
    import bidemosyn.perception.orientation as orientation

    seen = {}

    def ambiguous(est, config=None):
        seen["objects"] = sorted(est)  # the capture's own estimates reach the check
        return "object 'mug': its shape argues against the axis sign taken from the demo"

    monkeypatch.setattr(orientation, "ambiguous_orientation", ambiguous)
    obs = render(pouring())
    demo = _demo_dir(tmp_path, obs)
    save_synthetic(render(pouring(mug_xy=(0.1, 0.12))), tmp_path / "cap")
    res = CliRunner().invoke(app, ["perceive", str(tmp_path / "cap"), "--demo", str(demo), "--json"])
    assert res.exit_code == 2, res.output
    assert "perceive" in res.output and "ambiguous-orientation" in res.output and "'mug'" in res.output
    assert seen["objects"] == ["bottle", "mug"]
