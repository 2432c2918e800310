"""benchmarks/bench_real_sensors.py: each row names the targets it misses, and the table
shows every row's figures."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


@pytest.fixture(scope="module")
def bench():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import bench_real_sensors
    finally:
        sys.path.remove(str(BENCHMARKS))
    return bench_real_sensors


def _row(**over):
    clean = {"objects": 20, "failures": 0, "pos_mm_median": 1.5, "pos_mm_p95": 6.0, "rot_deg_median": 0.5,
             "rot_deg_p95": 3.0, "flip_pct": 0.0}
    occluded = dict(clean, pos_mm_p95=12.0)
    synthesis = {"captures": 20, "accepted": 19, "accept_rate": 0.95, "replayed": 19, "replay_succeeded": 19,
                 "replay_rate": 1.0}
    row = {"sensor": "d435", "task": "pouring", "split": "id", "clean": clean, "occluded": occluded,
           "synthesis": synthesis}
    for key, value in over.items():
        part, name = key.split("__")
        row[part] = dict(row[part], **{name: value})
    return row


def test_a_row_within_every_target_misses_none(bench):
    assert bench._met(_row(), bench.Targets()) == []


@pytest.mark.parametrize("over, miss", [
    ({"clean__pos_mm_p95": 8.5}, "position p95"),
    ({"clean__flip_pct": 1.0}, "flips"),
    ({"clean__rot_deg_median": math.nan}, "rotation median"),  # no estimate: not met
    ({"occluded__pos_mm_p95": 18.3}, "occluded p95"),
    ({"occluded__flip_pct": 2.1}, "occluded flips"),
    ({"synthesis__accept_rate": 0.75}, "accepted"),
    ({"synthesis__replay_rate": 0.96}, "replayed"),
])
def test_each_missed_target_is_named(bench, over, miss):
    assert bench._met(_row(**over), bench.Targets()) == [miss]


def test_occlusion_that_only_rejects_meets_its_target(bench):
    row = _row(occluded__objects=0, occluded__pos_mm_p95=math.nan, occluded__flip_pct=math.nan)
    assert bench._met(row, bench.Targets()) == []


def test_the_table_has_a_line_per_row_with_its_figures(bench):
    rows = [dict(_row(), misses=[]), dict(_row(clean__pos_mm_p95=9.25), misses=["position p95"])]
    text = bench.markdown(rows)
    lines = text.splitlines()
    assert len(lines) == 4
    assert "| 19/20 | 19/19 | none |" in lines[2]
    assert "1.50 / 9.2" in lines[3] and lines[3].endswith("| position p95 |")
