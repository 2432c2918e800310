"""benchmarks/eval_synthesis.py: a task that cannot be synthesized is recorded, not fatal."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from bidemosyn.errors import InputError

BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "eval_synthesis.py"


@pytest.fixture(scope="module")
def eval_synthesis():
    spec = importlib.util.spec_from_file_location("eval_synthesis", BENCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_failed_task_is_recorded_and_the_next_runs(eval_synthesis, tmp_path):
    ran, printed = [], []

    def run(name):
        ran.append(name)
        if name == "plugpen":  # the real loader's error for a demo rejected on its own observation
            raise InputError("the demo does not validate on its own observation", tmp_path / "demo", "keyposes[3]")
        if name == "unknown":  # the real task registry's error
            return eval_synthesis.run_task(name, tmp_path, 1, "id", True, 1, 0)
        return {"task": name, "platform": "primary", "captures": 2, "accepted": 1, "accept_rate": 0.5,
                "replayed": 1, "replay_succeeded": 1, "replay_rate": 1.0, "rejected": {}}

    rows = eval_synthesis.run_tasks(["plugpen", "unknown", "pouring"], run, "primary", printed.append)
    assert ran == ["plugpen", "unknown", "pouring"]
    assert [r.get("failed", False) for r in rows] == [True, True, False]
    assert rows[0]["error"] == "InputError" and "own observation" in rows[0]["reason"]
    assert "unknown" in rows[1]["reason"]
    lines = [eval_synthesis.row_line(r, "id", True) for r in printed]
    assert "FAILED (InputError)" in lines[0] and "keyposes[3]" in lines[0]
    assert "accepted 1/2" in lines[2]


def test_programming_errors_still_raise(eval_synthesis):
    def run(name):
        raise KeyError(name)

    with pytest.raises(KeyError):
        eval_synthesis.run_tasks(["plugpen"], run)


def test_platform_label_of_a_name_and_of_a_workcell_path(eval_synthesis):
    from bidemosyn.workcell import builtin_workcells

    assert eval_synthesis.platform_label("primary") == "primary"
    label = eval_synthesis.platform_label(str(builtin_workcells()["humanoid"]))
    assert label == "humanoid" and "/" not in label
