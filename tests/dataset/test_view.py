"""``bidemosyn dataset view``: an episode drawn on its capture's image, and as a Rerun recording."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image
from typer.testing import CliRunner

from bidemosyn.cli import app
from bidemosyn.dataset.view import (ARM_COLOURS, episode_png, legend_box, load_episode_view, project,
                                    view_of_episode)


@pytest.fixture(scope="module")
def twin_dataset(tmp_path_factory):
    """(dataset dir, captures dir): the twin's pouring demo synthesized on 2 id scenes (zarr, LeRobot)."""
    from tests.factories import write_twin_pouring

    from bidemosyn.synthesize.run import synthesize

    root = tmp_path_factory.mktemp("view")
    demo, captures = write_twin_pouring(root, count=2, seed=3)
    report = synthesize([demo], captures, root / "ds", formats=("zarr", "lerobot"), progress=False)
    assert report.accepted >= 1
    return root / "ds", captures


def view(*args: str):
    return CliRunner().invoke(app, ["dataset", "view", *map(str, args)])


def test_png_draws_each_arms_path_where_its_tcps_project(twin_dataset, tmp_path):
    ds, captures = twin_dataset
    out = tmp_path / "ep1.png"
    res = view(ds, "--episode", 1, "--captures", captures, "--png", out)
    assert res.exit_code == 0, res.output
    v = load_episode_view(ds, 1, captures)
    img = np.asarray(Image.open(out).convert("RGB"))
    assert img.shape == v.capture.rgb.shape and v.dense
    assert np.array_equal(img, episode_png(v))  # the CLI writes the library's picture
    x0, y0, x1, y1 = legend_box(img.shape, 1, f"episode {v.index}: {v.capture.name}")
    marks = [project(v.capture.camera, v.T_world_tcp[:, i, :3, 3]).uv for i in range(2)]
    objects = project(v.capture.camera, np.stack([T[:3, 3] for T in v.T_world_obj.values()])).uv
    checked = hits = 0
    for arm in ARM_COLOURS:
        uv = np.round(project(v.capture.camera, v.p_world_tcp[arm]).uv)
        along = [a + t * (b - a) for a, b in zip(uv[:-1], uv[1:]) for t in (0.0, 0.25, 0.5, 0.75)]  # vertices and between
        for p in along:
            u, w = int(round(p[0])), int(round(p[1]))
            if not (0 <= u < img.shape[1] and 0 <= w < img.shape[0]) or (x0 <= u < x1 and y0 <= w < y1):
                continue
            if min(np.linalg.norm(m - p, axis=1).min() for m in marks) < 20:
                continue  # under a keypose marker or its label
            if np.linalg.norm(objects - p, axis=1).min() < 70:
                continue  # under an object's axes or name
            checked += 1
            hits += tuple(img[w, u]) in ARM_COLOURS.values()
            assert tuple(v.capture.rgb[w, u]) not in ARM_COLOURS.values()
    assert checked >= 10 and hits == checked, (checked, hits)


