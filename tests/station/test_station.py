"""The station's parts: settings and binding default, request validation, zones, coverage,
and one cycle through synthesize's pipeline and writer (the same acceptance as synthesize)."""

from __future__ import annotations

import json
import shutil
import urllib.error
import urllib.request

import numpy as np
import pytest

from bidemosyn.capture import Camera
from bidemosyn.errors import ConfigError
from bidemosyn.geometry import make_T
from bidemosyn.station.config import StationConfig, grid_shape
from bidemosyn.station.coverage import Coverage, coverage_from_records
from bidemosyn.station.requests import RequestError, parse_command
from bidemosyn.station.zones import object_zones, project, table_point
from bidemosyn.workcell import Rect

WS = Rect((0.0, 0.0), (0.6, 0.6))


def _zones(rows=2, cols=3):
    return object_zones(WS, {"a": "left", "b": "right"}, {"left": -0.5, "right": 0.5}, rows, cols)


def test_the_server_binds_to_loopback_unless_told():
    from bidemosyn.station.server import Server

    assert StationConfig().host == "127.0.0.1"
    pytest.importorskip("uvicorn")
    assert Server(None).server.config.host == "127.0.0.1"  # the app only reads the station per request


@pytest.mark.parametrize("kwargs, field", [({"port": 70000}, "port"), ({"host": "example.org"}, "host"),
                                           ({"source": "camera"}, "source"), ({"feed_fps": 0}, "feed_fps"),
                                           ({"grid": "3by4"}, "grid"), ({"sensor": "kinect"}, "sensor")])
def test_bad_settings_name_their_field(kwargs, field):
    with pytest.raises(ConfigError) as exc:
        StationConfig(**kwargs)
    assert exc.value.setting == field or field in str(exc.value)


def test_grid_shape():
    assert grid_shape("6x3") == (6, 3)
    with pytest.raises(ConfigError, match="--grid"):
        grid_shape("0x3")


@pytest.mark.parametrize("raw, field", [
    ("not json", "body"), ("[1]", "body"), ({"type": "explode"}, "type"), ({"type": "save", "x": 1}, "x"),
    ({"type": "auto", "on": "yes"}, "on"), ({"type": "move", "object": "c", "u": 1, "v": 1}, "object"),
    ({"type": "move", "object": "a", "u": float("nan"), "v": 1}, "u"), ({"type": "move", "object": "a", "u": 1, "v": 900}, "v"),
    ({"type": "move", "object": "a", "u": 1, "v": 1, "yaw_deg": True}, "yaw_deg"), ("x" * 5000, "body"),
])
def test_bad_commands_are_refused_naming_the_field(raw, field):
    with pytest.raises(RequestError) as exc:
        parse_command(raw, ["a", "b"], (640, 480))
    assert exc.value.field == field
    assert f"field '{field}'" in exc.value.to_json()["message"]


def test_good_commands_parse():
    cmd = parse_command('{"type": "move", "object": "a", "u": 10, "v": 20.5}', ["a"], (640, 480))
    assert (cmd.type, cmd.object, cmd.u, cmd.v, cmd.yaw_deg) == ("move", "a", 10.0, 20.5, None)
    assert parse_command({"type": "auto", "on": True}, ["a"], (640, 480)).on is True


def test_zones_halve_the_workspace_by_arm_and_number_cells_row_major():
    z = _zones()
    assert z["a"].side == "left" and z["b"].side == "right"
    assert z["a"].rect.center[0] < 0 < z["b"].rect.center[0]
    for c in range(z["a"].cells):
        assert z["a"].cell_of(z["a"].centre(c)) == c
    assert z["a"].cell_of([0.2, 0.0]) is None  # in the other half
    assert z["a"].cell_of(z["a"].centre(0))  == 0 and z["a"].centre(1)[0] > z["a"].centre(0)[0]  # x inner
    one = object_zones(WS, {"a": "left"}, {"left": -0.5, "right": 0.5}, 2, 2)
    assert one["a"].side == "all" and one["a"].rect == WS


def test_a_pixel_goes_back_to_its_table_point():
    R = np.array([[1.0, 0, 0], [0, -1, 0], [0, 0, -1]])  # looking straight down
    cam = Camera(640, 480, np.array([[500.0, 0, 319.5], [0, 500, 239.5], [0, 0, 1]]), make_T(R, [0.0, 0.0, 1.0]))
    p = np.array([0.1, -0.05, 0.02])
    uv = project(cam, p)[0]
    assert np.allclose(table_point(cam, uv, 0.02), p, atol=1e-9)


