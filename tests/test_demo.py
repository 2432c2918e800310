"""demo.json / stream.npz loading: round trips and one clear error per kind of bad file."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bidemosyn.demo import Stream, load_demo, save_demo
from bidemosyn.errors import InputError
from tests.factories import DemoBuilder, approach_grasp_lift
from importlib.resources import files
import jsonschema


@pytest.fixture
def demo_dir(tmp_path):
    b = DemoBuilder([("bottle", "left"), ("mug", "right")], task="pouring")
    approach_grasp_lift(b, "left", (0.1, 0.0, -0.2))
    return save_demo(b.build(), tmp_path / "demo")


def edit(demo_dir, fn):
    p = demo_dir / "demo.json"
    data = json.loads(p.read_text())
    fn(data)
    p.write_text(json.dumps(data))


def test_round_trip(demo_dir):
    demo = load_demo(demo_dir)
    assert demo.task == "pouring" and [o.name for o in demo.objects] == ["bottle", "mug"]
    again = load_demo(save_demo(demo, demo_dir.parent / "copy"))
    for a, b in zip(demo.keyposes, again.keyposes):
        assert np.allclose(a.left.T_world_tcp, b.left.T_world_tcp) and a.right.gripper == b.right.gripper


@pytest.mark.parametrize(
    "mutate, field, words",
    [
        (lambda d: d.pop("objects"), "objects", "missing required key"),
        (lambda d: d.update(format="other/1"), "format", "bidemosyn.demo/1"),
        (lambda d: d["keyposes"][2]["left"].update(pose=[0, 0, 0, 1, 0, 0]), "keyposes[2].left.pose", "shape (7)"),
        (lambda d: d["keyposes"][1]["right"].update(pose=[0, 0, float("nan"), 1, 0, 0, 0]), "keyposes[1].right.pose", "NaN"),
        (lambda d: d["keyposes"][0]["left"].update(pose=[0, 0, 0, 2, 0, 0, 0]), "keyposes[0].left.pose", "unit length"),
        (lambda d: d["keyposes"][3]["left"].update(gripper=0.5), "keyposes[3].left.gripper", "one of"),
        (lambda d: d["keyposes"][1].pop("right"), "keyposes[1].right", "missing required key"),
        (lambda d: d["objects"][0].update(arm="middle"), "objects[0].arm", "left"),
        (lambda d: d["objects"].append({"name": "bottle", "arm": "left"}), "objects[2].name", "duplicate"),
        (lambda d: d["keyposes"][2].update(t=-5.0), "keyposes[].t", "decrease"),
    ],
)
def test_bad_demo_json_names_file_and_field(demo_dir, mutate, field, words):
    edit(demo_dir, mutate)
    with pytest.raises(InputError) as exc:
        load_demo(demo_dir)
    msg = str(exc.value)
    assert "demo.json" in msg and f"'{field}'" in msg and words in msg


def test_corrupt_and_missing_files(tmp_path, demo_dir):
    (demo_dir / "demo.json").write_text("{not json")
    with pytest.raises(InputError, match="demo.json: not valid JSON"):
        load_demo(demo_dir)
    with pytest.raises(InputError, match="demo directory not found"):
        load_demo(tmp_path / "nope")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="demo.json: file not found"):
        load_demo(tmp_path / "empty")


def make_stream(n=50):
    t = np.arange(n) * 0.1
    pose = np.tile([0.0, 0, 0.3, 1, 0, 0, 0], (n, 1))
    pose[:, 0] = np.linspace(0, 0.5, n)
    g = np.zeros(n)
    return dict(t=t, left_pose=pose, left_gripper=g, right_pose=pose.copy(), right_gripper=g.copy())


@pytest.mark.parametrize(
    "mutate, field, words",
    [
        (lambda s: s.pop("left_pose"), "left_pose", "missing array"),
        (lambda s: s.update(right_pose=s["right_pose"][:, :6]), "right_pose", "shape"),
        (lambda s: s["left_pose"].__setitem__((3, 1), np.nan), "left_pose", "NaN"),
        (lambda s: s["right_pose"].__setitem__((4, 3), 3.0), "right_pose", "row 4"),
        (lambda s: s["t"].__setitem__(5, 0.0), "t", "increasing"),
        (lambda s: s["left_gripper"].__setitem__(2, 0.4), "left_gripper", "0 (open) or 1"),
    ],
)
def test_bad_stream(demo_dir, mutate, field, words):
    arrays = make_stream()
    mutate(arrays)
    np.savez(demo_dir / "stream.npz", **arrays)
    with pytest.raises(InputError) as exc:
        load_demo(demo_dir)
    msg = str(exc.value)
    assert "stream.npz" in msg and f"'{field}'" in msg and words in msg


def test_stream_round_trip(demo_dir):
    demo = load_demo(demo_dir)
    demo.stream = Stream(**make_stream())
    save_demo(demo, demo_dir)
    again = load_demo(demo_dir)
    assert again.stream is not None and np.allclose(again.stream.left_pose, demo.stream.left_pose)


def test_saved_demo_matches_the_published_schema(tmp_path):
    schema = json.loads((files("bidemosyn") / "schemas" / "demo.schema.json").read_text())
    d = save_demo(DemoBuilder([("box", "left")]).grip("left", 1).build(), tmp_path / "d")
    doc = json.loads((d / "demo.json").read_text())
    jsonschema.validate(doc, schema)
    doc["keyposes"][0]["left"]["gripper"] = 2
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(doc, schema)
