"""``bidemosyn synthesize`` with one defect. A defect of one capture is a recorded rejection:
the run goes on (exit 0), that capture is rejected at the stage ``load`` and its journal line
names the file and field; a defect of the command line is exit 2 naming the option."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tests.bad_input.environment import unwritable
from tests.bad_input.inject import Case, assert_clear_error, edit_json, invoke


def _depth_mm(d: Path) -> np.ndarray:
    return np.asarray(Image.open(d / "depth.png"))


def _uint16_npy(d: Path) -> None:
    np.save(d / "depth.npy", _depth_mm(d))
    (d / "depth.png").unlink()


def _random_npy(d: Path) -> None:
    (d / "depth.png").unlink()
    (d / "depth.npy").write_bytes(np.random.default_rng(2).bytes(1024))


def _state(change):
    return lambda d: edit_json(d / "robot_state.json", change)


CAPTURES = [  # (kind, inject into one capture dir, reason, names in the recorded detail)
    Case("depth.png 8-bit", lambda d: Image.fromarray((_depth_mm(d) // 4).clip(0, 255).astype(np.uint8)).save(
        d / "depth.png"), ("unreadable-capture", "depth.png", "16-bit", "millimetres")),
    Case("depth.npy of uint16 millimetres", _uint16_npy, ("unreadable-capture", "depth.npy", "uint16", "metres")),
    Case("depth.npy of random bytes", _random_npy, ("unreadable-capture", "depth.npy", "float32")),
    Case("robot_state.json wrong joint count", _state(lambda s: s["joints"].update(right=s["joints"]["right"][:4])),
         ("bad-robot-state", "robot_state.json", "joints.right", "6")),
    Case("robot_state.json unknown arm", _state(lambda s: s["joints"].update(third=[0.0] * 6)),
         ("bad-robot-state", "robot_state.json", "joints.third")),
    Case("camera.json missing", lambda d: (d / "camera.json").unlink(), ("unreadable-capture", "camera.json")),
    Case("rgb.png missing", lambda d: (d / "rgb.png").unlink(), ("unreadable-capture", "rgb.png")),
    Case("camera.json not JSON", lambda d: (d / "camera.json").write_text("{"), ("unreadable-capture", "camera.json")),
]


def _synthesize(demo: Path, captures: Path, out: Path) -> tuple[object, dict[str, dict]]:
    res = invoke(["synthesize", "--demo", demo, "--captures", captures, "--out", out, "--formats", "zarr", "--json"])
    lines = (out / "episodes.jsonl").read_text().splitlines() if (out / "episodes.jsonl").is_file() else []
    return res, {r["capture"]: r for r in map(json.loads, lines)}


@pytest.fixture(scope="module")
def bad_captures_run(twin_pouring, tmp_path_factory):
    """One run over a folder of captures: one valid, and one per kind with that one defect."""
    demo, captures = twin_pouring
    root = tmp_path_factory.mktemp("bad_captures")
    valid = sorted(captures.iterdir())[0]
    shutil.copytree(valid, root / "captures" / "valid")
    for i, case in enumerate(CAPTURES):
        d = root / "captures" / f"bad_{i:02d}"
        shutil.copytree(valid, d)
        case.inject(d)
    return _synthesize(demo, root / "captures", root / "dataset")


def test_the_run_goes_on_past_bad_captures(bad_captures_run):
    res, records = bad_captures_run
    assert res.exit_code == 0, res.output
    assert "Traceback" not in res.output
    assert records["valid"]["accepted"] is True
    assert len(records) == len(CAPTURES) + 1


@pytest.mark.parametrize("i", range(len(CAPTURES)), ids=[c.kind for c in CAPTURES])
def test_a_bad_capture_is_a_recorded_rejection_naming_file_and_field(bad_captures_run, i):
    reason, *names = CAPTURES[i].names
    record = bad_captures_run[1][f"bad_{i:02d}"]
    assert record["accepted"] is False and record["stage"] == "load" and record["reason"] == reason, record
    for name in names:
        assert name in record["detail"], record["detail"]


def test_demo_joints_of_the_wrong_length_reject_only_captures_without_robot_state(twin_pouring, tmp_path):
    """The demo's first-keypose joints are the start state of a capture without
    ``robot_state.json``: of the wrong length, that capture is rejected (recorded), and the
    capture that has its own joints is still synthesized."""
    demo, captures = twin_pouring
    shutil.copytree(demo, tmp_path / "demo")
    edit_json(tmp_path / "demo" / "demo.json", lambda d: d["keyposes"][0]["left"].update(
        joints=d["keyposes"][0]["left"]["joints"][:5]))
    valid = sorted(captures.iterdir())[0]
    shutil.copytree(valid, tmp_path / "captures" / "with_state")
    shutil.copytree(valid, tmp_path / "captures" / "without_state")
    (tmp_path / "captures" / "without_state" / "robot_state.json").unlink()
    res, records = _synthesize(tmp_path / "demo", tmp_path / "captures", tmp_path / "dataset")
    assert res.exit_code == 0 and "Traceback" not in res.output, res.output
    assert records["with_state"]["accepted"] is True, records["with_state"]
    r = records["without_state"]
    assert r["accepted"] is False and (r["stage"], r["reason"]) == ("load", "no-start-joints"), r
    assert "demo.json" in r["detail"] and "keyposes[0].left.joints" in r["detail"]


OPTIONS = [
    Case("--points 100000000", lambda x: ["--points", "100000000"], ("--points", "65536")),
    Case("--points 0", lambda x: ["--points", "0"], ("--points", "16")),
    Case("--lambda nan", lambda x: ["--lambda", "nan"], ("--lambda",)),
    Case("--lambda 5", lambda x: ["--lambda", "5"], ("lam", "[0, 2]")),
    Case("--segmenter foo", lambda x: ["--segmenter", "foo"], ("--segmenter", "classic")),
    Case("--seed -1", lambda x: ["--seed", "-1"], ("--seed",)),
    Case("--workers 0", lambda x: ["--workers", "0"], ("--workers",)),
]


@pytest.mark.parametrize("case", OPTIONS, ids=lambda c: c.kind)
def test_bad_options_exit_2_naming_the_option(twin_pouring, tmp_path, case):
    demo, captures = twin_pouring
    res = invoke(["synthesize", "--demo", demo, "--captures", captures, "--out", tmp_path / "ds",
                  *case.inject(tmp_path)])
    if case.kind == "--workers 0":  # typer's own range check: its usage box, exit 2
        assert res.exit_code == 2 and "--workers" in res.output and "Traceback" not in res.output
        return
    assert_clear_error(res, case.names)
    assert not (tmp_path / "ds").exists()


def test_bad_paths_exit_2_naming_the_path(twin_pouring, tmp_path):
    demo, captures = twin_pouring
    for args, names in (
        (["--demo", tmp_path / "no-demo", "--captures", captures], ("no-demo",)),
        (["--demo", demo, "--captures", tmp_path / "no-captures"], ("no-captures", "not found")),
        (["--demo", demo, "--captures", tmp_path], ("sub-folder",)),
    ):
        assert_clear_error(invoke(["synthesize", *args, "--out", tmp_path / "ds"]), names)


def test_an_unwritable_out_exits_2_naming_the_path(twin_pouring, tmp_path):
    demo, captures = twin_pouring
    out = unwritable(tmp_path) / "dataset"
    res = invoke(["synthesize", "--demo", demo, "--captures", captures, "--out", out])
    assert_clear_error(res, (str(out.parent), "permission"))
