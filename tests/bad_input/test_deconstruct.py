"""``bidemosyn deconstruct`` on a demo dir with one defect: in ``demo.json``, ``stream.npz``,
``task.yaml`` or the workcell file the demo names. Each exits 2 with one line naming the
file and the field."""

from __future__ import annotations

import numpy as np
import pytest

from tests.bad_input.inject import Case, Inputs, assert_clear_error, edit_json, edit_yaml, invoke


def _kp(i: int, arm: str = "left"):
    def get(doc):
        return doc["keyposes"][i][arm]
    return get


def _set(fn):
    """Apply ``fn(doc)`` to demo.json."""
    return lambda x: edit_json(x.demo_json, fn)


def _stream(x: Inputs, **changes) -> None:
    path = x.demo / "stream.npz"
    with np.load(path) as npz:
        arrays = {k: npz[k] for k in npz.files}
    for k, v in changes.items():
        if v is None:
            arrays.pop(k)
        else:
            arrays[k] = v(arrays[k])
    np.savez(path, **arrays)


def _big(a):
    a = a.copy()
    a[3, 0] = 1e30
    return a


DEMO = [
    Case("demo.json missing", lambda x: x.demo_json.unlink(), ("demo.json", "not found")),
    Case("demo.json not JSON", lambda x: x.demo_json.write_text('{"format": '), ("demo.json", "line 1")),
    Case("demo.json not UTF-8", lambda x: x.demo_json.write_bytes(b"\xff\xfe{}"), ("demo.json", "UTF-8")),
    Case("demo.json a list", lambda x: x.demo_json.write_text("[]"), ("demo.json",)),
    Case("format wrong", _set(lambda d: d.update(format="bidemosyn.demo/9")), ("demo.json", "'format'")),
    Case("task missing", _set(lambda d: d.pop("task")), ("demo.json", "'task'")),
    Case("one keypose", _set(lambda d: d.update(keyposes=d["keyposes"][:1])), ("demo.json", "'keyposes'")),
    Case("pose of 6 numbers", _set(lambda d: _kp(2)(d).update(pose=_kp(2)(d)["pose"][:6])),
         ("demo.json", "keyposes[2].left.pose", "(7)")),
    Case("pose quaternion not unit", _set(lambda d: _kp(1, "right")(d)["pose"].__setitem__(3, 3.0)),
         ("demo.json", "keyposes[1].right.pose", "unit")),
    Case("pose of 1e30", _set(lambda d: _kp(3)(d)["pose"].__setitem__(0, 1e30)),
         ("demo.json", "keyposes[3].left.pose", "m from the world origin")),
    Case("pose out of the arm's reach", _set(lambda d: _kp(2, "right")(d)["pose"].__setitem__(2, 5.0)),
         ("demo.json", "keyposes[2].right.pose", "reaches at most")),
    Case("pose NaN", _set(lambda d: _kp(1)(d)["pose"].__setitem__(1, float("nan"))),
         ("demo.json", "keyposes[1].left.pose", "NaN")),
    Case("pose a string", _set(lambda d: _kp(1)(d).update(pose="up")), ("demo.json", "keyposes[1].left.pose")),
    Case("gripper 2", _set(lambda d: _kp(2)(d).update(gripper=2)), ("demo.json", "keyposes[2].left.gripper")),
    Case("times decrease", _set(lambda d: d["keyposes"][3].update(t=-1.0)), ("demo.json", "keyposes[].t")),
    Case("time a string", _set(lambda d: d["keyposes"][0].update(t="soon")), ("demo.json", "keyposes[0].t")),
    Case("no objects", _set(lambda d: d.update(objects=[])), ("demo.json", "'objects'")),
    Case("duplicate object name", _set(lambda d: d["objects"][1].update(name="bottle")),
         ("demo.json", "objects[1].name")),
    Case("object arm 'middle'", _set(lambda d: d["objects"][0].update(arm="middle")),
         ("demo.json", "objects[0].arm", "left")),
    Case("workcell path that does not exist", _set(lambda d: d.update(workcell="no/such/workcell.yaml")),
         ("demo.json", "'workcell'", "primary")),
    Case("stream.npz of random bytes", lambda x: (x.demo / "stream.npz").write_bytes(np.random.default_rng(0).bytes(4096)),
         ("stream.npz", "not a .npz", "numpy.savez")),
    Case("stream.npz lacks an array", lambda x: _stream(x, right_gripper=None), ("stream.npz", "right_gripper")),
    Case("stream.npz times not increasing", lambda x: _stream(x, t=lambda t: t[::-1]), ("stream.npz", "'t'")),
    Case("stream.npz pose of 1e30", lambda x: _stream(x, left_pose=_big), ("stream.npz", "left_pose")),
]


def _task(change):
    return lambda x: edit_yaml(x.task_yaml, change)