def test_coverage_goes_through_every_cell_at_every_yaw():
    """With a yaw set the pairs (cell, yaw) are collected; an object with the demo's yaw only
    (an axial one) shares its pair across the other's yaws."""
    from bidemosyn.station.coverage import yaw_index

    z = _zones(1, 2)
    yaws = {"a": (-15.0, 0.0, 15.0), "b": (0.0,)}
    cov = coverage_from_records(z, [], yaws)
    assert [yaw_index(yaws["a"], d) for d in (-16.0, 2.0, 9.0, 40.0, None)] == [0, 1, 2, None, None]
    assert cov.suggest() == ({"a": 0, "b": 0}, {"a": -15.0, "b": 0.0})
    seen = []
    while (sug := cov.suggest()) is not None and len(seen) < 10:
        seen.append((sug.cells["a"], sug.yaws_deg["a"]))
        cov.add({"accepted": True, "meta": {"cell": sug.cells, "yaw_deg": sug.yaws_deg}})
    assert sorted(seen) == [(c, y) for c in (0, 1) for y in yaws["a"]]  # every pair once
    assert seen[:2] == [(0, -15.0), (1, -15.0)]  # cells no object has collected first
    assert cov.to_json()["accepted"] == {"a": [0, 1], "b": [0, 1]}
    assert cov.to_json()["pairs"]["a"] == [[0, -15.0], [0, 0.0], [0, 15.0], [1, -15.0], [1, 0.0], [1, 15.0]]
    part = coverage_from_records(z, [{"accepted": True, "meta": {"cell": 0, "yaw_deg": {"a": 15.0}}},
                                     {"accepted": True, "meta": {"cell": 1}}], yaws)  # no yaw: not a pair of a
    assert part.accepted == {"a": {(0, 2)}, "b": {(0, 0), (1, 0)}} and part.to_json()["accepted"]["a"] == []
    assert part.is_new(part.pairs({"a": 0, "b": 0}, {"a": 1.0})) and not part.is_new(part.pairs({"a": 0, "b": 0}, {"a": 14.0}))
    assert not part.is_new(part.pairs({"a": 0, "b": 0}, {"a": 60.0}))  # off the yaws
    with pytest.raises(ConfigError, match="--yaws"):
        StationConfig(yaws="-30,zero")
    from bidemosyn.station.config import yaw_set

    assert yaw_set("-30,0,30") == (-30.0, 0.0, 30.0)


def test_coverage_marks_cells_and_suggests_the_next():
    z = _zones()
    cov = coverage_from_records(z, [
        {"capture": "c1", "accepted": True, "meta": {"cell": {"a": 0, "b": 0}}},
        {"capture": "c2", "accepted": False, "stage": "ik", "reason": "unreachable", "meta": {"cell": {"a": 1, "b": 1}}},
    ])
    assert cov.accepted == {"a": {(0, 0)}, "b": {(0, 0)}}  # (cell, yaw index): the demo's yaw only
    assert cov.rejected["a"] == {(1, 0): "ik: unreachable"}
    assert cov.counts == {"accepted": 1, "rejected": 1}
    assert cov.suggest() == ({"a": 2, "b": 2}, {"a": 0.0, "b": 0.0})  # untried before rejected
    pairs = lambda cells: cov.pairs(cells, {"a": 33.0, "b": -50.0})  # noqa: E731  any yaw is the demo's
    assert not cov.is_new(pairs({"a": 0, "b": 0})) and cov.is_new(pairs({"a": 0, "b": 3}))
    assert not cov.is_new(pairs({"a": None, "b": 3}))
    cov.add({"capture": "c3", "accepted": True, "meta": {"cell": 1}})  # one index for every object
    assert (1, 0) in cov.accepted["a"] and (1, 0) not in cov.rejected["a"]
    assert cov.to_json()["accepted"] == {"a": [0, 1], "b": [0, 1]}
    full = Coverage(object_zones(WS, {"a": "left"}, {}, 1, 1))
    full.add({"accepted": True, "meta": {"cell": 0}})
    assert full.suggest() is None


