"""``bidemosyn perceive`` on a capture dir (or a demo) with one defect: every file of the
capture contract (docs/formats.md), the demo's workcell, objects and segmenter, and the
command's options. Each exits 2 with one line naming the file and the field or option."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from tests.bad_input.inject import Case, Inputs, assert_clear_error, edit_json, edit_yaml, invoke


def _depth_mm(x: Inputs) -> np.ndarray:
    return np.asarray(Image.open(x.capture / "depth.png"))


def _depth_npy(x: Inputs, arr) -> None:
    (x.capture / "depth.png").unlink()
    np.save(x.capture / "depth.npy", arr)


def _png8(x: Inputs) -> None:
    Image.fromarray(np.clip(_depth_mm(x) // 4, 0, 255).astype(np.uint8)).save(x.capture / "depth.png")


def _png_metres(x: Inputs) -> None:
    Image.fromarray(np.round(_depth_mm(x) / 1000.0).astype(np.uint16)).save(x.capture / "depth.png")


def _camera(change):
    return lambda x: edit_json(x.capture / "camera.json", change)


def _not_rigid(d) -> None:
    d["T_world_camera"][0][0] *= 2.0


def _kettle(x: Inputs) -> None:
    edit_json(x.demo_json, lambda d: d["objects"][1].update(name="kettle", prompt="kettle"))
    edit_yaml(x.task_yaml, lambda d: d["objects"].pop("mug"))


CAPTURE = [
    Case("depth.png 8-bit", _png8, ("depth.png", "8-bit", "16-bit", "millimetres")),
    Case("depth.npy of uint16 millimetres", lambda x: _depth_npy(x, _depth_mm(x)),
         ("depth.npy", "uint16", "float32", "metres")),
    Case("depth.npy of float millimetres", lambda x: _depth_npy(x, _depth_mm(x).astype(np.float32)),
         ("depth.npy", "metres")),
    Case("depth.npy of random bytes", lambda x: (x.capture / "depth.png").unlink()
         or (x.capture / "depth.npy").write_bytes(np.random.default_rng(1).bytes(2048)), ("depth.npy", "float32")),
    Case("depth.png in metres", _png_metres, ("depth.png", "millimetres")),
    Case("depth all zero", lambda x: Image.fromarray(np.zeros_like(_depth_mm(x))).save(x.capture / "depth.png"),
         ("depth.png", "no valid pixel")),
    Case("depth missing", lambda x: (x.capture / "depth.png").unlink(), ("capture", "depth.png", "depth.npy")),
    Case("depth of another size", lambda x: Image.fromarray(_depth_mm(x)[::2, ::2]).save(x.capture / "depth.png"),
         ("depth.png", "480x270")),
    Case("rgb.png missing", lambda x: (x.capture / "rgb.png").unlink(), ("rgb.png", "not found")),
    Case("rgb.png of another size", lambda x: Image.open(x.capture / "rgb.png").resize((480, 270)).save(
        x.capture / "rgb.png"), ("rgb.png", "480x270")),
    Case("rgb.png not an image", lambda x: (x.capture / "rgb.png").write_text("hello"), ("rgb.png", "PNG")),
    Case("camera.json missing", lambda x: (x.capture / "camera.json").unlink(), ("camera.json", "not found")),
    Case("camera K last row", _camera(lambda d: d["K"].__setitem__(2, [0, 0, 2])), ("camera.json", "'K'")),
    Case("camera pose not rigid", _camera(_not_rigid), ("camera.json", "T_world_camera")),
    Case("camera width a string", _camera(lambda d: d.update(width="960")), ("camera.json", "'width'")),
    Case("robot_state.json wrong joint count", lambda x: edit_json(x.capture / "robot_state.json",
         lambda d: d["joints"].update(left=d["joints"]["left"][:5])), ("robot_state.json", "joints.left", "6")),
    Case("robot_state.json unknown arm", lambda x: edit_json(x.capture / "robot_state.json",
         lambda d: d["joints"].update(middle=[0.0] * 6)), ("robot_state.json", "joints.middle")),
    Case("robot_state.json not JSON", lambda x: (x.capture / "robot_state.json").write_text("{joints"),
         ("robot_state.json", "JSON")),
    Case("meta.json a list", lambda x: (x.capture / "meta.json").write_text("[1, 2]"), ("meta.json", "object")),
    Case("observation robot_state.json wrong joint count", lambda x: edit_json(
        x.demo / "observation" / "robot_state.json", lambda d: d["joints"].update(right=[0.0] * 7)),
        ("observation", "robot_state.json", "joints.right")),
]

DEMO = [
    Case("demo workcell that does not exist", lambda x: edit_json(x.demo_json, lambda d: d.update(
        workcell="missing/workcell.yaml")), ("demo.json", "'workcell'")),
    Case("object 'kettle' not in the scene", _kettle, ("demo.json", "objects[1].prompt", "kettle", "category")),
    Case("segmenter: foo", lambda x: edit_yaml(x.task_yaml, lambda d: d.update(segmenter="foo")),
         ("task.yaml", "'segmenter'", "classic")),
    Case("no observation/", lambda x: __import__("shutil").rmtree(x.demo / "observation"), ("demo", "observation/")),
]


@pytest.mark.parametrize("case", CAPTURE + DEMO, ids=lambda c: c.kind)
def test_capture_and_demo_defects_exit_2_naming_file_and_field(inputs, case):
    case.inject(inputs)
    assert_clear_error(invoke(["perceive", inputs.capture, "--demo", inputs.demo, "--json"]), case.names)


OPTIONS = [
    Case("--segmenter foo", lambda x: ["--segmenter", "foo"], ("--segmenter", "classic")),
    Case("--weights missing", lambda x: ["--segmenter", "yoloe", "--weights", x.root / "none.pt"],
         ("none.pt", "--weights")),
    Case("--weights for the classic segmenter", lambda x: ["--weights", x.capture / "rgb.png"],
         ("--weights", "classic")),
    Case("--viz exists", lambda x: ["--viz", x.capture / "rgb.png"], ("rgb.png", "--viz")),
    Case("--viz in a folder that does not exist", lambda x: ["--viz", x.root / "nowhere" / "v.png"],
         ("nowhere", "--viz")),
    Case("capture dir missing", lambda x: ["--demo", x.demo, "--json", "--viz", x.root / "v.png"], ("capture",)),
]


@pytest.mark.parametrize("case", OPTIONS, ids=lambda c: c.kind)
def test_bad_options_exit_2_naming_the_option(inputs, case):
    capture = inputs.root / "no-capture" if case.kind == "capture dir missing" else inputs.capture
    res = invoke(["perceive", capture, "--demo", inputs.demo, *case.inject(inputs)])
    assert_clear_error(res, case.names)


def test_the_valid_capture_perceives(inputs):
    res = invoke(["perceive", inputs.capture, "--demo", inputs.demo, "--json"])
    assert res.exit_code == 0, res.output
    assert set(json.loads(res.stdout)["objects"]) == {"bottle", "mug"}
