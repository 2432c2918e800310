"""Oracle and negative control for the part-2 tasks (small counts here; sweeps are slow)."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest  # noqa: E402

from bidemosyn.twin.oracle import sweep  # noqa: E402
from bidemosyn.twin.sampler import sample_scenes  # noqa: E402
from bidemosyn.twin.tasks import get_task  # noqa: E402
from bidemosyn.workcell import load_workcell  # noqa: E402

WC = load_workcell("primary")
NEGATIVE = {"inserting": 6, "pressing": 4, "reorient": 8, "reorient+unscrew": 4, "unscrew+pouring": 3}
ORACLE = ["inserting", "pressing", "reorient", "reorient+unscrew"]


@pytest.mark.parametrize("name", sorted(NEGATIVE))
def test_negative_control_unchanged_demo_mostly_fails_on_replaced_scenes(name):
    task = get_task(name)
    report = sweep(task, sample_scenes(task, WC, count=NEGATIVE[name], seed=11), unchanged=True)
    assert report.cells == NEGATIVE[name]
    assert report.rate <= 0.3, report.to_json()


@pytest.mark.parametrize("name", ORACLE)
def test_oracle_succeeds_on_replaced_id_scenes(name):
    task = get_task(name)
    report = sweep(task, sample_scenes(task, WC, count=2, seed=5))
    assert report.succeeded == 2, report.to_json()


@pytest.mark.slow
@pytest.mark.parametrize("name, count", [("inserting", 40), ("pressing", 30), ("reorient", 40),
                                         ("reorient+unscrew", 30), ("unscrew+pouring", 40)])
def test_oracle_reaches_95_percent_on_id_instances(name, count):
    task = get_task(name)
    report = sweep(task, sample_scenes(task, WC, "id", count=count, seed=0))
    assert report.rate >= 0.95, report.to_json()
