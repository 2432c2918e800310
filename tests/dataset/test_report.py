"""report.json, episodes.jsonl (the DESIGN.md contract), figures and the rejection summary."""

import json

import numpy as np
import pytest
from PIL import Image

from bidemosyn.dataset.plots import coverage_counts
from tests.dataset.dataset_factory import NAMES

LINE_TYPES = {"capture": str, "accepted": bool, "stage": (str, type(None)), "reason": (str, type(None)),
              "objects": dict, "timing_ms": dict}


@pytest.fixture
def dataset(write_dataset):
    return write_dataset(NAMES, reject={"cap_01", "cap_04"})


def test_episodes_jsonl_lines_follow_the_contract(dataset):
    out, _ = dataset
    lines = [json.loads(x) for x in (out / "episodes.jsonl").read_text().splitlines()]
    assert sorted(x["capture"] for x in lines) == NAMES
    for line in lines:
        for key, typ in LINE_TYPES.items():
            assert isinstance(line[key], typ), (key, line[key])
        if line["accepted"]:
            assert line["stage"] is None and line["reason"] is None
            assert np.array(line["objects"]["bottle"]["T_demo_capture"]).shape == (4, 4)
            assert len(line["objects"]["bottle"]["pose"]) == 7
            assert {"perceive", "align", "write"} <= set(line["timing_ms"])
        else:
            assert (line["stage"], line["reason"]) == ("validate", "ik_unreachable")


def test_report_json_follows_the_contract(dataset):
    out, report = dataset
    data = json.loads((out / "report.json").read_text())
    assert {"captures", "accepted", "rejected", "wall_s", "timing_ms"} <= set(data)
    assert data["captures"] == 5 and data["accepted"] == 3
    assert data["rejected"] == {"validate": {"ik_unreachable": 2}}
    assert isinstance(data["wall_s"], float) and data["wall_s"] >= 0
    lines = [json.loads(x) for x in (out / "episodes.jsonl").read_text().splitlines()]
    perceive = [x["timing_ms"]["perceive"] for x in lines]
    assert data["timing_ms"]["perceive"]["median"] == pytest.approx(np.median(perceive))
    assert data["timing_ms"]["perceive"]["p95"] == pytest.approx(np.percentile(perceive, 95))
    assert set(data["timing_ms"]["align"]) == {"median", "p95"}
    assert data["seed"] == 0 and data["formats"]["zarr"] == "zarr/data.zarr"  # extra keys are kept
    assert report.to_json()["accepted"] == 3


def test_rejection_summary_and_figures(dataset):
    out, _ = dataset
    table = (out / "rejections.md").read_text()
    assert "| validate | ik_unreachable | 2 | 40.0% |" in table
    for png in ("coverage.png", "rejections.png"):
        with Image.open(out / png) as img:
            assert img.format == "PNG" and img.size[0] > 200


def test_coverage_counts_per_cell_and_per_object():
    recs = [
        {"accepted": True, "meta": {"cell": [0, 1], "grid": [2, 3]}},
        {"accepted": False, "meta": {"cell": [0, 1], "grid": [2, 3]}},
        {"accepted": True, "meta": {"cell": 5, "grid": [2, 3]}},  # row-major index -> (1, 2)
        {"accepted": True, "meta": {"cell": [9, 9], "grid": [2, 3]}},  # outside: ignored
        {"accepted": True, "meta": {}},
    ]
    caps, accs = coverage_counts(recs)[""]
    assert caps.tolist() == [[0, 2, 0], [0, 0, 1]] and accs.tolist() == [[0, 1, 0], [0, 0, 1]]
    two = coverage_counts([{"accepted": True, "meta": {"cell": {"bottle": [0, 0], "mug": [1, 1]}, "grid": [2, 2]}}])
    assert set(two) == {"bottle", "mug"} and two["mug"][1][1, 1] == 1