TASK = [
    Case("task.yaml not YAML", lambda x: x.task_yaml.write_text("format: bidemosyn.task/1\nobjects: [bottle\n"),
         ("task.yaml", "line 3", "column")),
    Case("task.yaml a list", lambda x: x.task_yaml.write_text("- 1\n- 2\n"), ("task.yaml", "mapping")),
    Case("task.yaml format wrong", _task(lambda d: d.update(format="task/0")), ("task.yaml", "'format'")),
    Case("delta: abc", _task(lambda d: d.update(deconstruction={"delta": "abc"})),
         ("task.yaml", "deconstruction.delta", "number")),
    Case("objects as a list", _task(lambda d: d.update(objects=["bottle", "mug"])), ("task.yaml", "'objects'")),
    Case("top-level key typo", _task(lambda d: d.update(segmentr=d.pop("segmenter"))),
         ("task.yaml", "segmentr", "segmenter, objects")),
    Case("object key typo", _task(lambda d: d["objects"]["bottle"].update(symetry="axial")),
         ("task.yaml", "objects.bottle.symetry", "symmetry")),
    Case("spec for an object the demo lacks", _task(lambda d: d["objects"].update(kettle={"category": "kettle"})),
         ("task.yaml", "objects.kettle", "bottle, mug")),
    Case("symmetry 'radial'", _task(lambda d: d["objects"]["mug"].update(symmetry="radial")),
         ("task.yaml", "objects.mug.symmetry", "axial")),
    Case("category missing", _task(lambda d: d["objects"]["mug"].pop("category")),
         ("task.yaml", "objects.mug.category")),
    Case("unknown deconstruction parameter", _task(lambda d: d.update(deconstruction={"sigma": 0.1})),
         ("task.yaml", "deconstruction", "delta")),
    Case("zeta above delta", _task(lambda d: d.update(deconstruction={"zeta": 0.5})),
         ("task.yaml", "deconstruction.zeta")),
    Case("block index a string", _task(lambda d: d.update(blocks=[{"index": "two", "label": "invariant"}])),
         ("task.yaml", "blocks[0].index")),
    Case("block index out of range", _task(lambda d: d.update(blocks=[{"index": 99, "label": "invariant"}])),
         ("task.yaml", "blocks[0].index", "out of range")),
    Case("task of another demo", _task(lambda d: d.update(task="plugpen")), ("task.yaml", "'task'", "pouring")),
]


def _workcell(workcell_copy, change):
    def inject(x: Inputs):
        change(workcell_copy)
        edit_json(x.demo_json, lambda d: d.update(workcell=str(workcell_copy)))
    return inject


def _wc_yaml(change):
    return lambda wc: edit_yaml(wc, change)


WORKCELL = [
    Case("width: abc", _wc_yaml(lambda d: d["camera"].update(width="abc")), ("workcell.yaml", "camera.width")),
    Case("workcell not YAML", lambda wc: wc.write_text("format: bidemosyn.workcell/1\narms: {left: [\n"),
         ("workcell.yaml", "line", "column")),
    Case("model file missing", lambda wc: (wc.parent / "robot.xml").unlink(), ("workcell.yaml", "'model'")),
    Case("right arm missing", _wc_yaml(lambda d: d["arms"].pop("right")), ("workcell.yaml", "'arms'")),
    Case("home of 5 angles", _wc_yaml(lambda d: d["arms"]["left"].update(home=[0.0] * 5)),
         ("workcell.yaml", "arms.left.home")),
    Case("validation key typo", _wc_yaml(lambda d: d.update(validation={"min_singular": 0.01})),
         ("workcell.yaml", "validation", "min_singular_value")),
    Case("table size negative", _wc_yaml(lambda d: d["table"].update(size=[-1.1, 0.7])),
         ("workcell.yaml", "table.size")),
    Case("gripper_max_opening: wide", _wc_yaml(lambda d: d["arms"]["right"].update(gripper_max_opening="wide")),
         ("workcell.yaml", "arms.right.gripper_max_opening")),
]


@pytest.mark.parametrize("case", DEMO + TASK, ids=lambda c: c.kind)
def test_demo_and_task_defects_exit_2_naming_file_and_field(inputs, case):
    case.inject(inputs)
    assert_clear_error(invoke(["deconstruct", inputs.demo, "--json"]), case.names)


@pytest.mark.parametrize("case", WORKCELL, ids=lambda c: c.kind)
def test_workcell_defects_exit_2_naming_file_and_field(inputs, workcell_copy, case):
    _workcell(workcell_copy, case.inject)(inputs)
    assert_clear_error(invoke(["deconstruct", inputs.demo, "--json"]), case.names)


def test_the_valid_demo_deconstructs(inputs, workcell_copy):
    """The fixture itself is valid (so each case above fails for its one defect), also with the
    workcell given as a path to the copy."""
    assert invoke(["deconstruct", inputs.demo, "--json"]).exit_code == 0
    edit_json(inputs.demo_json, lambda d: d.update(workcell=str(workcell_copy)))
    res = invoke(["deconstruct", inputs.demo, "--json"])
    assert res.exit_code == 0, res.output