def test_a_station_cycle_is_synthesize_on_the_same_capture(twin_pouring, tmp_path, monkeypatch):
    """Two cycles from the folder source: capture dirs under RUN_DIR/captures with their
    cells, journal lines like synthesize's; synthesize over those captures accepts the same."""
    from bidemosyn.station.cycle import run_cycle
    from bidemosyn.station.dataset_run import DatasetRun
    from bidemosyn.station.sources.folder import FolderSource
    from bidemosyn.synthesize import synthesize

    from bidemosyn.synthesize import pipeline

    demo, captures = twin_pouring
    watch = tmp_path / "watch"
    watch.mkdir()
    run = DatasetRun(demo, tmp_path / "run", StationConfig(formats=("zarr",)))
    perceived = []
    real = pipeline.perceive_scene

    def counting(capture, *args, **kwargs):
        perceived.append(capture.name)
        return real(capture, *args, **kwargs)

    monkeypatch.setattr(pipeline, "perceive_scene", counting)
    src = FolderSource(watch, poll_s=0.01)
    assert src.grab() is None
    results = []
    for cap in sorted(captures.iterdir())[:2]:
        shutil.copytree(cap, watch / cap.name)
        src._last_poll = 0.0
        grab = src.grab()
        assert grab.capture.name == cap.name
        results.append(run_cycle(run, grab, src.kind))
    monkeypatch.setattr(pipeline, "perceive_scene", real)
    assert len(perceived) == 2  # one perception per cycle: the cells, the page's view and the pipeline's
    assert all(r.view is not None and r.view.cells() == r.cells for r in results)
    run.finalize()
    lines = [json.loads(s) for s in (tmp_path / "run" / "episodes.jsonl").read_text().splitlines()]
    assert [r.capture for r in results] == [c.name for c in sorted(captures.iterdir())[:2]]
    for res, line in zip(results, lines):
        assert line["capture"] == res.capture and line["accepted"] == res.accepted
        assert line["meta"]["grid"] == [6, 3] and line["meta"]["cell"] == res.cells
        assert (tmp_path / "run" / "captures" / res.capture / "gt.json").is_file()
    report = synthesize([demo], tmp_path / "run" / "captures", tmp_path / "again", formats=("zarr",), progress=False)
    again = [json.loads(s) for s in (tmp_path / "again" / "episodes.jsonl").read_text().splitlines()]
    assert {r["capture"]: r["accepted"] for r in again} == {r["capture"]: r["accepted"] for r in lines}
    keys = ("accepted", "stage", "reason", "digest", "dense_digest", "meta", "objects")
    assert [{k: r.get(k) for k in keys} for r in again] == [{k: r.get(k) for k in keys} for r in lines]
    assert report.to_json()["accepted"] == sum(r.accepted for r in results)
    with pytest.raises(Exception, match="--resume"):
        DatasetRun(demo, tmp_path / "run", StationConfig(formats=("zarr",)))  # a run is never overwritten


class _Stub:
    objects, size = ["a"], (640, 480)

    class config:
        feed_fps = 5.0

    def command(self, cmd):
        return {"type": "ok", "command": cmd.type}


def test_the_http_api_refuses_bad_input_with_400_naming_the_field():
    pytest.importorskip("uvicorn")
    from bidemosyn.station.server import Server

    server = Server(_Stub(), "127.0.0.1", 0).start()
    try:
        def post(body: bytes):
            req = urllib.request.Request(f"http://127.0.0.1:{server.port}/api/command", data=body, method="POST")
            try:
                with urllib.request.urlopen(req, timeout=10) as r:
                    return r.status, json.loads(r.read())
            except urllib.error.HTTPError as e:
                return e.code, json.loads(e.read())

        assert post(b'{"type": "save"}') == (200, {"type": "ok", "command": "save"})
        code, doc = post(b'{"type": "move", "object": "a", "u": -5, "v": 1}')
        assert code == 400 and doc["field"] == "u"
        req = urllib.request.Request(f"http://127.0.0.1:{server.port}/api/command", data=b'{"type": "save"}',
                                     method="POST", headers={"Origin": "http://evil.example"})
        try:
            urllib.request.urlopen(req, timeout=10)
            raise AssertionError("a command from another site was accepted")
        except urllib.error.HTTPError as e:
            assert e.code == 403 and json.loads(e.read())["field"] == "origin"
        with urllib.request.urlopen(f"http://127.0.0.1:{server.port}/", timeout=10) as r:
            assert b"<canvas id=\"feed\"" in r.read()
        try:
            urllib.request.urlopen(f"http://127.0.0.1:{server.port}/static/..%2Fstation.py", timeout=10)
            raise AssertionError("a file outside the page was served")
        except urllib.error.HTTPError as e:
            assert e.code == 404
    finally:
        server.stop()


@pytest.mark.parametrize("args, field", [(["--port", "70000"], "--port"), (["--source", "camera"], "--source"),
                                         (["--host", "example.org"], "--host"), (["--yaws", "ten"], "--yaws")])
def test_the_command_refuses_bad_options_before_any_work(tmp_path, args, field):
    from typer.testing import CliRunner

    from bidemosyn.cli import app

    res = CliRunner().invoke(app, ["station", "--demo", str(tmp_path / "none"), "--out", str(tmp_path / "run"), *args])
    assert res.exit_code == 2, res.output
    assert field in res.output
    assert not (tmp_path / "run").exists()


