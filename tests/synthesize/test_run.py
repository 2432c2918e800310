"""End to end on the twin: demo + captures -> validated dataset -> replay."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from bidemosyn.dataset import open_dataset
from bidemosyn.synthesize import SynthesisConfig, synthesize
from pathlib import Path
from tests.factories import write_twin_pouring


@pytest.fixture(scope="module")
def dataset(twin_pouring, tmp_path_factory):
    demo, captures = twin_pouring
    out = tmp_path_factory.mktemp("ds") / "dataset"
    report = synthesize([demo], captures, out, formats=("zarr", "hdf5"), progress=False)
    return out, report


def test_captures_are_accepted_and_documented(dataset, twin_pouring):
    out, report = dataset
    doc = report.to_json()
    assert doc["captures"] == 4 and doc["accepted"] >= 3
    for key in ("captures", "accepted", "rejected", "wall_s", "timing_ms"):
        assert key in doc
    assert {"load", "perceive", "align+validate", "sample"} <= set(doc["timing_ms"])
    lines = [json.loads(l) for l in (out / "episodes.jsonl").read_text().splitlines()]
    assert sorted(l["capture"] for l in lines) == sorted(p.name for p in twin_pouring[1].iterdir())
    accepted = [l for l in lines if l["accepted"]]
    assert all(set(l["objects"]) == {"bottle", "mug"} for l in accepted)
    assert (out / "coverage.png").is_file()


def test_episode_content(dataset):
    out, _ = dataset
    with open_dataset(out) as ds:
        ep = ds.episode(0)
        k = ep.state.shape[0]
        assert ep.point_cloud.shape == (1024, 6) and ep.state.shape == (k, 26) and ep.action.shape == (k, 14)
        assert ep.tcp_pose.shape == (k, 2, 7) and ep.joints.shape == (k, 2, 6)
        assert ep.dense_joints.shape[0] > k
        # every episode starts from the robot as it stood at capture time (home), whatever the scene
        assert np.allclose(ds.episode(1).state[0], ep.state[0], atol=1e-5)
        assert not np.allclose(ds.episode(1).action[0], ep.action[0], atol=1e-3)
        # the cloud holds the two objects: points above the table, inside the workspace
        assert np.all(ep.point_cloud[:, 2] > -0.005) and np.all(np.abs(ep.point_cloud[:, 0]) < 0.4)


def test_accepted_demos_succeed_in_the_twin(dataset, twin_pouring):
    """Every accepted demo replays successfully, except where the ground-truth oracle (the
    scripted demo re-targeted with true poses) fails in the same scene too."""
    from bidemosyn.twin.executor import execute
    from bidemosyn.twin.groundtruth import scene_args_from_capture
    from bidemosyn.twin.oracle import demo_reference, retarget
    from bidemosyn.twin.replay import episode_keyposes, replay_episode
    from bidemosyn.twin.scene import build_scene
    from bidemosyn.twin.tasks import get_task

    out, _ = dataset
    task = get_task("pouring")
    with open_dataset(out) as ds:
        results = []
        for i in range(min(len(ds), 3)):
            ep = ds.episode(i)
            cap = twin_pouring[1] / ep.capture
            res = replay_episode(task, cap, episode_keyposes(ep.tcp_pose, ep.gripper))
            if not res.success:
                _, inst, place, *_ = scene_args_from_capture(cap)
                scene = build_scene(task, inst, place)
                oracle = execute(scene, retarget(task, demo_reference("pouring"), scene))
                assert not (oracle.ok and task.check_success(scene)), f"{ep.capture}: oracle succeeds, replay {res}"
            results.append(res.success)
    assert sum(results) >= 2


def test_bad_captures_are_rejected_not_fatal(twin_pouring, tmp_path):
    demo, captures = twin_pouring
    caps = tmp_path / "caps"
    shutil.copytree(captures, caps)
    names = sorted(p.name for p in caps.iterdir())
    (caps / names[0] / "rgb.png").write_bytes(b"not a png")
    (caps / names[1] / "depth.png").unlink()
    (caps / "empty_capture").mkdir()
    report = synthesize([demo], caps, tmp_path / "out", formats=("zarr",), progress=False)
    doc = report.to_json()
    assert doc["captures"] == 5
    assert doc["rejected"]["load"]["unreadable-capture"] == 3
    lines = {json.loads(l)["capture"]: json.loads(l) for l in (tmp_path / "out" / "episodes.jsonl").read_text().splitlines()}
    assert "rgb.png" in lines[names[0]]["detail"] and "depth" in lines[names[1]]["detail"]


def test_resume_and_determinism(twin_pouring, tmp_path):
    demo, captures = twin_pouring
    partial = tmp_path / "partial"
    partial.mkdir()
    names = sorted(p.name for p in captures.iterdir())
    for n in names[:2]:
        shutil.copytree(captures / n, partial / n)
    synthesize([demo], partial, tmp_path / "a", formats=("zarr",), progress=False)
    report = synthesize([demo], captures, tmp_path / "a", formats=("zarr",), resume=True, progress=False)
    assert report.to_json()["captures"] == 4
    lines = [json.loads(l)["capture"] for l in (tmp_path / "a" / "episodes.jsonl").read_text().splitlines()]
    assert sorted(lines) == names  # no duplicates, no gaps
    synthesize([demo], captures, tmp_path / "b", formats=("zarr",), workers=2, progress=False)  # any worker count
    with open_dataset(tmp_path / "a") as a, open_dataset(tmp_path / "b") as b:
        assert len(a) == len(b)
        for i in range(len(a)):
            ea, eb = a.episode(i), b.episode(i)
            assert ea.capture == eb.capture
            assert np.array_equal(ea.point_cloud, eb.point_cloud) and np.array_equal(ea.action, eb.action)


def test_no_align_replays_the_demo_unchanged(twin_pouring, tmp_path):
    from bidemosyn.demo import load_demo
    from bidemosyn.geometry import T_to_pose7

    demo, captures = twin_pouring
    synthesize([demo], captures, tmp_path / "na", formats=("zarr",), config=SynthesisConfig(align=False), progress=False)
    d = load_demo(demo)
    want = np.array([[T_to_pose7(k.left.T_world_tcp), T_to_pose7(k.right.T_world_tcp)] for k in d.keyposes])
    with open_dataset(tmp_path / "na") as ds:
        for i in range(len(ds)):
            assert np.allclose(ds.episode(i).tcp_pose, want, atol=1e-5)


COUNT, REPLANNED = 40, (0, 13, 26, 32)  # of 40 pouring scenes (id split, sampler seed 7) these re-plan a segment


PLAIN = (1, 2)


@pytest.fixture(scope="module")
def replanning_captures(tmp_path_factory) -> tuple[Path, Path]:
    """(demo dir, captures dir): four pouring scenes that need a plan and two that do not."""
    return write_twin_pouring(tmp_path_factory.mktemp("replan"), count=COUNT, seed=7,
                              keep=lambda index: index in REPLANNED + PLAIN)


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
