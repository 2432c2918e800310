"""The CLI conventions: one JSON document on stdout, exit 2 with one line on bad input."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from bidemosyn.cli import app
from bidemosyn.demo import save_demo
from tests.factories import DemoBuilder, approach_grasp_lift

runner = CliRunner()


def test_deconstruct_json_contract(tmp_path):
    b = DemoBuilder([("bottle", "left"), ("mug", "right")], task="pouring")
    approach_grasp_lift(b, "left", (0.1, 0.0, -0.2))
    approach_grasp_lift(b, "right", (-0.1, 0.0, -0.2))
    d = save_demo(b.build(), tmp_path / "demo")
    res = runner.invoke(app, ["deconstruct", str(d), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert list(doc) == ["blocks"]
    for blk in doc["blocks"]:
        assert list(blk) == ["index", "kind", "label", "anchor", "keyposes", "aeps", "rule"]
        assert blk["kind"] in ("single-left", "single-right", "dual")
        assert blk["label"] in ("variable", "invariant")
        assert blk["anchor"] in ("world", "bottle", "mug")
    assert [blk["keyposes"] for blk in doc["blocks"]] == [[0, 4], [4, 8]]


def test_deconstruct_table_and_errors(tmp_path):
    b = DemoBuilder([("box", "left")])
    approach_grasp_lift(b, "left", (0.1, 0.0, -0.2))
    d = save_demo(b.build(), tmp_path / "demo")
    res = runner.invoke(app, ["deconstruct", str(d)])
    assert res.exit_code == 0 and "variable" in res.stdout
    (d / "demo.json").write_text("[]")
    res = runner.invoke(app, ["deconstruct", str(d)])
    assert res.exit_code == 2
    assert "demo.json" in res.stderr and len(res.stderr.strip().splitlines()) == 1
    res = runner.invoke(app, ["deconstruct", str(tmp_path / "missing")])
    assert res.exit_code == 2 and "demo directory not found" in res.stderr


def test_task_spec_override(tmp_path):
    b = DemoBuilder([("box", "left")])
    approach_grasp_lift(b, "left", (0.1, 0.0, -0.2))
    b.move("left", dp=(0.2, 0, 0))
    d = save_demo(b.build(), tmp_path / "demo")
    (d / "task.yaml").write_text(
        "format: bidemosyn.task/1\ntask: test\nblocks:\n  - {index: 1, anchor: box}\n"
    )
    doc = json.loads(runner.invoke(app, ["deconstruct", str(d), "--json"]).stdout)
    assert doc["blocks"][1]["anchor"] == "box" and doc["blocks"][1]["rule"].startswith("override:task.yaml")
    (d / "task.yaml").write_text("format: bidemosyn.task/1\ntask: test\nblocks:\n  - {index: 1, anchor: cup}\n")
    res = runner.invoke(app, ["deconstruct", str(d), "--json"])
    assert res.exit_code == 2 and "blocks[0].anchor" in res.stderr and "box" in res.stderr