def test_the_folder_source_feeds_the_station_and_auto_collects_each_new_scene(twin_pouring, tmp_path):
    """Capture dirs renamed into RUN_DIR/incoming: the station perceives each one and, in auto
    mode, runs one cycle per new scene in uncollected cells."""
    import time

    from bidemosyn.station.requests import Command
    from bidemosyn.station.station import Station

    demo, captures = twin_pouring
    out = tmp_path / "run"
    st = Station(demo, out, StationConfig(source="folder", still_s=0.0, poll_s=0.05, formats=("zarr",)))
    try:
        assert st.command(Command("auto", on=True))["on"] is True
        with pytest.raises(RequestError, match="cannot move"):
            st.command(Command("place_next"))
        names = [c.name for c in sorted(captures.iterdir())[:2]]
        for name in names:
            shutil.copytree(captures / name, out / "incoming" / f".part-{name}")
            (out / "incoming" / f".part-{name}").rename(out / "incoming" / name)
            end = time.monotonic() + 60
            while time.monotonic() < end and st.state()["counters"]["total"] < names.index(name) + 1:
                time.sleep(0.05)
        assert st.wait_idle(60)
        state = st.state()
    finally:
        st.close(finalize=False)
    lines = [json.loads(s) for s in (out / "episodes.jsonl").read_text().splitlines()]
    assert [r["capture"] for r in lines] == names  # one cycle per scene, under the driver's names
    assert state["counters"]["total"] == 2 and set(state["view"]["objects"]) == {"bottle", "mug"}


def test_the_page_shows_the_last_cycle_as_dataset_view_draws_it(twin_pouring, tmp_path):
    """After a Save, GET /api/last.png is episode_png(view_of_episode(...)) of the saved
    episode on its saved capture, and the state carries its version."""
    import cv2

    pytest.importorskip("uvicorn")
    from bidemosyn.capture import load_capture
    from bidemosyn.dataset import Episode
    from bidemosyn.dataset.view import episode_png, view_of_episode
    from bidemosyn.station.requests import Command
    from bidemosyn.station.server import Server
    from bidemosyn.station.station import Station

    demo, _ = twin_pouring
    out = tmp_path / "run"
    st = Station(demo, out, StationConfig(sensor="ideal", formats=("zarr",)))
    server = None
    try:
        assert st.picture()[0] == 0 and st.state()["picture"] == {"version": 0, "capture": None}
        server = Server(st, "127.0.0.1", 0).start()
        with pytest.raises(urllib.error.HTTPError) as none_yet:
            urllib.request.urlopen(f"http://127.0.0.1:{server.port}/api/last.png", timeout=10)
        assert none_yet.value.code == 404
        st.command(Command("save"))
        assert st.wait_idle(60)
        version, capture, png = st.picture()
        assert version == 1 and st.state()["picture"] == {"version": 1, "capture": capture}
        with urllib.request.urlopen(f"http://127.0.0.1:{server.port}/api/last.png", timeout=10) as r:
            assert r.headers["Content-Type"] == "image/png" and r.read() == png
        line = json.loads((out / "episodes.jsonl").read_text().splitlines()[-1])
        assert line["capture"] == capture and line["accepted"]
        saved = load_capture(out / "captures" / capture)
        episode = st.run.synth.run(out / "captures" / capture)  # the pipeline is seeded: the same episode
        assert isinstance(episode, Episode)
        expected = episode_png(view_of_episode(episode, saved, st.run.workcell.path))
        shown = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)[:, :, ::-1]
        assert shown.shape == expected.shape and np.array_equal(shown, expected)
        assert not np.array_equal(shown, saved.rgb)  # the paths and frames are drawn on it
    finally:
        if server is not None:
            server.stop()
        st.close(finalize=False)


def test_a_rejection_s_picture_is_its_capture_with_stage_and_reason():
    from bidemosyn.capture import Capture
    from bidemosyn.dataset import Rejection
    from bidemosyn.station.picture import cycle_picture

    rgb = np.full((540, 960, 3), 200, np.uint8)
    cam = Camera(960, 540, np.array([[500.0, 0, 479.5], [0, 500, 269.5], [0, 0, 1]]), make_T(np.eye(3), [0, 0, 1.0]))
    cap = Capture(rgb, np.ones((540, 960), np.float32), cam)
    img = cycle_picture(Rejection("c1", "collision", "first-move", "the left gripper hits the bottle"), cap, "primary")
    assert img.shape == rgb.shape and img.dtype == np.uint8
    assert np.array_equal(img[200:], rgb[200:])  # the capture below the banner
    assert (img[:40] < 200).any() and (img[:40, :, 0] > img[:40, :, 2]).any()  # darkened, the text in orange


