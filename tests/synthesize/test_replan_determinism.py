"""Captures whose validation re-plans a segment give the same dataset bytes whatever the
worker count: each plan is seeded from the run seed and its own segment, not from what the
worker planned before."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bidemosyn.synthesize import synthesize

COUNT, REPLANNED = 40, (0, 13, 26, 32)  # of 40 pouring scenes (id split, sampler seed 7) these re-plan a segment
PLAIN = (1, 2)


@pytest.fixture(scope="module")
def replanning_captures(tmp_path_factory) -> tuple[Path, Path]:
    """(demo dir, captures dir): four pouring scenes that need a plan and two that do not."""
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.sampler import sample_scenes
    from bidemosyn.twin.scene import build_scene
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.workcell import load_workcell

    root = tmp_path_factory.mktemp("replan")
    task = get_task("pouring")
    write_demo(task, root / "demo")
    for spec in sample_scenes(task, load_workcell("primary"), "id", count=COUNT, seed=7):
        if spec.index in REPLANNED + PLAIN:
            scene = build_scene(task, spec.instances, spec.placement)
            write_capture_dir(scene, root / "captures" / f"pouring_id_{spec.index:04d}", spec.meta(task, "primary", 7))
    return root / "demo", root / "captures"


def _files(zarr_dir: Path) -> dict[str, bytes]:
    return {str(p.relative_to(zarr_dir)): p.read_bytes() for p in sorted(zarr_dir.rglob("*")) if p.is_file()}


def _episodes(out: Path) -> dict[str, dict]:
    lines = [json.loads(l) for l in (out / "episodes.jsonl").read_text().splitlines()]
    return {d["capture"]: {k: v for k, v in d.items() if k != "timing_ms"} for d in lines}


def test_workers_do_not_change_replanned_episodes(replanning_captures, tmp_path: Path) -> None:
    demo, captures = replanning_captures
    synthesize([demo], captures, tmp_path / "one", formats=("zarr",), workers=1, progress=False)
    synthesize([demo], captures, tmp_path / "two", formats=("zarr",), workers=2, progress=False)
    one, two = _episodes(tmp_path / "one"), _episodes(tmp_path / "two")
    planned = [c for c, d in one.items() if d["accepted"] and d["meta"]["planned_segments"] > 0]
    assert len(planned) >= 3, f"the fixture's captures must need re-planning, got {planned}"
    assert one == two
    a, b = _files(tmp_path / "one" / "zarr"), _files(tmp_path / "two" / "zarr")
    assert a.keys() == b.keys() and len(a) > 0
    assert [k for k in a if a[k] != b[k]] == [], "zarr files differ between 1 and 2 workers"
