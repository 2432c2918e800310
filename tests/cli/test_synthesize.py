"""``bidemosyn synthesize``: the run's identity on --resume, and what --out and --formats refuse."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from bidemosyn.cli import app


def _synthesize(demo: Path, captures: Path, out: Path, *extra: str):
    args = ["synthesize", "--demo", str(demo), "--captures", str(captures), "--out", str(out), "--formats", "zarr", *extra]
    return CliRunner().invoke(app, args)


@pytest.fixture(scope="module")
def finished(twin_pouring, tmp_path_factory) -> Path:
    """A dataset of the twin's four pouring captures, finalized."""
    demo, captures = twin_pouring
    out = tmp_path_factory.mktemp("synth") / "ds"
    res = _synthesize(demo, captures, out)
    assert res.exit_code == 0, res.output
    return out


def _state(out: Path) -> dict[str, bytes]:
    return {p.relative_to(out).as_posix(): p.read_bytes() for p in sorted(out.rglob("*")) if p.is_file() and p.name != ".lock"}


@pytest.mark.parametrize("change", ["points", "task", "seed"])
def test_resume_refuses_another_run_and_touches_nothing(twin_pouring, finished, tmp_path, change):
    demo, captures = twin_pouring
    out = tmp_path / "ds"
    shutil.copytree(finished, out)
    lines = (out / "episodes.jsonl").read_text().splitlines()
    (out / "episodes.jsonl").write_text("\n".join(lines[:2]) + "\n")  # two captures left to do
    before = _state(out)
    extra: list[str] = []
    if change == "points":
        extra = ["--points", "512"]
    elif change == "seed":
        extra = ["--seed", "1"]
    else:  # another task's demo
        from bidemosyn.twin.demo_writer import write_demo
        from bidemosyn.twin.tasks import get_task

        write_demo(get_task("unscrew"), tmp_path / "unscrew_demo")
        demo = tmp_path / "unscrew_demo"
    res = _synthesize(demo, captures, out, "--resume", *extra)
    assert res.exit_code == 2, res.output
    assert "dataset.json" in res.output and f"run.{change}" in res.output
    assert _state(out) == before  # no capture marked done, no metadata rewritten


def test_resume_of_the_same_run_with_a_moved_demo_continues(twin_pouring, finished, tmp_path):
    demo, captures = twin_pouring
    shutil.copytree(demo, tmp_path / "moved_demo")
    out = tmp_path / "ds"
    shutil.copytree(finished, out)
    lines = (out / "episodes.jsonl").read_text().splitlines()
    (out / "episodes.jsonl").write_text("\n".join(lines[:2]) + "\n")
    res = _synthesize(tmp_path / "moved_demo", captures, out, "--resume")
    assert res.exit_code == 0, res.output
    assert len((out / "episodes.jsonl").read_text().splitlines()) == 4
    run = json.loads((out / "dataset.json").read_text())["run"]
    assert run["task"] == "pouring" and run["points"] == 1024 and len(run["demos"][0]["sha256"]) == 64


def test_out_refuses_a_folder_of_other_files_and_a_regular_file(twin_pouring, tmp_path):
    demo, captures = twin_pouring
    user = tmp_path / "mine"
    (user / "hdf5").mkdir(parents=True)
    (user / "report.json").write_text('{"mine": true}')
    (user / "hdf5" / "data.hdf5").write_bytes(b"my own file")
    before = _state(user)
    for resume in ((), ("--resume",)):
        res = _synthesize(demo, captures, user, *resume)
        assert res.exit_code == 2, res.output
        assert "not a dataset" in res.output and str(user) in res.output
    assert _state(user) == before and not (user / "shards").exists()
    afile = tmp_path / "a_file"
    afile.write_text("x")
    res = _synthesize(demo, captures, afile)
    assert res.exit_code == 2 and "is a file" in res.output and afile.read_text() == "x"


def test_empty_formats_is_an_error(twin_pouring, tmp_path):
    demo, captures = twin_pouring
    res = CliRunner().invoke(app, ["synthesize", "--demo", str(demo), "--captures", str(captures),
                                   "--out", str(tmp_path / "o"), "--formats", ""])
    assert res.exit_code == 2 and "formats" in res.output
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("grid", [[0, 0], [float("inf"), 3], [2.5, 3]])
def test_a_bad_coverage_grid_is_refused_up_front_then_runs_once_fixed(twin_pouring, tmp_path, grid):
    demo, captures = twin_pouring
    caps = tmp_path / "caps"
    shutil.copytree(captures, caps)
    name = sorted(p.name for p in caps.iterdir())[1]
    meta_path = caps / name / "meta.json"
    meta = json.loads(meta_path.read_text())
    good = meta["grid"]
    meta_path.write_text(json.dumps({**meta, "grid": grid}))
    res = _synthesize(demo, caps, tmp_path / "o")
    assert res.exit_code == 2, res.output
    assert "meta.json" in res.output and "'grid'" in res.output and name in res.output
    meta_path.write_text(json.dumps({**meta, "grid": good}))
    res = _synthesize(demo, caps, tmp_path / "o", "--resume")
    assert res.exit_code == 0, res.output
    assert json.loads((tmp_path / "o" / "report.json").read_text())["captures"] == 4