def test_place_next_goes_through_the_yaws_and_the_journal_records_them(twin_pouring, tmp_path):
    """--yaws 0,30 on pouring: the mug (not axial) is suggested at each yaw of its cell in
    turn, each capture's meta records the yaw it was perceived at, the bottle (axial) keeps
    the demo's yaw."""
    from bidemosyn.station.requests import Command
    from bidemosyn.station.station import Station

    demo, _ = twin_pouring
    out = tmp_path / "run"
    st = Station(demo, out, StationConfig(sensor="ideal", grid="1x1", yaws="0,30", formats=("zarr",)))
    try:
        assert st.run.yaws_deg == {"bottle": (0.0,), "mug": (0.0, 30.0)}
        for want in (0.0, 30.0):
            reply = st.command(Command("place_next"))
            assert reply["cells"] == {"bottle": 0, "mug": 0} and reply["yaws_deg"] == {"bottle": 0.0, "mug": want}
            st.command(Command("save"))
            assert st.wait_idle(60)
        lines = [json.loads(s) for s in (out / "episodes.jsonl").read_text().splitlines()]
        assert [r["meta"]["yaw_deg"] for r in lines] == [{"bottle": 0.0, "mug": 0.0}, {"bottle": 0.0, "mug": 30.0}]
        cov = st.state()["coverage"]
        assert cov["yaws_deg"] == {"bottle": [0.0], "mug": [0.0, 30.0]}
        done = {(c, y) for c, y in cov["pairs"]["mug"]} | {(int(c), None) for c in cov["rejected"]["mug"]}
        assert (0, 0.0) in done and ((0, 30.0) in done or (0, None) in done)  # both pairs tried
    finally:
        st.close(finalize=False)


def test_a_capture_as_saved_is_the_capture_read_back(tmp_path):
    """as_saved gives load_capture(save_capture(...))'s arrays exactly: millimetre depth, NaN
    where none, the camera and joints through JSON."""
    from bidemosyn.capture import Capture, as_saved, load_capture, save_capture

    rng = np.random.default_rng(0)
    depth = rng.uniform(0.3, 1.7, (48, 64)).astype(np.float32)
    depth[0, :5] = np.nan
    depth[1, 0] = 80.0  # beyond 65.535 m: clipped
    cam = Camera(64, 48, np.array([[50.1234567, 0, 31.7], [0, 50.7654321, 23.3], [0, 0, 1]]),
                 make_T(np.eye(3), [0.1, -0.2, 1.0 / 3.0]))
    cap = Capture(rng.integers(0, 255, (48, 64, 3), dtype=np.uint8), depth, cam, {"a": (1, 2.5)},
                  {"left": np.array([0.1, 1 / 3, -2.0])})
    back = load_capture(save_capture(cap, tmp_path / "c", png_level=1))
    mine = as_saved(cap, tmp_path / "c")
    assert np.array_equal(mine.rgb, back.rgb) and mine.rgb.dtype == back.rgb.dtype
    assert mine.depth.dtype == back.depth.dtype and np.array_equal(mine.depth, back.depth, equal_nan=True)
    assert np.array_equal(mine.camera.K, back.camera.K) and np.array_equal(mine.camera.T_world_camera, back.camera.T_world_camera)
    assert mine.meta == back.meta and mine.path == back.path
    assert np.array_equal(mine.robot_joints["left"], back.robot_joints["left"])


def test_the_yaws_come_from_the_twin_task_or_yaws_and_axial_objects_keep_the_demo_s():
    from types import SimpleNamespace

    from bidemosyn.station.dataset_run import DatasetRun

    specs = [SimpleNamespace(name="cup", symmetry="axial"), SimpleNamespace(name="marker", symmetry="none")]

    def yaws(task, config=StationConfig()):
        fake = SimpleNamespace(task=task, config=config, seed=SimpleNamespace(object_specs=specs),
                               zones={"cup": None, "marker": None})
        return DatasetRun._yaws(fake)

    assert yaws("inserting") == {"cup": (0.0,), "marker": (-30.0, -15.0, 0.0, 15.0, 30.0)}
    assert yaws("pouring") == {"cup": (0.0,), "marker": (0.0,)}
    assert yaws("not-a-twin-task") == {"cup": (0.0,), "marker": (0.0,)}
    assert yaws("not-a-twin-task", StationConfig(yaws="-20,20")) == {"cup": (0.0,), "marker": (-20.0, 20.0)}