def test_recorded_captures_folder_is_found_without_captures(twin_dataset, tmp_path):
    ds, captures = twin_dataset
    assert json.loads((ds / "dataset.json").read_text())["captures_dir"] == str(captures.resolve())
    res = CliRunner().invoke(app, ["dataset", "view", str(ds), "--png", str(tmp_path / "a.png"), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["capture_dir"] == str(captures / doc["capture"]) and (tmp_path / "a.png").is_file()


def test_bad_episode_or_missing_capture_exits_2_naming_it(twin_dataset, tmp_path):
    ds, captures = twin_dataset
    res = view(ds, "--episode", 7, "--captures", captures, "--png", tmp_path / "x.png")
    assert res.exit_code == 2 and "episode 7 (--episode) out of range" in res.output
    empty = tmp_path / "elsewhere"
    empty.mkdir()
    res = view(ds, "--captures", empty, "--png", tmp_path / "x.png")
    assert res.exit_code == 2 and "pouring_id_0000" in res.output and str(empty) in res.output
    assert not (tmp_path / "x.png").exists()


@pytest.mark.parametrize("option", ["--png", "--rrd"])
def test_an_existing_output_is_never_overwritten(twin_dataset, tmp_path, option):
    ds, captures = twin_dataset
    out = tmp_path / f"mine{option[2:]}"
    out.write_bytes(b"keep me")
    res = view(ds, "--captures", captures, option, out)
    assert res.exit_code == 2 and str(out) in res.output and "never overwrites" in res.output
    assert out.read_bytes() == b"keep me"
    assert sorted(p.name for p in tmp_path.iterdir()) == [out.name]  # no temporary file left


def test_rrd_loads_back_with_the_episodes_entities(twin_dataset, tmp_path):
    try:
        from rerun.chunk import RrdReader
    except ImportError as exc:
        pytest.skip(f"rerun-sdk (extra 'viz') does not import: {exc}")
    from bidemosyn.dataset.view_rrd import RRD_ENTITIES

    ds, captures = twin_dataset
    out = tmp_path / "ep1.rrd"
    res = view(ds, "--episode", 1, "--captures", captures, "--rrd", out)
    assert res.exit_code == 0, res.output
    chunks = list(RrdReader(out).stream())
    entities = {c.entity_path.lstrip("/") for c in chunks}
    v = load_episode_view(ds, 1, captures)
    expected = set(RRD_ENTITIES) | {f"world/objects/{n}" for n in v.T_world_obj}
    assert expected <= entities, expected - entities
    assert {f"world/objects/{n}/box" for n in v.T_world_obj} <= entities
    steps = sum(c.num_rows for c in chunks if c.entity_path.lstrip("/") == "world/robot/left/links")
    assert steps == len(v.dense_joints)  # the robot posed at every dense step


def test_an_episode_in_memory_gives_the_datasets_picture(twin_dataset):
    from bidemosyn.dataset import Episode, open_dataset
    from bidemosyn.demo import ArmState, Keypose
    from bidemosyn.geometry import pose7_to_T

    ds, captures = twin_dataset
    v = load_episode_view(ds, 1, captures)
    with open_dataset(ds) as r:
        ep = r.episode(1)
    kps = [Keypose(float(k), *(ArmState(pose7_to_T(ep.tcp_pose[k, i]), int(ep.gripper[k, i]), ep.joints[k, i])
                               for i in range(2))) for k in range(len(ep.tcp_pose))]
    mem = Episode(ep.capture, "pouring", ep.point_cloud, kps, ep.dense_joints.reshape(len(ep.dense_joints), -1),
                  ep.dense_gripper, ep.dense_dt, ep.objects)
    w = view_of_episode(mem, v.capture, json.loads((ds / "dataset.json").read_text())["workcell"], index=1)
    assert np.array_equal(episode_png(w), episode_png(v))


def test_a_format_without_a_dense_path_draws_the_keyposes(twin_dataset, tmp_path):
    ds, captures = twin_dataset
    v = load_episode_view(ds, 0, captures, format="lerobot")
    assert not v.dense and v.dense_joints is None and v.T_world_obj == {}  # LeRobot keeps no dense path, no objects
    assert np.allclose(v.p_world_tcp["left"], v.T_world_tcp[:, 0, :3, 3])
    assert episode_png(v).shape == v.capture.rgb.shape


def test_rrd_without_rerun_names_the_extra(twin_dataset, tmp_path, monkeypatch):
    import sys

    ds, captures = twin_dataset
    monkeypatch.setitem(sys.modules, "rerun", None)  # import rerun raises ImportError
    res = view(ds, "--captures", captures, "--rrd", tmp_path / "x.rrd")
    assert res.exit_code == 2 and "bidemosyn[viz]" in res.output and "rerun-sdk" in res.output
    assert not (tmp_path / "x.rrd").exists()


def test_projection_through_k_and_t_world_camera():
    from bidemosyn.capture import Camera, Capture
    from bidemosyn.dataset.view import EpisodeView
    from bidemosyn.geometry import make_T

    K = np.array([[500.0, 0, 320], [0, 500.0, 240], [0, 0, 1]])
    cam = Camera(640, 480, K, make_T(np.diag([1.0, -1.0, -1.0]), [0, 0, 1.0]))  # 1 m above, looking down
    pr = project(cam, [[0.1, 0.0, 0.0], [0.0, 0.2, 0.5], [0.0, 0.0, 2.0]])
    assert np.allclose(pr.uv[:2], [[370, 240], [320, 40]]) and pr.visible.tolist() == [True, True, False]
    cap = Capture(np.zeros((480, 640, 3), np.uint8), np.full((480, 640), np.nan, np.float32), cam)
    path = np.array([[0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [0.0, 0.0, 1.0 - 1e-9]])  # the last one at the lens
    T = np.tile(np.eye(4), (1, 2, 1, 1))
    T[0, :, :3, 3] = [0.3, 0.3, 0.0]
    v = EpisodeView(0, cap, {"left": path, "right": path[:2] * [-1, 1, 1]}, True, T, np.zeros((1, 2)),
                    np.zeros((1, 2, 6)), None, {}, np.zeros((0, 6)), None)
    img = episode_png(v)
    assert tuple(img[240, 370]) == ARM_COLOURS["left"] and tuple(img[240, 270]) == ARM_COLOURS["right"]
